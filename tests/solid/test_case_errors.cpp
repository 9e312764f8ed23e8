// Bad input and failure modes: each error names what is wrong and what would be accepted.
#include <gtest/gtest.h>

#include <chrono>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"

namespace partita::fem {
namespace {

const char* const kStrip = test::kStripGeo;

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
model = "neo-hookean-unsplit"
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

TEST(CaseErrors, NewtonMatrixIsReadAndChecked) {
  const std::string base = kDynamicStrip;
  const auto dir = test::scratch_dir("newton_matrix_case");
  test::write_file(dir, "strip.geo", kStrip);
  for (const auto& [value, expected] :
       {std::pair{"every-iteration", NewtonMatrix::every_iteration},
        std::pair{"kept-while-contracting", NewtonMatrix::kept_while_contracting},
        std::pair{"kept-across-steps", NewtonMatrix::kept_across_steps}}) {
    const auto file =
        test::write_file(dir, "case.toml", base + "newton_matrix = \"" + value + "\"\n");
    EXPECT_EQ(setup_solid_case(Config::load(file).table("solid")).dynamics.newton_matrix, expected)
        << value;
  }
  std::string msg = error_of("newton_matrix_bad", base + "newton_matrix = \"kept\"\n");
  EXPECT_NE(msg.find("newton_matrix"), std::string::npos) << msg;
  EXPECT_NE(msg.find("kept-while-contracting"), std::string::npos) << msg;
  msg = error_of("newton_matrix_ida", base +
                                          "integrator = \"ida\"\nnewton_matrix = "
                                          "\"kept-across-steps\"\n");
  EXPECT_NE(msg.find("generalized-alpha setting"), std::string::npos) << msg;
}

TEST(CaseErrors, UnknownGroupListsTheMeshGroups) {
  const std::string msg = error_of("group", settings("bdy", "neo-hookean-unsplit", R"(["x", "y"])"));
  EXPECT_NE(msg.find("no physical group `bdy`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("`body` (surface), `clamp` (curve), `tip` (curve)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Did you mean `body`?"), std::string::npos) << msg;
  EXPECT_NE(msg.find("solid.materials"), std::string::npos) << msg;
  // 2D: a material region is a Physical Surface, a boundary a Physical Curve.
  EXPECT_NE(msg.find("a region group (materials) a Physical Surface"), std::string::npos) << msg;
  EXPECT_NE(msg.find("boundary group (dirichlet, traction, pressure, interface) is a Physical "
                     "Curve"),
            std::string::npos)
      << msg;
}

// In 3D the hint moves up a dimension: boundaries are Physical Surfaces, regions Volumes.
TEST(CaseErrors, UnknownGroupHintFollowsTheMeshDimension) {
  Mesh m;
  m.dim = 3;
  m.groups["solid"] = PhysicalGroup{.name = "solid", .dim = 3, .blocks = {}, .nodes = {}};
  std::string msg = "no error";
  try {
    m.group("wall");
  } catch (const Error& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("3D mesh"), std::string::npos) << msg;
  EXPECT_NE(msg.find("is a Physical Surface, a region group (materials) a Physical Volume"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("Physical Surface(\"wall\") = {...};"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("Physical Curve"), std::string::npos) << msg;
}

// A .msh file is read as is (no meshing): a 2 m x 0.5 m strip of two quad4 elements in the
// MSH 2.2 ASCII format, with its physical names.
const char* kStripMsh = R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
3
1 2 "clamp"
1 3 "tip"
2 1 "body"
$EndPhysicalNames
$Nodes
6
1 0 0 0
2 1 0 0
3 2 0 0
4 0 0.5 0
5 1 0.5 0
6 2 0.5 0
$EndNodes
$Elements
4
1 1 2 2 1 4 1
2 1 2 3 2 3 6
3 3 2 1 3 1 2 5 4
4 3 2 1 3 2 3 6 5
$EndElements
)";

std::string msh_settings(const std::string& clamp_group) {
  return R"(
[solid]
[solid.mesh]
file = "strip.msh"
[[solid.materials]]
group = "body"
model = "linear-elastic"
youngs_modulus = 1e6
poisson_ratio = 0.0
[[solid.dirichlet]]
group = ")" +
         clamp_group + R"("
[[solid.traction]]
group = "tip"
value = [1000.0, 0.0]
)";
}

TEST(CaseErrors, MshFileIsRead) {
  const auto dir = test::scratch_dir("msh_read");
  test::write_file(dir, "strip.msh", kStripMsh);
  const auto file = test::write_file(dir, "case.toml", msh_settings("clamp"));
  SolidCase sc = setup_solid_case(Config::load(file).table("solid"));
  const Mesh& m = sc.model->mesh();
  EXPECT_EQ(m.dim, 2);
  EXPECT_EQ(m.nodes.size(), 6u);
  EXPECT_EQ(sc.model->num_elements(), 2u);
  EXPECT_EQ(m.group_list(), "`body` (surface), `clamp` (curve), `tip` (curve)");
  EXPECT_EQ(m.group("tip").nodes.size(), 2u);
  // nu = 0, clamped in x and y at X = 0, 1000 Pa tension on X = 2 m: the two quad4 stretch by
  // t L / E = 2 mm exactly (uniaxial stress, no contraction to hold back).
  const StaticResult r = solve_static(*sc.model, sc.loads, sc.statics);
  for (std::size_t n : m.group("tip").nodes) {
    EXPECT_NEAR(r.u(static_cast<Eigen::Index>(2 * n)), 2e-3, 1e-12);
    EXPECT_NEAR(r.u(static_cast<Eigen::Index>(2 * n + 1)), 0.0, 1e-12);
  }
}

TEST(CaseErrors, UnknownGroupOfAMshFileListsItsGroups) {
  const auto dir = test::scratch_dir("msh_group");
  test::write_file(dir, "strip.msh", kStripMsh);
  const auto file = test::write_file(dir, "case.toml", msh_settings("interface"));
  std::string msg = "no error";
  try {
    setup_solid_case(Config::load(file).table("solid"));
  } catch (const ConfigError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("no physical group `interface`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("`body` (surface), `clamp` (curve), `tip` (curve)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("solid.dirichlet"), std::string::npos) << msg;
  EXPECT_NE(msg.find("case.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a .msh needs it in its $PhysicalNames"), std::string::npos) << msg;
}

TEST(CaseErrors, UnknownMaterialModelSuggestsTheNearest) {
  const std::string msg = error_of("model", settings("body", "neo-hooke", R"(["x", "y"])"));
  EXPECT_NE(msg.find("neo-hookean"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mooney-rivlin"), std::string::npos) << msg;
}

TEST(CaseErrors, RigidBodyModeIsNamed) {
  const std::string msg = error_of("rigid", settings("body", "neo-hookean-unsplit", R"(["x"])"));
  EXPECT_NE(msg.find("rigid-body mode"), std::string::npos) << msg;
  EXPECT_NE(msg.find("translation y"), std::string::npos) << msg;
}

TEST(CaseErrors, MaterialOnABoundaryGroupIsRefused) {
  const std::string msg = error_of("dim", settings("tip", "neo-hookean-unsplit", R"(["x", "y"])"));
  EXPECT_NE(msg.find("must be a surface group"), std::string::npos) << msg;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// Values a typo or a hostile file gives: each is refused naming its key, before anything large
// is allocated (a mesh of 1e-7 m took 25 s to a bad_alloc; load_steps overflowed to -1; a
// shear modulus of 1e308 gave a NaN residual that named no input).
TEST(CaseErrors, ValuesBeyondWhatTheProgramHoldsNameTheirKey) {
  const std::string base = settings("body", "neo-hookean-unsplit", R"(["x", "y"])");
  const struct {
    const char* what;
    std::string text;
    std::vector<const char*> expected;
  } rows[] = {
      {"mesh size 1e-7", replaced(base, "order = 1", "order = 1\nsize = 1e-7"),
       {"`solid.mesh.size` = 1e-07", "strip.geo: at size 1e-07 m its bounding box (1 x 0.1 m) "
        "gives about 2e+13 elements; at most 2e+06 (`mesh.max_elements`, default 2e+06)"}},
      {"mesh size over a lowered limit",
       replaced(base, "order = 1", "order = 1\nsize = 0.01\nmax_elements = 1000"),
       {"`solid.mesh.size` = 0.01", "about 2e+03 elements; at most 1e+03"}},
      {"load_steps at INT64_MAX",
       base + "[solid.static]\nload_steps = 9223372036854775807\n",
       {"`solid.static.load_steps` = 9223372036854775807", "out of range", "[1, 1e+06]"}},
      {"max_iterations beyond int", base + "[solid.static]\nmax_iterations = 3000000000\n",
       {"`solid.static.max_iterations` = 3000000000", "[1, 1e+06]"}},
      {"shear modulus 1e308",
       replaced(base, "youngs_modulus = 1e6", "shear_modulus = 1e308"),
       {"`solid.materials[0].shear_modulus` = 1e+308", "Lame parameters lambda = inf",
        "beyond the double range"}},
      // File names in the run folder: no path may leave it.
      {"points_csv with a path", base + "[solid.output]\npoints_csv = \"../../x.csv\"\n",
       {"`solid.output.points_csv` = \"../../x.csv\": starts with `.`", "no folders"}},
      {"fields with a path", base + "[solid.output]\nfields = \"a/b\"\n",
       {"`solid.output.fields` = \"a/b\": contains `/`"}},
      {"young's modulus inf", replaced(base, "youngs_modulus = 1e6", "youngs_modulus = inf"),
       {"`solid.materials[0].youngs_modulus` = inf", "must be a finite number"}},
  };
  for (const auto& row : rows) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string msg = error_of("limits", row.text);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const char* piece : row.expected) {
      EXPECT_NE(msg.find(piece), std::string::npos) << row.what << ": expected `" << piece
                                                    << "` in " << msg;
    }
    EXPECT_LT(s, 10.0) << row.what;  // refused before meshing (gmsh start-up ~0.1 s)
  }
  // The limit is a default: a size under it meshes.
  EXPECT_EQ(error_of("limits_ok", replaced(base, "order = 1", "order = 1\nsize = 0.05")),
            "no error");
}

SolidCase strip_case(const std::string& name, double traction, int max_iterations) {
  const auto dir = test::scratch_dir("errors_" + name);
  test::write_file(dir, "strip.geo", kStrip);
  const std::string text = settings("body", "saint-venant-kirchhoff", R"(["x", "y"])") +
                           "[[solid.traction]]\ngroup = \"tip\"\nvalue = [0.0, " +
                           std::to_string(traction) +
                           "]\n[solid.static]\nmax_iterations = " + std::to_string(max_iterations) +
                           "\nline_search = \"none\"\nmax_cutbacks = 0\n";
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

TEST(SolverErrors, NonFiniteFirstResidualNamesTheMaterialKeys) {
  // E = 1e308 Pa: finite Lame parameters, but stresses and forces beyond the double range.
  const auto dir = test::scratch_dir("errors_huge_modulus");
  test::write_file(dir, "strip.geo", kStrip);
  const std::string text =
      replaced(settings("body", "saint-venant-kirchhoff", R"(["x", "y"])"), "youngs_modulus = 1e6",
               "youngs_modulus = 1e308") +
      "[[solid.traction]]\ngroup = \"tip\"\nvalue = [0.0, -1e307]\n";
  const auto file = test::write_file(dir, "case.toml", text);
  SolidCase sc = setup_solid_case(Config::load(file).table("solid"));
  try {
    solve_static(*sc.model, sc.loads, sc.statics);
    FAIL() << "expected NewtonError";
  } catch (const NewtonError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("the first residual, before any step"), std::string::npos) << msg;
    EXPECT_NE(msg.find("youngs_modulus, shear_modulus"), std::string::npos) << msg;
  }
}

// "neo-hookean" and "mooney-rivlin" named the unsplit laws before the split ones existed: the
// bare names are refused with both choices, so no case changes what it computes unnoticed.
TEST(CaseErrors, AmbiguousHyperelasticNamesAreRefusedWithBothChoices) {
  std::string msg = error_of("ambiguous_nh", settings("body", "neo-hookean", R"(["x", "y"])"));
  EXPECT_NE(msg.find("\"neo-hookean\" is ambiguous"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"neo-hookean-split\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"neo-hookean-unsplit\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("what \"neo-hookean\" computed before"), std::string::npos) << msg;
  msg = error_of("ambiguous_mr", settings("body", "mooney-rivlin", R"(["x", "y"])"));
  EXPECT_NE(msg.find("\"mooney-rivlin-split\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"mooney-rivlin-unsplit\""), std::string::npos) << msg;
}

TEST(CaseErrors, SplitNeoHookeanNeedsOneShearAndOneBulkKey) {
  const std::string base = settings("body", "neo-hookean-split", R"(["x", "y"])");
  // youngs_modulus / poisson_ratio belong to the other laws; the message lists the split keys.
  std::string msg = error_of("split_keys", base);
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("`C10`, `shear_modulus`, `D1`, `bulk_modulus`"), std::string::npos) << msg;
  const std::string split =
      replaced(replaced(base, "youngs_modulus = 1e6", "C10 = 2e5"), "poisson_ratio = 0.3",
               "bulk_modulus = 1e6\nD1 = 2e-6");
  msg = error_of("split_both_bulk", split);
  EXPECT_NE(msg.find("give exactly one of `D1` (1/Pa) and `bulk_modulus`"), std::string::npos)
      << msg;
  msg = error_of("split_ok", replaced(split, "D1 = 2e-6", ""));
  EXPECT_EQ(msg, "no error");
}

// cells = "quad" in 3D asks for hexahedra: an unstructured volume, which gmsh recombines only
// into a hex-dominant mix, is refused with the ways to get hexahedra, never run as tetrahedra.
TEST(CaseErrors, QuadCellsOnAnUnstructuredVolumeAreRefused) {
  const auto dir = test::scratch_dir("errors_hex_unstructured");
  test::write_file(dir, "cube.geo", R"(
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Physical Volume("body") = {1};
Physical Surface("clamp") = {1};
)");
  const std::string text = R"(
[solid]
[solid.mesh]
file = "cube.geo"
size = 0.5
cells = "quad"
[[solid.materials]]
group = "body"
model = "saint-venant-kirchhoff"
youngs_modulus = 1e6
poisson_ratio = 0.3
[[solid.dirichlet]]
group = "clamp"
)";
  std::string msg = "no error";
  try {
    setup_solid_case(Config::load(test::write_file(dir, "case.toml", text)).table("solid"));
  } catch (const ConfigError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("cells = \"quad\" in 3D asks for hexahedra"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Transfinite"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Mesh.SubdivisionAlgorithm = 2"), std::string::npos) << msg;
}

// An element type we do not read is named as gmsh names it, with its number.
TEST(CaseErrors, UnsupportedElementTypeIsNamed) {
  const auto dir = test::scratch_dir("errors_prism");
  test::write_file(dir, "prism.msh", R"($MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
1
3 1 "body"
$EndPhysicalNames
$Nodes
6
1 0 0 0
2 1 0 0
3 0 1 0
4 0 0 1
5 1 0 1
6 0 1 1
$EndNodes
$Elements
1
1 6 2 1 1 1 2 3 4 5 6
$EndElements
)");
  const std::string text = R"(
[solid]
[solid.mesh]
file = "prism.msh"
[[solid.materials]]
group = "body"
model = "saint-venant-kirchhoff"
youngs_modulus = 1e6
poisson_ratio = 0.3
)";
  std::string msg = "no error";
  try {
    setup_solid_case(Config::load(test::write_file(dir, "case.toml", text)).table("solid"));
  } catch (const ConfigError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("elements of type prism with 6 nodes (gmsh type 6)"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("hexahedron with 27 nodes (gmsh type 12)"), std::string::npos) << msg;
}

// Reported as a segfault in Model::finalize; already an error (Model::finalize names the free
// rigid-body modes): kept as a test.
TEST(CaseErrors, CaseWithoutDirichletIsAnErrorNotACrash) {
  std::string text = settings("body", "neo-hookean-unsplit", R"(["x", "y"])");
  text = text.substr(0, text.find("[[solid.dirichlet]]"));
  const std::string msg = error_of("no_dirichlet", text);
  EXPECT_NE(msg.find("no Dirichlet condition"), std::string::npos) << msg;
}

}  // namespace
}  // namespace partita::fem
