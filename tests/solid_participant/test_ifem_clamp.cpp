// [[dirichlet]] clamps on an immersed (IFEM) solid (partita/fem/participant.hpp): the clamped
// DOFs keep their displacement whatever velocity the fluid sends, and the force written there
// is minus the solid's nodal residual, the reaction that holds them.
//
// Static check: the cantilever clamped at X = 0 under its buoyant weight (rho_s - rho_f) g is
// solved standalone (static, density rho_s - rho_f); the IFEM solid is moved onto that
// equilibrium by two windows of constant velocity c = 2 u_s / (3 dt) (trapezoidal: u = dt c/2 +
// dt c = u_s, and a = 0 in the second window). There the free nodes exert no force on the fluid
// (f_int = G: equilibrium) and the clamped nodes carry the whole weight, sum F = (rho_s - rho_f)
// A g, which is the applied load: the fluid sees the clamp hold the body.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/participant.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {
namespace {

namespace fs = std::filesystem;
using partita::testing::fresh_dir;
using partita::testing::source;

const fs::path kDir = source("tests/solid_participant");
constexpr double kRhoS = 1000.0, kRhoF = 400.0, kG = -0.5;  // kg/m^3, m/s^2 (4 cm tip deflection)

// The cantilever (quad9 on beam.geo, SVK, E = 1 MPa) clamped at X = 0, under gravity (0, kG).
// participant: "" for a standalone static case of density rho_s - rho_f.
Config clamped_beam(const std::string& participant) {
  const fs::path dir = fresh_dir("fem-ifem-clamp");
  const bool ifem = !participant.empty();
  std::ofstream(dir / "solid.toml")
      << (ifem ? "[participant]\n" + participant + "\n" : "analysis = \"static\"\n") << R"(
[mesh]
file = "beam.geo"
size = 0.05
order = 2
cells = "quad"
[[materials]]
group = "beam"
model = "saint-venant-kirchhoff"
density = )"
      << (ifem ? kRhoS : kRhoS - kRhoF) << R"(
youngs_modulus = 1.0e6
poisson_ratio = 0.3
[[dirichlet]]
group = "clamp"
[body_force]
gravity = [0.0, )"
      << kG << "]\n"
      << (ifem ? "" : "[static]\nload_steps = 2\ntolerance = 1e-12\n");
  return Config::load(dir / "solid.toml", kDir);
}

TEST(IfemClamp, ClampedNodesHoldStillAndCarryTheWeightAtEquilibrium) {
  // Standalone equilibrium.
  SolidCase st = setup_solid_case(clamped_beam(""));
  const StaticResult res = solve_static(*st.model, st.loads, st.statics);
  const Eigen::VectorXd& us = res.u;
  ASSERT_GT(us.cwiseAbs().maxCoeff(), 0.01);  // m: a real deflection

  const Config s = clamped_beam("mode = \"ifem\"\nfluid_density = 400.0");
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  ImmersedSolid solid(sc, ps, s);
  const Model& model = *sc.model;
  ASSERT_EQ(solid.points(), model.mesh().nodes.size());  // point i is node i
  const std::vector<bool>& clamped = model.is_prescribed();
  const double dt = 0.01;
  std::vector<double> v(2 * solid.points());
  for (std::size_t k = 0; k < v.size(); ++k)
    // The fluid's velocity at the clamped nodes is not 0 (the clamp must override it).
    v[k] = clamped[k] ? 0.3 : 2.0 * us(static_cast<Eigen::Index>(k)) / (3.0 * dt);
  solid.solve_window(v, dt);
  solid.solve_window(v, dt);

  int n_clamped = 0;
  Eigen::Vector2d at_clamp = Eigen::Vector2d::Zero(), elsewhere = Eigen::Vector2d::Zero();
  double free_force = 0.0, du = 0.0;
  const auto F = solid.force();
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (clamped[k]) {
      EXPECT_EQ(solid.u()(static_cast<Eigen::Index>(k)), 0.0) << "clamped DOF " << k << " moved";
      EXPECT_EQ(solid.v()(static_cast<Eigen::Index>(k)), 0.0) << "clamped DOF " << k;
      at_clamp(static_cast<Eigen::Index>(k % 2)) += F[k];
      ++n_clamped;
    } else {
      du = std::max(
          du, std::abs(solid.u()(static_cast<Eigen::Index>(k)) - us(static_cast<Eigen::Index>(k))));
      elsewhere(static_cast<Eigen::Index>(k % 2)) += F[k];
      free_force = std::max(free_force, std::abs(F[k]));
    }
  }
  EXPECT_EQ(n_clamped, 2 * 5);  // the clamp edge's 5 quad9 nodes, both components
  const double weight = (kRhoS - kRhoF) * 1.0 * 0.1 * kG;  // N/m, the applied (buoyant) load
  std::cout << "IFEM clamp at equilibrium: sum F at the clamp = " << at_clamp.transpose()
            << " N/m, elsewhere = " << elsewhere.transpose() << " N/m (weight " << weight
            << "), max |F| at a free node " << free_force << ", max |u - u_static| " << du
            << " m\n";
  // u: the trapezoidal sum is exact, so round-off of u_s.
  EXPECT_LT(du, 1e-14);
  // The static solution's residual (tolerance 1e-12 relative) bounds the free nodes' force.
  EXPECT_LT(free_force, 1e-8 * std::abs(weight));
  // The clamp carries the weight: sum of forces = applied load.
  EXPECT_NEAR(at_clamp(1), weight, 1e-8 * std::abs(weight));
  EXPECT_NEAR(at_clamp(0), 0.0, 1e-8 * std::abs(weight));
  EXPECT_NEAR((at_clamp + elsewhere)(1), weight, 1e-10 * std::abs(weight));
}

TEST(IfemClamp, ClampsAreTakenByBothIfemModesTractionsAreNot) {
  for (const char* mode :
       {"mode = \"ifem\"\nfluid_density = 400.0", "mode = \"ifem-semi-implicit\""}) {
    const Config s = clamped_beam(mode);
    const ParticipantSettings ps = read_participant_settings(s);
    SolidCase sc = setup_participant_case(s, ps);
    ImmersedSolid solid(sc, ps, s);
    // A uniform velocity: the free nodes translate, the clamped ones stay; the beam strains near
    // the clamp, so the clamp's force (semi-implicit: -f_int) balances the rest's.
    std::vector<double> v(2 * solid.points(), 0.0);
    for (std::size_t i = 0; i < solid.points(); ++i) v[2 * i + 1] = -0.1;
    solid.solve_window(v, 0.01);
    const std::vector<bool>& clamped = sc.model->is_prescribed();
    double moved = 0.0;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (clamped[k]) {
        EXPECT_EQ(solid.u()(static_cast<Eigen::Index>(k)), 0.0);
      } else {
        moved = std::max(moved, std::abs(solid.u()(static_cast<Eigen::Index>(k))));
      }
    }
    EXPECT_NEAR(moved, 0.5 * 0.01 * 0.1, 1e-15);  // trapezoidal: dt (0 + v) / 2
  }
  const Config bad = clamped_beam("mode = \"ifem-semi-implicit\"");
  const fs::path dir = fresh_dir("fem-ifem-traction");
  std::ofstream(dir / "solid.toml")
      << testing::slurp(bad.file()) << "[[traction]]\ngroup = \"interface\"\nvalue = [0.0, 1.0]\n";
  const Config s = Config::load(dir / "solid.toml", kDir);
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  try {
    ImmersedSolid solid(sc, ps, s);
    FAIL() << "a traction on an immersed solid was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no [[traction]] condition"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace partita::fem
