#include "tools.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>

namespace partita::launcher {

namespace fs = std::filesystem;

namespace {

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

}  // namespace

fs::path find_tools_dir(const std::string& tool, std::vector<fs::path>& tried) {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("PARTITA_TOOLS_DIR"); env && *env) {
    candidates.push_back(env);  // an explicit choice: nothing else is tried
  } else {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back((self.parent_path() / PARTITA_BIN_TO_TOOLS).lexically_normal());
    // The source tree's tools only for the fsi of its own build tree: an installed fsi must not
    // depend on a source tree that may have moved on (or be gone).
    if (!ec && fs::equivalent(self.parent_path(), PARTITA_BUILD_BIN_DIR, ec))
      candidates.push_back(PARTITA_SOURCE_TOOLS_DIR);
  }
  for (const auto& dir : candidates) {
    tried.push_back(dir);
    if (fs::is_regular_file(dir / (tool + ".py"))) return dir;
  }
  return {};
}

int exec_tool(const std::string& tool, int argc, char** argv) {
  std::vector<fs::path> tried;
  const fs::path dir = find_tools_dir(tool, tried);
  if (dir.empty()) {
    std::cerr << "fsi: " << tool << ".py not found (looked in";
    for (const auto& t : tried) std::cerr << " " << t.string();
    std::cerr << "): install Partita (`cmake --install BUILD`) or set PARTITA_TOOLS_DIR to the "
                 "folder holding Partita's tools/*.py\n";
    return 1;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) ::setenv("PARTITA_FSI", self.c_str(), 1);
  const std::string python = env_or("PARTITA_PYTHON", PARTITA_DEFAULT_PYTHON);
  std::vector<std::string> args{python, (dir / (tool + ".py")).string()};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  // execvp: PARTITA_PYTHON may name an interpreter on PATH (`python3`) as well as a path.
  ::execvp(cargs[0], cargs.data());
  std::cerr << "fsi: cannot run the Python interpreter `" << python << "` ("
            << std::strerror(errno)
            << "): install the Debian packages python3, python3-numpy, python3-matplotlib, or "
               "set PARTITA_PYTHON to a Python 3 that has numpy and matplotlib\n";
  return 1;
}

}  // namespace partita::launcher
