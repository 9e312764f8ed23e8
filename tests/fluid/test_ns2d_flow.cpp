// Closed-form checks of the MAC Navier-Stokes solver: Taylor-Green vortex (order in space and
// time, discrete divergence) and plane Poiseuille flow (exact steady profile).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"
#include "flow_fixtures.hpp"

using namespace partita::ns2d;
using partita::test::periodic_box;
using partita::test::TaylorGreen;

namespace {

constexpr double kPi = std::numbers::pi;

std::unique_ptr<Solver> taylor_green(int n, double nu, double dt) {
  auto s = std::make_unique<Solver>(
      MacLayout(Grid::uniform(n, n, 0.0, 0.0, 2 * kPi, 2 * kPi), periodic_box()), nu);
  TaylorGreen tg{nu};
  s->set_initial([&](double x, double y) { return tg.u(x, y, 0.0); },
                 [&](double x, double y) { return tg.v(x, y, 0.0); },
                 [&](double x, double y) { return tg.p(x, y, -0.5 * dt); });
  return s;
}

// Max-norm error of u against the exact vortex after reaching t_end with step dt.
double tg_error(int n, double nu, double dt, double t_end) {
  auto s = taylor_green(n, nu, dt);
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < steps; ++k) s->step(dt);
  TaylorGreen tg{nu};
  const auto& m = s->layout();
  double e = 0.0;
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      e = std::max(
          e, std::abs(s->u()[m.u_index(i, j)] - tg.u(m.grid().xf(i), m.grid().yc(j), s->time())));
    }
  }
  return e;
}

}  // namespace

TEST(Ns2dTaylorGreen, SecondOrderInSpace) {
  // dt proportional to h^2 would be cleanest; dt = 0.02 h keeps the time error (O(dt^2))
  // three orders below the spatial one at these sizes, so the ratio measures space alone.
  const double nu = 0.05;
  const double t_end = 0.5;
  std::vector<double> err;
  for (int n : {16, 32, 64}) {
    const double h = 2 * kPi / n;
    const double dt = t_end / std::ceil(t_end / (0.1 * h));
    err.push_back(tg_error(n, nu, dt, t_end));
  }
  const double p1 = std::log2(err[0] / err[1]);
  const double p2 = std::log2(err[1] / err[2]);
  std::printf("Taylor-Green space: errors %.3e %.3e %.3e, orders %.3f %.3f\n", err[0], err[1],
              err[2], p1, p2);
  EXPECT_GT(p2, 1.8);
  EXPECT_LT(p2, 2.2);
}

TEST(Ns2dTaylorGreen, SecondOrderInTime) {
  // Self-convergence on one grid (the spatial error cancels in differences of solutions with
  // dt, dt/2, dt/4): order = log2(|u_dt - u_dt/2| / |u_dt/2 - u_dt/4|).
  const int n = 32;
  const double nu = 0.05;
  const double t_end = 1.0;
  std::vector<Vec> sol;
  for (double dt : {0.1, 0.05, 0.025}) {
    auto s = taylor_green(n, nu, dt);
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int k = 0; k < steps; ++k) s->step(dt);
    sol.push_back(s->u());
  }
  const auto [d1, d2, order] = partita::test::self_convergence(sol);
  std::printf("Taylor-Green time: differences %.3e %.3e, order %.3f\n", d1, d2, order);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(order, 2.2);
}

TEST(Ns2dTaylorGreen, DivergenceFreeToSolverTolerance) {
  auto s = taylor_green(32, 0.05, 0.05);
  for (int k = 0; k < 10; ++k) s->step(0.05);
  // |u| ~ 1 m/s, h ~ 0.2 m: a round-off-level divergence is ~1e-13 1/s.
  EXPECT_LT(s->max_divergence(), 1e-11);
}

