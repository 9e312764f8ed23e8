// The monolithic reference solver: the reference parameter set runs, Newton is quadratic, and
// backward Euler shows first-order convergence in time.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "monolithic.hpp"

using namespace partita::tube;
using Eigen::VectorXd;

namespace {

// The reference set of elastic_tube_1d.toml: L = 10, N = 100, E = 1e4, r0 = 1/sqrt(pi),
// v_in = 10 + 3 sin(10 pi t), non-reflecting outlet with the tube's wave speed c = 94.14 m/s.
FluidOptions reference_fluid(Outlet outlet = Outlet::non_reflecting) {
  FluidOptions o;
  o.outlet = outlet;
  o.outlet_wave_speed = std::sqrt(TubeLawOptions{}.wave_speed_squared());
  return o;
}

// p at x = 5 m: the mean of the two cells whose centres straddle it (x = 4.95, 5.05).
double pressure_at_middle(const TubeFluid::State& s) {
  const auto n = s.pressure.size();
  return 0.5 * (s.pressure[n / 2 - 1] + s.pressure[n / 2]);
}

TubeFluid::State run(const FluidOptions& fo, double dt, double end_time) {
  MonolithicTube m(fo, TubeLawOptions{});
  const int steps = static_cast<int>(std::lround(end_time / dt));
  for (int n = 0; n < steps; ++n) m.step(dt);
  return m.state();
}

}  // namespace

TEST(MonolithicTube, ReferenceParametersRunToTheEndAndStayFinite) {
  for (Outlet outlet : {Outlet::non_reflecting, Outlet::fixed_pressure}) {
    MonolithicTube m(reference_fluid(outlet), TubeLawOptions{});
    std::size_t most_newton = 0;
    for (int n = 0; n < 100; ++n) {
      m.step(0.01);
      most_newton = std::max(most_newton, m.newton_history().size() - 1);
      const auto& s = m.state();
      ASSERT_TRUE(s.pressure.allFinite() && s.velocity.allFinite() && s.area.allFinite())
          << "step " << n;
      ASSERT_GT(s.area.minCoeff(), 0.5) << "step " << n;
      ASSERT_LT(s.area.maxCoeff(), 2.0) << "step " << n;
    }
    EXPECT_NEAR(m.state().time, 1.0, 1e-12);
    EXPECT_LE(most_newton, 8u);
    std::cout << (outlet == Outlet::fixed_pressure ? "fixed-pressure" : "non-reflecting")
              << ": p(x = 5, t = 1) = " << pressure_at_middle(m.state()) << " m^2/s^2, at most "
              << most_newton << " Newton iterations per step\n";
  }
}

// With the tube law substituted the system is genuinely nonlinear in p; the Newton history of
// a window must show r_{k+1} <= C r_k^2 (C = 1 in the scaled residual; observed about 0.2)
// while r_{k+1} is above round-off (1e-14), and the ratio r_{k+1}/r_k must fall.
TEST(MonolithicTube, NewtonConvergesQuadratically) {
  FluidOptions fo = reference_fluid();
  fo.newton_tolerance = 1e-14;
  MonolithicTube m(fo, TubeLawOptions{});
  for (int n = 0; n < 3; ++n) m.step(0.01);
  const auto& h = m.newton_history();
  ::testing::Test::RecordProperty("newton_history", ::testing::PrintToString(h));
  ASSERT_GE(h.size(), 4u) << ::testing::PrintToString(h);
  int checked = 0;
  for (std::size_t k = 0; k + 1 < h.size(); ++k) {
    if (h[k + 1] < 1e-14) break;  // round-off
    EXPECT_LT(h[k + 1], 1.0 * h[k] * h[k]) << ::testing::PrintToString(h);
    if (k > 0) {
      EXPECT_LT(h[k + 1] / h[k], h[k] / h[k - 1]) << ::testing::PrintToString(h);
    }
    ++checked;
  }
  EXPECT_GE(checked, 2);
}

// Backward Euler: the difference between solutions at dt and dt/2 falls like dt. Refinement
// 0.005, 0.0025, 0.00125, 0.000625 s on the reference grid, compared at t = 0.5 s (area and
// pressure, max-norm); each observed order log2(e(dt)/e(dt/2)) must lie in [0.8, 1.2]. (From
// dt = 0.01 the first ratio is still pre-asymptotic, 0.78: the 5 Hz inlet has 20 steps a period.)
TEST(MonolithicTube, TimeStepConvergenceIsFirstOrder) {
  const FluidOptions fo = reference_fluid();
  std::vector<TubeFluid::State> s;
  for (double dt : {0.005, 0.0025, 0.00125, 0.000625}) s.push_back(run(fo, dt, 0.5));
  for (std::size_t k = 0; k + 2 < s.size(); ++k) {
    const double ea0 = (s[k].area - s[k + 1].area).cwiseAbs().maxCoeff();
    const double ea1 = (s[k + 1].area - s[k + 2].area).cwiseAbs().maxCoeff();
    const double ep0 = (s[k].pressure - s[k + 1].pressure).cwiseAbs().maxCoeff();
    const double ep1 = (s[k + 1].pressure - s[k + 2].pressure).cwiseAbs().maxCoeff();
    const double order_a = std::log2(ea0 / ea1), order_p = std::log2(ep0 / ep1);
    std::cout << "dt = " << 0.005 / (1 << k) << ": observed order area " << order_a << ", pressure "
              << order_p << "\n";
    EXPECT_GE(order_a, 0.8);
    EXPECT_LE(order_a, 1.2);
    EXPECT_GE(order_p, 0.8);
    EXPECT_LE(order_p, 1.2);
  }
}
