// partita-fluid2d as a user runs it, on grids it cannot hold and folders it cannot write: each
// must end within seconds with the shared exit status (2 for a grid, 5 for a folder;
// partita/common/exit_status.hpp) and a message naming the key or option, never with
// bad_alloc, a SIGSEGV (int indices overflowing in the operators) or an uncaught
// filesystem_error, and without allocating the grid first.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "channel_case.hpp"
#include "partita/common/exit_status.hpp"

namespace fs = std::filesystem;
using partita::test::Channel;
using partita::test::channel_case;

namespace {

struct Result {
  int code = -1;  // -1: killed by a signal
  std::string output;
  double seconds = 0;
};

// partita-fluid2d CASE ARGS with a 60 s timeout (status 124: it hung or ground on).
Result fluid2d(const fs::path& case_file, const std::string& args) {
  const fs::path out = case_file.parent_path() / "fluid2d.out";
  const std::string cmd = "timeout 60 '" + (fs::path(PARTITA_BINARY_DIR) / "bin" / "partita-fluid2d")
                              .string() + "' '" + case_file.string() + "' --quiet " + args +
                          " > '" + out.string() + "' 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  Result r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

fs::path case_folder(const std::string& grid_lines) {
  char tmpl[] = "/tmp/partita-fluid2d-errors-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  std::string text = channel_case(Channel{}) + "[time]\nend = 0.001\n";
  text.replace(text.find("cells = [250, 41]"), 17, grid_lines);
  std::ofstream(dir / "case.toml") << text;
  return dir;
}

}  // namespace

TEST(Ns2dProgramErrors, GridsTooLargeAreRefusedBeforeAllocationNamingTheKey) {
  const struct {
    std::string grid, args;
    std::vector<std::string> expected;
  } rows[] = {
      // 1e9 cells, 3e9 unknowns: was an uncaught bad_alloc.
      {"cells = [100000, 10000]", "",
       {"`grid.cells` = [ 100000, 10000 ]", "gives 100000 x 10000 = 1e+09 cells and 3e+09 "
        "unknowns, beyond what the operators index"}},
      {"cells = [250, 41]", "--cells 100000x10000",
       {"--cells `100000x10000`", "1e+09 cells", "beyond what the operators index"}},
      // Within the int range, over the memory limit: refused with the estimate and the key.
      {"cells = [10000, 2000]", "",
       {"`grid.cells` = [ 10000, 2000 ]: gives 10000 x 2000 = 2e+07 cells, about 44 GB (about "
        "2.2 kB per cell); at most 4e+06 cells (`grid.max_cells`, default 4e+06)"}},
      {"cells = [250, 41]", "--cells 10000x2000", {"--cells `10000x2000`", "`grid.max_cells`"}},
      // Beyond the operators' int indices: was a SIGSEGV; no key lifts it.
      {"cells = [250, 41]", "--cells 50000x50000",
       {"--cells `50000x50000`", "2.5e+09 cells", "beyond what the operators index"}},
      {"cells = [250, 41]\nmax_cells = 1e10", "--cells 50000x50000",
       {"beyond what the operators index"}},
      // Was reported as -2147483648 cells.
      {"cells = [1e10, 3]", "", {"`grid.cells` = [ 10000000000.0, 3 ]", "10000000000 x 3 = 3e+10 cells", "beyond"}},
      // Was a SIGSEGV after making the faces.
      {"spacing = 1e-7\nblock_x = [0.1, 0.7]\nblock_y = [0.0, 0.41]", "",
       {"`grid.spacing` = 1e-07", "cells", "beyond what the operators index"}},
      {"spacing = 1e-4\nblock_x = [0.1, 0.7]\nblock_y = [0.0, 0.41]", "",
       {"`grid.spacing` = 0.0001", "gives 6000 x 4100", "`grid.max_cells`"}},
      {"spacing = 0.01\nblock_x = [0.1, 0.7]\nblock_y = [0.0, 0.41]", "--spacing 1e-5",
       {"--spacing `1e-5`", "beyond what the operators index"}},
      // Was run as 250 x 41.
      {"cells = [250, 41]", "--cells 250zzx41abc",
       {"--cells `250zzx41abc`: expected NXxNY with integers >= 2"}},
      {"cells = [250, 41]", "--cells 250x41x3", {"--cells `250x41x3`: expected NXxNY"}},
      {"cells = [250, 41]", "--cells -250x41", {"expected NXxNY"}},
  };
  for (const auto& row : rows) {
    const fs::path dir = case_folder(row.grid);
    const Result r = fluid2d(dir / "case.toml", row.args + " --output '" + (dir / "out").string() + "'");
    EXPECT_EQ(r.code, partita::exit_status::kBadInput) << row.grid << " " << row.args << ": " << r.output;
    for (const auto& piece : row.expected) {
      EXPECT_NE(r.output.find(piece), std::string::npos)
          << row.grid << " " << row.args << ": expected `" << piece << "` in " << r.output;
    }
    // Refused before the grid exists: within seconds (10 s: a loaded machine).
    EXPECT_LT(r.seconds, 10.0) << row.grid << " " << row.args;
    EXPECT_FALSE(fs::exists(dir / "out")) << row.grid << " " << row.args;
    fs::remove_all(dir);
  }
}

TEST(Ns2dProgramErrors, MaxCellsSetsTheLimit) {
  // 2000 x 1501 = 3.002e6 cells: under the default, over the case's own max_cells.
  const fs::path dir = case_folder("cells = [250, 41]\nmax_cells = 3e6");
  Result r = fluid2d(dir / "case.toml", "--cells 2000x1501 --output '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.code, partita::exit_status::kBadInput) << r.output;
  EXPECT_NE(r.output.find("at most 3e+06 cells (`grid.max_cells`"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(Ns2dProgramErrors, OutputFolderThatCannotBeMadeIsAClearError) {
  // The default output is <case folder>/out; a file of that name stands in for a read-only
  // case folder (the tests may run as root, whom permissions do not stop).
  const fs::path dir = case_folder("cells = [20, 10]");
  std::ofstream(dir / "out") << "not a folder\n";
  const Result r = fluid2d(dir / "case.toml", "");
  EXPECT_EQ(r.code, partita::exit_status::kFiles) << r.output;
  EXPECT_NE(r.output.find("cannot create the output folder " + (dir / "out").string()),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("--output DIR"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
  fs::remove_all(dir);
}