TEST(Ns2dPoiseuille, ReachesExactParabolicProfile) {
  // Channel periodic in x, walls at y = 0 and y = H, driven by a body force g (m/s^2):
  // steady u(y) = g y (H - y) / (2 nu). Viscous time H^2/nu = 1 s; run to t = 3 s
  // (slowest mode decays as exp(-pi^2 nu t / H^2) ~ 1e-13).
  const double H = 1.0;
  const double nu = 1.0;
  const double gx = 8.0;
  std::vector<double> err;
  for (int n : {8, 16}) {
    BoundaryConditions bc;
    bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::wall,
               BoundaryKind::wall};
    Solver s(MacLayout(Grid::uniform(4, n, 0.0, 0.0, 0.5, H), bc), nu);
    s.set_body_force([&](double, double, double) { return gx; }, {});
    const double dt = 0.01;
    for (int k = 0; k < 300; ++k) s.step(dt);
    const auto& m = s.layout();
    double e = 0.0;
    for (int j = 0; j < m.ny(); ++j) {
      const double y = m.grid().yc(j);
      const double exact = gx * y * (H - y) / (2 * nu);
      for (int i = 0; i < m.nux(); ++i) e = std::max(e, std::abs(s.u()[m.u_index(i, j)] - exact));
    }
    EXPECT_LT(s.v().cwiseAbs().maxCoeff(), 1e-12);
    err.push_back(e);
  }
  std::printf("Poiseuille: max error %.3e (n=8), %.3e (n=16)\n", err[0], err[1]);
  // Peak velocity gx H^2 / (8 nu) = 1 m/s. The ghost-cell wall treatment makes the error of the
  // discrete steady profile O(h^2); the quadratic profile is otherwise reproduced exactly.
  EXPECT_LT(err[1], 2e-2);
  EXPECT_NEAR(std::log2(err[0] / err[1]), 2.0, 0.2);
}

TEST(Ns2dChannel, InflowOutflowKeepsParabola) {
  // Parabolic inflow, traction-free outflow: the developed profile is the inflow parabola.
  const double H = 1.0;
  const double nu = 0.5;
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::inflow, BoundaryKind::outflow, BoundaryKind::wall, BoundaryKind::wall};
  bc.inflow = parabolic_inflow(1.0, 0.0, H, 0.0);
  Solver s(MacLayout(Grid::uniform(32, 16, 0.0, 0.0, 2.0, H), bc), nu);
  s.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
  for (int k = 0; k < 400; ++k) s.step(0.01);
  const auto& m = s.layout();
  double e = 0.0;
  for (int j = 0; j < m.ny(); ++j) {
    const double y = m.grid().yc(j);
    e = std::max(e, std::abs(s.u()[m.u_index(m.nx(), j)] - 6.0 * y * (H - y)));
  }
  std::printf("Channel: outflow profile error %.3e, divergence %.3e\n", e, s.max_divergence());
  EXPECT_LT(e, 2e-2);
  EXPECT_LT(s.max_divergence(), 1e-10);
}

TEST(Ns2dChannel, InflowRampIsTheCosineRampOfTheTurekHronProfile) {
  // Turek & Hron 2006 (shared/reference/turek_hron.toml): U(y, t) = 1.5 Ubar 4 y (H - y) / H^2
  // times (1 - cos(pi t / T)) / 2 for t < T, then the full parabola; mean Ubar, peak 1.5 Ubar.
  const double ubar = 2.0, y0 = 0.1, H = 0.41, T = 2.0;
  const auto u = parabolic_inflow(ubar, y0, H, T);
  EXPECT_EQ(u(y0, 5.0), 0.0);       // no slip at both walls
  EXPECT_NEAR(u(y0 + H, 5.0), 0.0, 1e-14);
  EXPECT_NEAR(u(y0 + H / 2, T), 1.5 * ubar, 1e-13);  // the peak, reached at t = T
  EXPECT_NEAR(u(y0 + H / 2, 10 * T), 1.5 * ubar, 1e-13);
  EXPECT_EQ(u(y0 + H / 2, 0.0), 0.0);  // starts from rest
  EXPECT_NEAR(u(y0 + H / 2, T / 2), 0.75 * ubar, 1e-13);  // half way in time: half the peak
  // Smooth at t = T (zero slope): 1 - f(T - e) = (pi e / T)^2 / 4 to leading order.
  const double e = 1e-3 * T;
  EXPECT_NEAR(1.0 - u(y0 + H / 2, T - e) / (1.5 * ubar), std::pow(std::numbers::pi * 1e-3, 2) / 4,
              1e-9);
  // The mean over the channel is Ubar (midpoint rule, exact to O(n^-2) for a parabola).
  const int n = 1000;
  double mean = 0.0;
  for (int k = 0; k < n; ++k) mean += u(y0 + (k + 0.5) * H / n, T) / n;
  EXPECT_NEAR(mean, ubar, 1e-5);
  // No ramp: the full profile from t = 0.
  EXPECT_NEAR(parabolic_inflow(ubar, y0, H, 0.0)(y0 + H / 2, 0.0), 1.5 * ubar, 1e-13);
}

TEST(Ns2dTimeStep, FixedStepAboveCourantLimitIsAnError) {
  auto s = taylor_green(16, 0.05, 0.1);
  try {
    s->check_dt(1.0, 0.5);
    FAIL() << "no error";
  } catch (const partita::NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("dt = 1 s"), std::string::npos) << msg;
    EXPECT_NE(msg.find("limit 0.5"), std::string::npos) << msg;
  }
  EXPECT_NO_THROW(s->check_dt(0.1, 0.5));
}
