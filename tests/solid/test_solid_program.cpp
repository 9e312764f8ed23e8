// partita-solid as a program (real processes): a standalone run writes the run folder `fsi run`
// writes for a coupled one (partita/fem/run_record.hpp, README "Running cases"), a failure
// leaves a summary naming the error, and a run never writes over an earlier one.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "fem_test_util.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/common/version.hpp"

namespace partita::fem {
namespace {

namespace fs = std::filesystem;

// The shared strip plus a point group at its lower tip corner.
const std::string kStrip = std::string(test::kStripGeo) + "Physical Point(\"corner\") = {2};\n";

std::string strip_case(double traction, int max_iterations) {
  std::ostringstream os;
  os << R"(
[solid]
[solid.mesh]
file = "strip.geo"
order = 2
[[solid.materials]]
group = "body"
model = "saint-venant-kirchhoff"
youngs_modulus = 1e6
poisson_ratio = 0.3
[[solid.dirichlet]]
group = "clamp"
[[solid.traction]]
group = "tip"
value = [0.0, )" << traction << R"(]
[solid.static]
load_steps = 2
line_search = "none"
max_iterations = )" << max_iterations << R"(
[solid.output]
fields = "fields"
[[solid.output.points]]
name = "B"
position = [1.0, 0.0]
)";
  return os.str();
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs partita-solid with `args` from `cwd`; returns the exit status, stdout+stderr in `out`.
int run_solid(const fs::path& cwd, const std::string& args, std::string& out,
              const std::string& env = "") {
  const fs::path log = cwd / "program_output.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && " + env + " '" + PARTITA_BINARY_DIR +
                          "/bin/partita-solid' " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  out = read(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path the_run_folder(const fs::path& runs) {
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(runs)) dirs.push_back(e.path());
  EXPECT_EQ(dirs.size(), 1u);
  return dirs.empty() ? fs::path() : dirs.front();
}

TEST(SolidProgram, StandaloneRunWritesTheRunFolderOfFsi) {
  const fs::path dir = test::scratch_dir("program_run") / "strip_case";
  fs::create_directories(dir);
  test::write_file(dir, "strip.geo", kStrip);
  const std::string text = strip_case(-10.0, 30);
  test::write_file(dir, "case.toml", text);
  std::string out;
  ASSERT_EQ(run_solid(dir.parent_path(), "strip_case/case.toml", out), 0) << out;
  // <case dir>/runs/<case folder>-<UTC YYYYmmdd-HHMMSS>/, owner-only, as fsi makes it.
  const fs::path run = the_run_folder(dir / "runs");
  EXPECT_TRUE(std::regex_match(run.filename().string(),
                               std::regex(R"(strip_case-\d{8}-\d{6})")))
      << run;
  struct stat st {};
  ASSERT_EQ(::stat(run.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_NE(out.find(run.filename().string()), std::string::npos) << out;
  EXPECT_EQ(read(run / "case.toml"), text);
  const std::string log = read(run / "solid.log");
  EXPECT_NE(log.find("step 2 load factor 1"), std::string::npos) << log;
  EXPECT_NE(log.find("wall time"), std::string::npos) << log;
  const std::string csv = read(run / "points.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "step,load_factor,newton_iterations,B_ux,B_uy");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);  // header + 2 load steps
  EXPECT_TRUE(fs::exists(run / "fields.h5"));
  const std::string xmf = read(run / "fields.xmf");
  EXPECT_NE(xmf.find("fields.h5:/step_1/displacement"), std::string::npos) << xmf;  // 2 steps
  const std::string summary = read(run / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"case\": \"strip_case\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"newton_iterations\": "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"B_uy\": -"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"wall_seconds\": "), std::string::npos) << summary;
  // The build it came from (the program and this test link the same partita_common).
  EXPECT_NE(summary.find("\"partita_version\": \"" + std::string(partita::version()) + "\""),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("\"partita_revision\": \"" + std::string(partita::revision()) + "\""),
            std::string::npos)
      << summary;

  // --output names the run folder; one that exists and is not empty is refused.
  ASSERT_EQ(run_solid(dir, "case.toml --output '" + run.string() + "'", out), 1) << out;
  EXPECT_NE(out.find("exists and is not empty: a run never writes over an earlier one"),
            std::string::npos)
      << out;
  ASSERT_EQ(run_solid(dir, "case.toml --output " + (dir / "mine").string(), out), 0) << out;
  EXPECT_TRUE(fs::exists(dir / "mine" / "summary.json"));
}

TEST(SolidProgram, FailedRunSaysWhyInItsSummary) {
  const fs::path dir = test::scratch_dir("program_failure") / "strip_fails";
  fs::create_directories(dir);
  test::write_file(dir, "strip.geo", kStrip);
  test::write_file(dir, "case.toml", strip_case(-5e3, 1));  // one Newton iteration: too few
  std::string out;
  // A Newton solve that fails is a numerical failure (partita/common/exit_status.hpp).
  ASSERT_EQ(run_solid(dir, "case.toml", out), partita::exit_status::kNumerical) << out;
  const fs::path run = the_run_folder(dir / "runs");
  const std::string summary = read(run / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("Newton did not converge in load step 1"), std::string::npos)
      << summary;
  EXPECT_NE(read(run / "solid.log").find("partita-solid: error: Newton did not converge"),
            std::string::npos);
}

// A free body (no [[dirichlet]]) crashed the program in Model::finalize. Dynamic: it runs (the
// mass restrains the rigid modes) and the corner falls as g t^2/2 (gravity only: a rigid
// translation, exact for generalized-alpha); static: exit 2 (a case error) with the singular-stiffness error.
TEST(SolidProgram, FreeBodyRunsDynamicAndIsRefusedStatic) {
  const fs::path dir = test::scratch_dir("program_free_body") / "free";
  fs::create_directories(dir);
  test::write_file(dir, "strip.geo", kStrip);
  const std::string body = R"(
[solid.mesh]
file = "strip.geo"
order = 2
[[solid.materials]]
group = "body"
model = "saint-venant-kirchhoff"
density = 1000.0
youngs_modulus = 1e6
poisson_ratio = 0.3
[solid.body_force]
gravity = [0.0, -9.81]
[[solid.output.points]]
name = "B"
position = [1.0, 0.0]
)";
  test::write_file(dir, "dynamic.toml",
                   "[solid]\nanalysis = \"dynamic\"\n" + body +
                       "[solid.dynamic]\ntime_step = 0.01\nend_time = 0.1\n");
  test::write_file(dir, "static.toml", "[solid]\nanalysis = \"static\"\n" + body);
  std::string out;
  ASSERT_EQ(run_solid(dir, "dynamic.toml --output " + (dir / "dyn").string(), out), 0) << out;
  std::ifstream csv(dir / "dyn" / "points.csv");
  std::string line, last;
  while (std::getline(csv, line)) last = line;
  double t = 0, iterations = 0, ux = 0, uy = 0;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf,%lf", &t, &iterations, &ux, &uy), 4) << last;
  EXPECT_NEAR(t, 0.1, 1e-12);
  // 12 digits written; rigid translation: round-off (Newton's relative tolerance 1e-10).
  EXPECT_NEAR(uy, -0.5 * 9.81 * t * t, 1e-10);
  EXPECT_NEAR(ux, 0.0, 1e-12);
  ASSERT_EQ(run_solid(dir, "static.toml --output " + (dir / "sta").string(), out),
            partita::exit_status::kBadInput)
      << out;
  EXPECT_NE(out.find("singular stiffness"), std::string::npos) << out;
  EXPECT_NE(out.find("add a [[dirichlet]] table"), std::string::npos) << out;
}

// A .msh file is read without gmsh (the own reader; BENCHMARKS.md: gmsh and OpenCASCADE are
// most of a small run's start-up), so a run from one works with no gmsh module at all; a .geo
// needs the module, and its absence is an error saying what to do.
TEST(SolidProgram, MshRunNeedsNoGmshAndGeoRunSaysWhereGmshIs) {
  const fs::path dir = test::scratch_dir("program_msh") / "flag";
  fs::create_directories(dir);
  std::string text =
      test::read_file(fs::path(PARTITA_SOURCE_DIR) / "cases" / "turek_hron_csm1" / "case.toml");
  const std::string from = "file = \"flag.geo\"";
  const fs::path msh = fs::path(PARTITA_SOURCE_DIR) / "tests" / "solid" / "data" /
                       "turek_hron_flag_h0.01_quad9.msh";
  test::write_file(dir, "case.toml",
                   std::string(text).replace(text.find(from), from.size(),
                                             "file = \"" + msh.string() + "\""));
  fs::copy_file(fs::path(PARTITA_SOURCE_DIR) / "cases" / "turek_hron_csm1" / "flag.geo",
                dir / "flag.geo");
  test::write_file(dir, "geo.toml", text);
  std::string out;
  ASSERT_EQ(run_solid(dir, "case.toml", out, "PARTITA_GMSH_MODULE=/nonexistent/gmsh.so"), 0)
      << out;
  EXPECT_NE(out.find("A: ux = -0.00714988"), std::string::npos) << out;
  ASSERT_EQ(run_solid(dir, "geo.toml", out, "PARTITA_GMSH_MODULE=/nonexistent/gmsh.so"),
            partita::exit_status::kBadInput)
      << out;
  EXPECT_NE(out.find("cannot load the gmsh module /nonexistent/gmsh.so"), std::string::npos)
      << out;
  EXPECT_NE(out.find("CMake target partita_mesh_gmsh"), std::string::npos) << out;
}

}  // namespace
}  // namespace partita::fem
