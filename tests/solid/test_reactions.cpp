// Reaction forces and moments per Dirichlet group (partita/fem/reactions.hpp), and the split
// hyperelastic laws on a meshed cube:
//  - global equilibrium on the static tet10 cantilever of cases/cantilever_3d: the clamp's
//    reaction equals minus the applied load, and its moment minus the load's moment about the
//    same point (in the current configuration), to the Newton tolerance;
//  - uniaxial stretch of a hexahedral unit cube (rollers on x = 0, y = 0, z = 0, u_x = l - 1 on
//    x = 1, the faces y = 1, z = 1 free) in the split neo-Hookean and Mooney-Rivlin laws: the
//    deformation is homogeneous, F = diag(l, m, m), J = l m^2, Bbar = J^(-2/3) diag(l^2, m^2, m^2),
//      sigma = (2 / J) dev[(C10 + C01 I1bar) Bbar - C01 Bbar^2] + (2 / D1) (J - 1) I,
//    with the lateral stretch m the root of sigma_22(l, m) = 0 (bisection below), and the
//    reaction on x = 1 is sigma_11 times the current face area m^2 (hand-computable); an output
//    point that is no node is interpolated inside its element (exact for this linear field).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/reactions.hpp"

namespace partita::fem {
namespace {

TEST(Reactions, StaticCantileverIsInGlobalEquilibrium) {
  test::scratch_dir("reactions_cantilever");
  const auto dir = std::filesystem::path(PARTITA_SOURCE_DIR) / "cases" / "cantilever_3d";
  SolidCase sc = setup_solid_case(Config::load(dir / "case.toml").table("solid"),
                                  {.size = 0.05, .order = {}, .time_step = {}, .end_time = {}});
  const Model& model = *sc.model;
  const StaticResult res = solve_static(model, sc.loads, sc.statics);
  ASSERT_EQ(sc.dirichlet.size(), 1u);
  const Reactions reactions(model, sc.dirichlet, Eigen::Vector3d(0.2, -0.1, 0.3));
  const auto r =
      reactions.evaluate(Reactions::static_residual(model, res.u, sc.loads.force, 1.0), res.u);
  Eigen::Vector3d load = Eigen::Vector3d::Zero(), load_moment = Eigen::Vector3d::Zero();
  for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n) {
    Eigen::Vector3d x, f;
    for (int k = 0; k < 3; ++k) {
      x(k) = model.mesh().nodes[n][static_cast<std::size_t>(k)] +
             res.u(3 * static_cast<Eigen::Index>(n) + k);
      f(k) = sc.loads.force(3 * static_cast<Eigen::Index>(n) + k);
    }
    load += f;
    const Eigen::Vector3d arm = x - Eigen::Vector3d(0.2, -0.1, 0.3);
    load_moment += arm.cross(f);
  }
  EXPECT_NEAR(load(1), -0.025, 1e-15);  // 2.5 Pa on the 0.1 m x 0.1 m tip face
  // The free DOFs' residual is below the Newton tolerance (1e-10 relative to 3.5e-3 N at the
  // start), and the internal forces sum to zero in force and moment (translation and rotation
  // invariance of the strain energy), so what the clamp holds is the load to about 1e-12 N.
  EXPECT_LT((r[0].force + load).norm(), 1e-10 * load.norm()) << r[0].force.transpose();
  EXPECT_LT((r[0].moment + load_moment).norm(), 1e-10 * load_moment.norm())
      << r[0].moment.transpose() << " vs " << -load_moment.transpose();
}

// cases/cantilever_3d/case_hex.toml (hex20, h = 0.05) with the tip traction replaced by the
// same end load as a point load at A: the clamp holds exactly that force (global equilibrium),
// and a point load off the mesh nodes is refused naming its position key.
TEST(Reactions, PointLoadIsHeldByTheClamp) {
  const auto dir = test::scratch_dir("reactions_point_load");
  const auto cases = std::filesystem::path(PARTITA_SOURCE_DIR) / "cases" / "cantilever_3d";
  std::filesystem::copy_file(cases / "beam_hex.geo", dir / "beam_hex.geo",
                             std::filesystem::copy_options::overwrite_existing);
  std::string text = test::read_file(cases / "case_hex.toml");
  const auto t0 = text.find("[[solid.traction]]"), t1 = text.find("[solid.static]");
  ASSERT_NE(t0, std::string::npos);
  ASSERT_NE(t1, std::string::npos);
  const std::string load =
      "[[solid.point_load]]\nposition = [1.0, 0.05, 0.05]\nvalue = [0.0, -0.025, 0.0]\n";
  text = text.substr(0, t0) + load + text.substr(t1);
  text.replace(text.find("size = 0.025"), 12, "size = 0.05");
  SolidCase sc = setup_solid_case(
      Config::load(test::write_file(dir, "case.toml", text)).table("solid"));
  const StaticResult res = solve_static(*sc.model, sc.loads, sc.statics);
  const Reactions reactions(*sc.model, sc.dirichlet, Eigen::Vector3d::Zero());
  const auto r = reactions.evaluate(
      Reactions::static_residual(*sc.model, res.u, sc.loads.force, 1.0), res.u);
  EXPECT_NEAR(r[0].force(1), 0.025, 1e-12);  // Newton tolerance 1e-10 of the load
  EXPECT_LT(std::abs(r[0].force(0)) + std::abs(r[0].force(2)), 1e-12);
  const double tip = res.u(3 * static_cast<Eigen::Index>(sc.probes.at(0).node) + 1);
  EXPECT_LT(tip, 0.0);

  text.replace(text.find("position = [1.0, 0.05, 0.05]"), 28, "position = [1.0, 0.04, 0.05]");
  std::string msg = "no error";
  try {
    setup_solid_case(Config::load(test::write_file(dir, "case.toml", text)).table("solid"));
  } catch (const ConfigError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("point_load[0].position"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the point load at (1, 0.04, 0.05) is not a mesh node"), std::string::npos)
      << msg;
  // An output point outside the body is refused; inside, it is interpolated (no error).
  text.replace(text.find("position = [1.0, 0.04, 0.05]"), 28, "position = [1.0, 0.05, 0.05]");
  text.replace(text.rfind("position = [1.0, 0.05, 0.05]"), 28, "position = [1.2, 0.05, 0.05]");
  msg = "no error";
  try {
    setup_solid_case(Config::load(test::write_file(dir, "case.toml", text)).table("solid"));
  } catch (const ConfigError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("is neither a mesh node nor inside a body element"), std::string::npos)
      << msg;
}

// A [[volume_force]] on the hex20 cantilever's region: the clamp holds minus its resultant,
// b V = (0, -3, 0) N/m^3 x 0.01 m^3.
TEST(Reactions, VolumeForceOnAGroupIsHeldByTheClamp) {
  const auto dir = test::scratch_dir("reactions_volume_force");
  const auto cases = std::filesystem::path(PARTITA_SOURCE_DIR) / "cases" / "cantilever_3d";
  std::filesystem::copy_file(cases / "beam_hex.geo", dir / "beam_hex.geo",
                             std::filesystem::copy_options::overwrite_existing);
  std::string text = test::read_file(cases / "case_hex.toml");
  const auto t0 = text.find("[[solid.traction]]"), t1 = text.find("[solid.static]");
  text = text.substr(0, t0) + "[[solid.volume_force]]\ngroup = \"beam\"\nvalue = [0.0, -3.0, 0.0]\n" +
         text.substr(t1);
  text.replace(text.find("size = 0.025"), 12, "size = 0.05");
  SolidCase sc =
      setup_solid_case(Config::load(test::write_file(dir, "case.toml", text)).table("solid"));
  EXPECT_NEAR(sc.loads.force.sum(), -0.03, 1e-15);  // int N_a b dV sums to b V exactly
  const StaticResult res = solve_static(*sc.model, sc.loads, sc.statics);
  const Reactions reactions(*sc.model, sc.dirichlet, Eigen::Vector3d::Zero());
  const auto r = reactions.evaluate(
      Reactions::static_residual(*sc.model, res.u, sc.loads.force, 1.0), res.u);
  EXPECT_NEAR(r[0].force(1), 0.03, 1e-12);

  text.replace(text.find("group = \"beam\"\nvalue"), 14, "group = \"clamp\"");
  std::string msg = "no error";
  try {
    setup_solid_case(Config::load(test::write_file(dir, "case.toml", text)).table("solid"));
  } catch (const ConfigError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("a volume force acts on a region (volume) group"), std::string::npos) << msg;
}

// Dynamic reactions carry the inertia: for the whole body, clamp force + load = rate of change
// of momentum. With rho_inf = 1 generalized-alpha is the trapezoidal rule, v_n+1 = v_n +
// dt (a_n + a_n+1) / 2, so the momentum P = sum M v from the integrator's velocities gives
//   (P_n+1 - P_n) / dt = [(R_n + F) + (R_n+1 + F)] / 2 + (free-DOF residuals at the ends),
// R the clamp's reaction from the end-of-step u, v, a and F the load. The free DOFs balance at
// the intermediate level n + 1/2, not at the ends; measured, the remainder is 1.1e-7 of the
// load over the first 20 steps of this case (bound 1e-5). A reaction without the inertia term would miss it by the whole
// momentum rate, up to the load itself at t = 0 (bound: it must differ by more than 0.5 F).
TEST(Reactions, DynamicReactionBalancesTheMomentumRate) {
  test::scratch_dir("reactions_dynamic");
  const auto dir = std::filesystem::path(PARTITA_SOURCE_DIR) / "cases" / "cantilever_3d";
  SolidCase sc = setup_solid_case(Config::load(dir / "case_dynamic.toml").table("solid"),
                                  {.size = 0.1, .order = {}, .time_step = 0.05, .end_time = {}});
  const Model& model = *sc.model;
  GeneralizedAlpha ga(model, sc.loads.force, sc.dynamics);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  ga.start(zero, zero);
  const Reactions reactions(model, sc.dirichlet, Eigen::Vector3d::Zero());
  double load = 0.0;
  for (Eigen::Index i = 1; i < sc.loads.force.size(); i += 3) load += sc.loads.force(i);
  auto momentum_y = [&] {
    const Eigen::VectorXd p = model.mass_action(ga.v());
    double s = 0.0;
    for (Eigen::Index i = 1; i < p.size(); i += 3) s += p(i);
    return s;
  };
  auto reaction_y = [&] {
    return reactions.evaluate(
        Reactions::dynamic_residual(model, ga.u(), ga.v(), ga.a(), sc.loads.force),
        ga.u())[0].force(1);
  };
  double r0 = reaction_y(), p0 = momentum_y(), worst = 0.0, worst_static = 0.0;
  for (int n = 0; n < 20; ++n) {
    ga.step();
    const double r1 = reaction_y(), p1 = momentum_y();
    const double rate = (p1 - p0) / sc.dynamics.time_step;
    worst = std::max(worst, std::abs(0.5 * (r0 + r1) + load - rate));
    worst_static = std::max(worst_static, std::abs(rate));  // what R = -F would miss
    r0 = r1;
    p0 = p1;
  }
  EXPECT_LT(worst, 1e-5 * std::abs(load)) << worst / std::abs(load);
  // A static reaction (R = -F at once) would miss the momentum rate, of the order of F.
  EXPECT_GT(worst_static, 0.5 * std::abs(load));
  std::cout << "momentum balance remainder " << worst / std::abs(load) << " of the load\n";
}

const char* kHexCube = R"(
DefineConstant[ h = {0.5, Name "Parameters/mesh_size"} ];
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Transfinite Curve{:} = Round(1 / h) + 1;
Transfinite Surface{:};
Recombine Surface{:};
Transfinite Volume{1};
e = 1e-6;
Physical Volume("cube") = {1};
Physical Surface("x0") = Surface In BoundingBox{-e, -e, -e, e, 1 + e, 1 + e};
Physical Surface("x1") = Surface In BoundingBox{1 - e, -e, -e, 1 + e, 1 + e, 1 + e};
Physical Surface("y0") = Surface In BoundingBox{-e, -e, -e, 1 + e, e, 1 + e};
Physical Surface("z0") = Surface In BoundingBox{-e, -e, -e, 1 + e, 1 + e, e};
)";

// Cauchy stress of the split law at F = diag(l, m, m) (see the header comment).
Eigen::Vector3d split_sigma(double l, double m, double c10, double c01, double d1) {
  const double J = l * m * m;
  const Eigen::Vector3d bb = std::pow(J, -2.0 / 3.0) * Eigen::Vector3d(l * l, m * m, m * m);
  const double i1 = bb.sum();
  const Eigen::Vector3d a = (c10 + c01 * i1) * bb - c01 * bb.cwiseProduct(bb);
  return 2.0 / J * (a - Eigen::Vector3d::Constant(a.sum() / 3.0)) +
         Eigen::Vector3d::Constant(2.0 / d1 * (J - 1.0));
}

// The lateral stretch m with sigma_22(l, m) = 0, by bisection (sigma_22 increases with m).
double lateral_stretch(double l, double c10, double c01, double d1) {
  double lo = 0.3, hi = 2.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (split_sigma(l, mid, c10, c01, d1)(1) > 0.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

struct CubeResult {
  double force_x1 = 0.0, force_x0 = 0.0, lateral = 0.0;  // N, N, m (u_y at (1, 1, 1))
  std::array<double, 3> inner{};  // u at (0.3, 0.7, 0.55), no node: interpolated, m
};

CubeResult stretch_cube(const std::string& model, double l, int order, const std::string& so) {
  const auto dir = test::scratch_dir("split_cube_" + model + "_" + std::to_string(order) + so);
  test::write_file(dir, "cube.geo", kHexCube);
  std::string law = model == "neo-hookean-split" ? "C10 = 0.4e6\nD1 = 1e-6\n"
                                                 : "C10 = 0.3e6\nC01 = 0.1e6\nbulk_modulus = 2e6\n";
  const std::string text = R"(
[solid]
[solid.mesh]
file = "cube.geo"
cells = "quad"
order = )" + std::to_string(order) +
                           "\nsecond_order = \"" + so + R"("
[[solid.materials]]
group = "cube"
model = ")" + model + "\"\n" +
                           law + R"(
[[solid.dirichlet]]
group = "x0"
components = ["x"]
[[solid.dirichlet]]
group = "y0"
components = ["y"]
[[solid.dirichlet]]
group = "z0"
components = ["z"]
[[solid.dirichlet]]
group = "x1"
components = ["x"]
value = [)" + std::to_string(l - 1.0) +
                           R"(, 0.0, 0.0]
[solid.static]
load_steps = 4
tolerance = 1e-12
[solid.output]
[[solid.output.points]]
name = "corner"
position = [1.0, 1.0, 1.0]
[[solid.output.points]]
name = "inner"
position = [0.3, 0.7, 0.55]
)";
  const auto file = test::write_file(dir, "case.toml", text);
  SolidCase sc = setup_solid_case(Config::load(file).table("solid"));
  const StaticResult res = solve_static(*sc.model, sc.loads, sc.statics);
  const Reactions reactions(*sc.model, sc.dirichlet, Eigen::Vector3d::Zero());
  const auto r =
      reactions.evaluate(Reactions::static_residual(*sc.model, res.u, sc.loads.force, 1.0), res.u);
  CubeResult out;
  out.force_x0 = r[0].force(0);
  out.force_x1 = r[3].force(0);
  out.lateral = res.u(3 * static_cast<Eigen::Index>(sc.probes.at(0).node) + 1);
  EXPECT_FALSE(sc.probes.at(1).at_node());
  for (int k = 0; k < 3; ++k) out.inner[static_cast<std::size_t>(k)] = sc.probes.at(1).value(res.u, 3, k);
  return out;
}

TEST(SplitLaws, UniaxialCubeMatchesTheClosedForm) {
  struct Law {
    const char* model;
    double c10, c01, d1;
  };
  const Law laws[] = {{"neo-hookean-split", 0.4e6, 0.0, 1e-6},
                      {"mooney-rivlin-split", 0.3e6, 0.1e6, 1e-6}};  // K = 2e6 Pa: D1 = 1e-6
  for (const Law& law : laws) {
    for (const double l : {1.3, 0.75}) {  // 30 % stretch, 25 % compression
      const double m = lateral_stretch(l, law.c10, law.c01, law.d1);
      const double force = split_sigma(l, m, law.c10, law.c01, law.d1)(0) * m * m;
      // 2 x 2 x 2 hex8 and hex20 represent the homogeneous field exactly (patch test), so the
      // only error is the Newton tolerance (1e-12 relative residual): bound 1e-9 relative.
      for (const auto& [order, so] : {std::pair{1, "complete"}, std::pair{2, "incomplete"}}) {
        const CubeResult c = stretch_cube(law.model, l, order, so);
        EXPECT_NEAR(c.force_x1 / force, 1.0, 1e-9)
            << law.model << " l = " << l << " order " << order;
        EXPECT_NEAR(c.force_x0 / force, -1.0, 1e-9) << law.model << " l = " << l;
        EXPECT_NEAR(c.lateral, m - 1.0, 1e-9) << law.model << " l = " << l;
        // An output point inside an element: the shape functions interpolate the homogeneous
        // (linear) field exactly, u = (F - I) X.
        EXPECT_NEAR(c.inner[0], (l - 1.0) * 0.3, 1e-9) << law.model;
        EXPECT_NEAR(c.inner[1], (m - 1.0) * 0.7, 1e-9) << law.model;
        EXPECT_NEAR(c.inner[2], (m - 1.0) * 0.55, 1e-9) << law.model;
      }
    }
  }
}

}  // namespace
}  // namespace partita::fem
