// A free body (no [[dirichlet]]): a static analysis is refused as singular with what to add; in
// dynamics the mass restrains the rigid modes and the body accelerates as F/m.
//
// Closed forms: under a uniform body force b (gravity) every node moves rigidly,
// u = g t^2 / 2, which generalized-alpha integrates exactly (constant acceleration). Under a
// traction on one edge the body deforms, but the internal forces are self-equilibrated
// (sum_a f_int,a = 0: sum_a grad N_a = 0), so the centre of mass, sum_a m_a u_a / m with the
// consistent mass's row sums m_a, moves as F t^2 / (2 m) (generalized-alpha: the row sums of
// M a_{n+1-am} equal F at every step, so a_n's mean is F/m from the start).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/dynamic_solver.hpp"
#include "partita/fem/ida_integrator.hpp"

namespace partita::fem {
namespace {

// The 1 m x 0.1 m strip (tri6), neo-Hookean, rho = 1000 kg/m^3: m = 100 kg/m. No Dirichlet.
std::string free_strip(const std::string& analysis, const std::string& loads) {
  return R"(
[solid]
analysis = ")" +
         analysis +
         R"("
[solid.mesh]
file = "strip.geo"
order = 2
[[solid.materials]]
group = "body"
model = "neo-hookean-unsplit"
density = 1000.0
youngs_modulus = 1e6
poisson_ratio = 0.3
[solid.dynamic]
time_step = 0.01
end_time = 0.1
)" + loads;
}

Config load_case(const std::string& name, const std::string& text) {
  const auto dir = test::scratch_dir("free_body_" + name);
  test::write_file(dir, "strip.geo", test::kStripGeo);
  return Config::load(test::write_file(dir, "case.toml", text)).table("solid");
}

TEST(FreeBody, StaticAnalysisIsRefusedAsSingular) {
  const Config s = load_case("static", free_strip("static",
                                                  "[solid.body_force]\n"
                                                  "gravity = [0.0, -9.81]\n"));
  try {
    setup_solid_case(s);
    FAIL() << "a static free body was accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    for (const char* part :
         {"singular stiffness", "no Dirichlet condition", "rigid-body modes",
          "translations x and y, rotation", "add a [[dirichlet]] table", "analysis = \"dynamic\""})
      EXPECT_NE(m.find(part), std::string::npos) << part << "\n" << m;
  }
}

TEST(FreeBody, DynamicBodyUnderGravityFallsRigidly) {
  const Eigen::Vector2d g(0.3, -9.81);  // m/s^2
  SolidCase sc = setup_solid_case(
      load_case("gravity", free_strip("dynamic", "[solid.body_force]\ngravity = [0.3, -9.81]\n")));
  ASSERT_TRUE(sc.model->rigid_modes_free());
  EXPECT_EQ(sc.model->num_free(), sc.model->num_dofs());  // every DOF is an unknown
  GeneralizedAlpha ga(*sc.model, sc.loads.force, sc.dynamics);
  const Eigen::VectorXd zero =
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc.model->num_dofs()));
  ga.start(zero, zero);
  for (int n = 0; n < 10; ++n) ga.step();
  const double t = ga.time();
  EXPECT_NEAR(t, 0.1, 1e-15);
  double err = 0.0;
  for (Eigen::Index i = 0; i < ga.u().size(); ++i)
    err = std::max(err, std::abs(ga.u()(i) - 0.5 * g(i % 2) * t * t));
  std::cout << "free body under gravity: max |u - g t^2/2| = " << err
            << " m (g t^2/2 = " << 0.5 * g.norm() * t * t << " m)\n";
  // Round-off: a rigid translation has no strain (f_int ~ 1e-16 E h), and constant acceleration
  // is generalized-alpha's exact solution; Newton stops at a relative residual of 1e-10.
  EXPECT_LT(err, 1e-10 * 0.5 * g.norm() * t * t);
  // IDA (BDF, variable order and step) on the same free body: a quadratic u is in the span
  // of BDF2, so the error is the tolerance's (rtol 1e-6 relative).
  IdaIntegrator ida(*sc.model, sc.loads.force, sc.ida);
  ida.start(zero, zero);
  ida.set_stop_time(0.1);
  ida.advance_to(0.1);
  double err_ida = 0.0;
  for (Eigen::Index i = 0; i < ida.u().size(); ++i)
    err_ida = std::max(err_ida, std::abs(ida.u()(i) - 0.5 * g(i % 2) * 0.01));
  std::cout << "free body under gravity, IDA: max |u - g t^2/2| = " << err_ida << " m\n";
  EXPECT_LT(err_ida, 1e-5 * 0.5 * g.norm() * 0.01);
}

TEST(FreeBody, DynamicBodyPulledAtOneEdgeMovesItsCentreOfMassAsFOverM) {
  // Traction (40, -100) Pa on the `tip` edge (x = 1, 0.1 m long): F = (4, -10) N/m on
  // m = 100 kg/m; the strip bends and rotates while its centre of mass accelerates uniformly.
  const Eigen::Vector2d F(4.0, -10.0);
  const double m = 1000.0 * 0.1;
  SolidCase sc =
      setup_solid_case(load_case("traction", free_strip("dynamic",
                                                        "[[solid.traction]]\ngroup = \"tip\"\n"
                                                        "value = [40.0, -100.0]\n")));
  const Model& model = *sc.model;
  // m_a: the consistent mass's row sums, rho int N_a dV (0 at tri6 corners).
  const Eigen::VectorXd ma = 1000.0 * model.nodal_volumes();
  ASSERT_NEAR(ma.sum(), m, 1e-10);
  GeneralizedAlpha ga(model, sc.loads.force, sc.dynamics);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  ga.start(zero, zero);
  double worst = 0.0, spread = 0.0;
  for (int n = 0; n < 10; ++n) {
    ga.step();
    const double t = ga.time();
    Eigen::Vector2d com = Eigen::Vector2d::Zero();
    for (Eigen::Index a = 0; a < ma.size(); ++a)
      for (int c = 0; c < 2; ++c) com(c) += ma(a) * ga.u()(2 * a + c) / m;
    worst = std::max(worst, (com - F / m * 0.5 * t * t).norm());
    // The body does deform: the tip edge's nodes do not all move alike.
    for (Eigen::Index a = 0; a < ma.size(); ++a)
      spread = std::max(spread, std::abs(ga.u()(2 * a + 1) - com(1)));
  }
  const double scale = F.norm() / m * 0.5 * 0.1 * 0.1;  // |u_com| at t = 0.1 s
  std::cout << "free body pulled at one edge: max |u_com - F t^2/(2m)| = " << worst
            << " m (|u_com| = " << scale << " m, nodes spread " << spread << " m about it)\n";
  EXPECT_GT(spread, 0.1 * scale);  // not a rigid translation
  // Newton's relative residual tolerance 1e-10 bounds the momentum error per step; 10 steps.
  EXPECT_LT(worst, 1e-9 * scale);
}

}  // namespace
}  // namespace partita::fem
