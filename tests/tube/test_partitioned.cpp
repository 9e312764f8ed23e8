// In-process partitioned Gauss-Seidel with constant relaxation below the stability bound
// converges, window by window, to the monolithic solution of the same discrete equations.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "monolithic.hpp"
#include "partitioned.hpp"
#include "stability.hpp"

using namespace partita::tube;
using Eigen::VectorXd;

// Reference set with the non-reflecting outlet (c = 94.14 m/s): kappa_tau = 0.0941, z_1 = 1.436
// (cot z = kappa z), lambda_1 = -54.7, so constant relaxation needs omega < 2/(1 + 54.7) = 0.0359.
// That bound holds at the reference state; along the run |p| reaches 280 m^2/s^2 and the
// tube law's slope dA/dp = 2A/(2c^2 - p) and the flow state move |lambda_1| by a few percent,
// enough that omega = 2/(2 + |lambda_1|) = 0.98 x bound diverged in window 4. We use
// omega = 0.7 x bound = 0.025: mode 1 then contracts by about 0.4, the slow modes by 1 - omega.
TEST(PartitionedTube, RelaxedGaussSeidelConvergesToTheMonolithicSolution) {
  FluidOptions fo;
  fo.outlet = Outlet::non_reflecting;
  const TubeLawOptions lo;
  const double c = std::sqrt(lo.wave_speed_squared());
  fo.outlet_wave_speed = c;
  fo.newton_tolerance = 1e-13;
  const double dt = 0.01, kappa = c * dt / fo.length;
  const double lambda1 = stability::lambda(kappa, stability::z_non_reflecting(1, kappa));
  const double bound = 2.0 / (1.0 + std::abs(lambda1));
  GaussSeidelOptions gs;
  gs.omega = 0.7 * bound;
  ASSERT_LT(gs.omega, bound);
  gs.tolerance = 1e-10;
  gs.max_iterations = 2000;

  const int windows = 100;  // the reference run, T = 1 s
  TubeFluid fluid(fo);
  TubeLaw wall(lo, fo.cells);
  MonolithicTube mono(fo, lo);
  double worst_area = 0.0, worst_pressure = 0.0, pressure_scale = 0.0;
  int total_iterations = 0;
  for (int n = 0; n < windows; ++n) {
    const WindowResult w = gauss_seidel_window(fluid, wall, fluid.state().area, dt, gs);
    ASSERT_TRUE(w.converged) << "window " << n << " after " << w.iterations() << " iterations";
    total_iterations += w.iterations();
    fluid.commit();
    wall.commit();
    mono.step(dt);
    worst_area =
        std::max(worst_area, (fluid.state().area - mono.state().area).cwiseAbs().maxCoeff());
    worst_pressure = std::max(
        worst_pressure, (fluid.state().pressure - mono.state().pressure).cwiseAbs().maxCoeff());
    pressure_scale = std::max(pressure_scale, mono.state().pressure.cwiseAbs().maxCoeff());
  }
  const double area_budget = windows * gs.tolerance * mono.state().area.norm();
  std::cout << "omega = " << gs.omega << " (bound " << bound << "), " << total_iterations / windows
            << " GS iterations per window; max |A - A_mono| = " << worst_area << " (budget "
            << area_budget << "), max |p - p_mono| = " << worst_pressure
            << " of |p| <= " << pressure_scale << "\n";
  EXPECT_LT(worst_area, area_budget);
  EXPECT_LT(worst_pressure, area_budget * lo.wave_speed_squared());
}

// Plain GS (omega = 1) on the same window diverges: the failure the bound predicts.
TEST(PartitionedTube, PlainGaussSeidelDivergesAtTheReferenceParameters) {
  FluidOptions fo;
  fo.outlet = Outlet::non_reflecting;
  fo.outlet_wave_speed = std::sqrt(TubeLawOptions{}.wave_speed_squared());
  TubeFluid fluid(fo);
  TubeLaw wall(TubeLawOptions{}, fo.cells);
  GaussSeidelOptions gs;
  gs.max_iterations = 30;
  const WindowResult w = gauss_seidel_window(fluid, wall, fluid.state().area, 0.01, gs);
  EXPECT_FALSE(w.converged);
  ASSERT_GE(w.iterations(), 2);
  EXPECT_GT(w.residuals[1], 10.0 * w.residuals[0]);
}
