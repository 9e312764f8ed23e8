// Bad input and failure modes: each error names what is wrong and what would be accepted.
#include <gtest/gtest.h>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"

namespace partita::fem {
namespace {

const char* kStrip = R"(
Point(1) = {0, 0, 0, 0.05}; Point(2) = {1, 0, 0, 0.05}; Point(3) = {1, 0.1, 0, 0.05};
Point(4) = {0, 0.1, 0, 0.05};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Physical Surface("body") = {1};
Physical Curve("clamp") = {4};
Physical Curve("tip") = {2};
)";

std::string settings(const std::string& group, const std::string& model,
                     const std::string& components) {
  return R"(
[solid]
[solid.mesh]
file = "strip.geo"
order = 1
[[solid.materials]]
group = ")" +
         group + R"("
model = ")" +
         model + R"("
youngs_modulus = 1e6
poisson_ratio = 0.3
[[solid.dirichlet]]
group = "clamp"
components = )" +
         components + "\n";
}

// Writes the case next to the .geo and returns the message of the error it raises.
std::string error_of(const std::string& name, const std::string& text) {
  const auto dir = test::scratch_dir("errors_" + name);
  test::write_file(dir, "strip.geo", kStrip);
  const auto file = test::write_file(dir, "case.toml", text);
  try {
    setup_solid_case(Config::load(file).table("solid"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

const char* kDynamicStrip = R"(
[solid]
analysis = "dynamic"
[solid.mesh]
file = "strip.geo"
order = 1
[[solid.materials]]
group = "body"
model = "neo-hookean"
density = 1000.0
youngs_modulus = 1e6
poisson_ratio = 0.3
[[solid.dirichlet]]
group = "clamp"
[solid.dynamic]
time_step = 0.01
end_time = 0.1
)";

TEST(CaseErrors, IdaSettingsBelongToTheIdaIntegrator) {
  const std::string base = kDynamicStrip;
  std::string msg = error_of("ida_key", base + "rtol = 1e-6\n");
  EXPECT_NE(msg.find("rtol"), std::string::npos) << msg;
  EXPECT_NE(msg.find("needs integrator = \"ida\""), std::string::npos) << msg;
  msg = error_of("ga_key", base + "integrator = \"ida\"\nrho_inf = 0.5\n");
  EXPECT_NE(msg.find("generalized-alpha setting"), std::string::npos) << msg;
  msg = error_of("ida_order", base + "integrator = \"ida\"\nmax_order = 6\n");
  EXPECT_NE(msg.find("max_order"), std::string::npos) << msg;
}

TEST(CaseErrors, IdaIntegratorIsRead) {
  const auto dir = test::scratch_dir("ida_case");
  test::write_file(dir, "strip.geo", kStrip);
  const auto file = test::write_file(
      dir, "case.toml",
      std::string(kDynamicStrip) +
          "integrator = \"ida\"\nrtol = 1e-5\natol = 1e-9\nmax_order = 2\ninitial_step = 1e-4\n");
  const SolidCase sc = setup_solid_case(Config::load(file).table("solid"));
  EXPECT_EQ(sc.integrator, DynamicIntegrator::ida);
  EXPECT_DOUBLE_EQ(sc.ida.rtol, 1e-5);
  EXPECT_DOUBLE_EQ(sc.ida.atol, 1e-9);
  EXPECT_EQ(sc.ida.max_order, 2);
  EXPECT_DOUBLE_EQ(sc.ida.initial_step, 1e-4);
  EXPECT_DOUBLE_EQ(sc.dynamics.time_step, 0.01);  // the output interval
}

TEST(CaseErrors, UnknownGroupListsTheMeshGroups) {
  const std::string msg = error_of("group", settings("bdy", "neo-hookean", R"(["x", "y"])"));
  EXPECT_NE(msg.find("no physical group `bdy`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("`body` (surface), `clamp` (curve), `tip` (curve)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Did you mean `body`?"), std::string::npos) << msg;
  EXPECT_NE(msg.find("solid.materials"), std::string::npos) << msg;
}

TEST(CaseErrors, UnknownMaterialModelSuggestsTheNearest) {
  const std::string msg = error_of("model", settings("body", "neo-hooke", R"(["x", "y"])"));
  EXPECT_NE(msg.find("neo-hookean"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mooney-rivlin"), std::string::npos) << msg;
}

TEST(CaseErrors, RigidBodyModeIsNamed) {
  const std::string msg = error_of("rigid", settings("body", "neo-hookean", R"(["x"])"));
  EXPECT_NE(msg.find("rigid-body mode"), std::string::npos) << msg;
  EXPECT_NE(msg.find("translation y"), std::string::npos) << msg;
}

TEST(CaseErrors, MaterialOnABoundaryGroupIsRefused) {
  const std::string msg = error_of("dim", settings("tip", "neo-hookean", R"(["x", "y"])"));
  EXPECT_NE(msg.find("must be a surface group"), std::string::npos) << msg;
}

SolidCase strip_case(const std::string& name, double traction, int max_iterations) {
  const auto dir = test::scratch_dir("errors_" + name);
  test::write_file(dir, "strip.geo", kStrip);
  const std::string text = settings("body", "saint-venant-kirchhoff", R"(["x", "y"])") +
                           "[[solid.traction]]\ngroup = \"tip\"\nvalue = [0.0, " +
                           std::to_string(traction) +
                           "]\n[solid.static]\nmax_iterations = " + std::to_string(max_iterations) +
                           "\nline_search = \"none\"\n";
  const auto file = test::write_file(dir, "case.toml", text);
  return setup_solid_case(Config::load(file).table("solid"));
}

TEST(SolverErrors, NewtonFailureCarriesTheResidualHistory) {
  SolidCase sc = strip_case("newton", -5e3, 1);
  try {
    solve_static(*sc.model, sc.loads, sc.statics);
    FAIL() << "expected NewtonError";
  } catch (const NewtonError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.report.residuals.size(), 2u);
    EXPECT_NE(msg.find("residual history"), std::string::npos) << msg;
    EXPECT_NE(msg.find("raise load_steps"), std::string::npos) << msg;
  }
}

TEST(SolverErrors, InvertedElementNamesTheElement) {
  // 2e5 Pa on the tip of a 1e6 Pa strip in one full Newton step turns elements inside out.
  SolidCase sc = strip_case("inverted", -2e5, 5);
  try {
    solve_static(*sc.model, sc.loads, sc.statics);
    FAIL() << "expected InvertedElementError";
  } catch (const InvertedElementError& e) {
    EXPECT_GT(e.element_id, 0u);
    EXPECT_LE(e.det_f, 0.0);
    EXPECT_NE(std::string(e.what()).find("element " + std::to_string(e.element_id) + " inverted"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace partita::fem
