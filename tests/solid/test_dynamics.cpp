// Generalized-alpha (Chung & Hulbert 1993) on a problem with an exact solution, and its
// observed order of accuracy.
// One quad4 bar element, 1 m x 0.1 m, linear elastic with nu = 0, clamped in x at X = 0 and
// held in y everywhere, so its two free DOFs (u_x at the free end) move together: one mode
//   m q'' + k q = f,  q(0) = q'(0) = 0  =>  q(t) = (f/k) (1 - cos(omega t)),  omega^2 = k/m,
// with k = 1^T K 1, m = 1^T M 1, f = 1^T f_ext from the assembled matrices. The error at
// t = 1.3 periods must fall by 4x per halving of dt (second order) for every rho_inf.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "fem_test_util.hpp"
#include "partita/fem/dynamic_solver.hpp"

namespace partita::fem {
namespace {

// eta: Kelvin-Voigt viscosity (Pa s). With lambda = 0 the viscous force is (eta/mu) K v, so the
// mode is m q'' + c q' + k q = f with c = (eta/mu) k, and for zeta = c/(2 m omega) < 1
//   q = (f/k) (1 - exp(-zeta omega t) (cos(wd t) + zeta omega / wd sin(wd t))),
//   wd = omega sqrt(1 - zeta^2).
double error_at_end(double rho_inf, int steps_per_period, double eta = 0.0) {
  Model model(test::bar_mesh());
  const double mu = 5e5;
  model.add_region("body", make_linear_elastic(0.0, mu), 1000.0, eta);
  model.constrain("clamp", {true, false, false}, {0, 0, 0});
  model.constrain("all", {false, true, false}, {0, 0, 0});
  model.finalize();
  EXPECT_EQ(model.num_free(), 2u);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(8);
  f(2) = f(4) = 10.0;  // N/m on u_x of nodes 1 and 2
  Eigen::VectorXd fint;
  SparseMatrix K;
  model.assemble(Eigen::VectorXd::Zero(8), fint, &K);
  const SparseMatrix M = model.mass();
  const Eigen::Vector2d one(1.0, 1.0);
  const double k = one.dot(K * one), m = one.dot(M * one), fq = 20.0;
  const double omega = std::sqrt(k / m), period = 2 * M_PI / omega;
  DynamicOptions opt;
  opt.time_step = period / steps_per_period;
  opt.rho_inf = rho_inf;
  opt.tolerance = 1e-13;
  GeneralizedAlpha ga(model, f, opt);
  ga.start(Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8));
  const int steps = static_cast<int>(std::lround(1.3 * steps_per_period));
  for (int n = 0; n < steps; ++n) ga.step();
  const double zeta = (eta / mu) * k / (2 * m * omega), wd = omega * std::sqrt(1 - zeta * zeta);
  const double t = ga.time();
  const double q = (fq / k) * (1 - std::exp(-zeta * omega * t) *
                                       (std::cos(wd * t) + zeta * omega / wd * std::sin(wd * t)));
  EXPECT_NEAR(ga.u()(2), ga.u()(4), 1e-14);
  return std::abs(ga.u()(2) - q) / (2 * fq / k);
}

TEST(GeneralizedAlpha, SecondOrderOnExactSolution) {
  for (double rho : {1.0, 0.8, 0.5, 0.0}) {
    const double e1 = error_at_end(rho, 40), e2 = error_at_end(rho, 80),
                 e3 = error_at_end(rho, 160);
    const double p1 = std::log2(e1 / e2), p2 = std::log2(e2 / e3);
    EXPECT_NEAR(p1, 2.0, 0.15) << "rho_inf " << rho << " errors " << e1 << " " << e2;
    EXPECT_NEAR(p2, 2.0, 0.1) << "rho_inf " << rho << " errors " << e2 << " " << e3;
    // 160 steps per period: phase error of the dissipative variants is largest at rho_inf = 0.
    EXPECT_LT(e3, 5e-3) << "rho_inf " << rho;
    std::cout << "rho_inf " << rho << ": errors " << e1 << " " << e2 << " " << e3 << ", orders "
              << p1 << " " << p2 << "\n";
  }
}

TEST(GeneralizedAlpha, SecondOrderWithKelvinVoigtDamping) {
  // k = 1e5 N/m, m = 33.3 kg/m, omega = 54.8 rad/s: eta = 2000 Pa s gives zeta = 0.11, so the
  // amplitude decays to 40 % over the 1.3 periods and an ignored viscosity would fail.
  for (double rho : {1.0, 0.5}) {
    const double e1 = error_at_end(rho, 40, 2000.0), e2 = error_at_end(rho, 80, 2000.0),
                 e3 = error_at_end(rho, 160, 2000.0);
    EXPECT_NEAR(std::log2(e1 / e2), 2.0, 0.15)
        << "rho_inf " << rho << " errors " << e1 << " " << e2;
    EXPECT_NEAR(std::log2(e2 / e3), 2.0, 0.1) << "rho_inf " << rho << " errors " << e2 << " " << e3;
    std::cout << "damped, rho_inf " << rho << ": errors " << e1 << " " << e2 << " " << e3 << "\n";
  }
}

TEST(GeneralizedAlpha, ReusesTheSymbolicAnalysis) {
  Model model(test::bar_mesh());
  model.add_region("body", make_saint_venant_kirchhoff(0.0, 5e5), 1000.0);
  model.constrain("clamp", {true, false, false}, {0, 0, 0});
  model.constrain("all", {false, true, false}, {0, 0, 0});
  model.finalize();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(8);
  f(2) = f(4) = 1e4;
  DynamicOptions opt;
  opt.time_step = 1e-3;
  GeneralizedAlpha ga(model, f, opt);
  ga.start(Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8));
  for (int n = 0; n < 20; ++n) ga.step();
  EXPECT_EQ(ga.symbolic_analyses(), 1);
  EXPECT_GT(ga.factorizations(), 20);
}

}  // namespace
}  // namespace partita::fem
