// Boundary conditions of a channel code against closed forms (docs/fluid_ns2d.md, "Boundary
// conditions"): plane Poiseuille flow driven by a pressure drop between a pressure inlet and the
// outflow (static and total pressure), and Couette flow under a sliding wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "partita/ns2d/solver.hpp"

using namespace partita::ns2d;

namespace {

// A channel of length L and height H (kinematic viscosity nu) from rest to steady flow under a
// pressure inlet west (kinematic pressure p_in, static or total) and the outflow east (p = 0).
struct Channel {
  double L = 2.0, H = 1.0, nu = 0.1;
  double p_in = 0.16;  // m^2/s^2 (p/rho)
  bool total = false;
};

std::unique_ptr<Solver> run_channel(const Channel& c, int nx, int ny, double dt, double end) {
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::pressure_inlet, BoundaryKind::outflow, BoundaryKind::wall,
             BoundaryKind::wall};
  bc.inlet_pressure = c.p_in;
  bc.inlet_total = c.total;
  auto s = std::make_unique<Solver>(MacLayout(Grid::uniform(nx, ny, 0.0, 0.0, c.L, c.H), bc),
                                    c.nu);
  s->set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
  const int steps = static_cast<int>(std::lround(end / dt));
  for (int k = 0; k < steps; ++k) s->step(dt);
  return s;
}

// Mean velocity through the inlet face and through the outflow face, m/s.
std::array<double, 2> mean_velocities(const Solver& s) {
  const auto& m = s.layout();
  double qi = 0.0, qo = 0.0;
  for (int j = 0; j < m.ny(); ++j) {
    qi += s.u()[m.u_index(0, j)] * m.grid().hy(j);
    qo += s.u()[m.u_index(m.nx(), j)] * m.grid().hy(j);
  }
  return {qi / m.grid().ly(), qo / m.grid().ly()};
}

// The largest departure of the field from x-invariance (u on every x-face of a row against the
// inlet face's), m/s.
double x_variation(const Solver& s) {
  const auto& m = s.layout();
  double e = 0.0;
  for (int j = 0; j < m.ny(); ++j) {
    for (int i = 1; i <= m.nx(); ++i) {
      e = std::max(e, std::abs(s.u()[m.u_index(i, j)] - s.u()[m.u_index(0, j)]));
    }
  }
  return e;
}

}  // namespace

TEST(Ns2dBoundary, PressureDrivenPoiseuilleConvergesAtSecondOrder) {
  // dp = p_in - 0 over L: u_max = (dp/L) H^2 / (8 mu), ubar = (2/3) u_max. With p_in = 0.16
  // m^2/s^2, L = 2, H = 1, nu = 0.1: u_max = 0.1 m/s (Re = 1). The flow is x-invariant, so the
  // error is the y discretization's: the discrete steady profile of the MAC wall ghost is
  // c (y (H - y) + h^2/4) (c = G / (2 nu)), so at odd ny the centre velocity is high by (h/H)^2
  // exactly and the mean by 2 (h/H)^2 (midpoint rule h^2/12 plus h^2/4). Grids ny = 9, 27, 81
  // (nx = ny); t = 20 s, where the slowest transient exp(-pi^2 nu t / H^2) is 3e-9. dt = 0.05 s:
  // at 81 x 81, nu dt / h^2 = 33, where Crank-Nicolson damps the stiffest modes by only
  // |1 - 33| / (1 + 33) = 0.94 a step; at dt = 0.1 s an x-varying remnant of the start was still
  // 1.8e-4 m/s at t = 20 s (measured), at 0.05 s it is 1e-8.
  const Channel c;
  const double umax = (c.p_in / c.L) * c.H * c.H / (8.0 * c.nu);
  double err_max[3], err_mean[3];
  const int grids[3] = {9, 27, 81};
  for (int g = 0; g < 3; ++g) {
    const int n = grids[g];
    const auto s = run_channel(c, n, n, 0.05, 20.0);
    const auto& m = s->layout();
    const double centre = s->u()[m.u_index(n / 2, n / 2)];  // y = H/2 at odd n
    const auto q = mean_velocities(*s);
    err_max[g] = (centre - umax) / umax;
    err_mean[g] = (q[0] - 2.0 / 3.0 * umax) / (2.0 / 3.0 * umax);
    std::printf("Poiseuille (static inlet) %2d x %2d: u_max %.8f (closed form %.8f, rel. error "
                "%.3e, (h/H)^2 = %.3e), ubar error %.3e, outflow ubar %.8f, x variation %.1e, "
                "divergence %.1e\n",
                n, n, centre, umax, err_max[g], 1.0 / (n * n), err_mean[g], q[1], x_variation(*s),
                s->max_divergence());
    // The discrete solution's own error (above), to 1 % of it: the transient and the solver
    // tolerances are far below.
    EXPECT_NEAR(err_max[g], 1.0 / (n * n), 0.01 / (n * n));
    EXPECT_NEAR(err_mean[g], 2.0 / (n * n), 0.02 / (n * n));
    EXPECT_NEAR(q[1], q[0], 1e-10);  // mass through
    EXPECT_LT(x_variation(*s), 1e-7);  // measured 1.1e-8 at 81 x 81 (above), 1e-16 below
  }
  for (int g = 0; g < 2; ++g) {
    const double order = std::log(err_max[g] / err_max[g + 1]) / std::log(3.0);
    std::printf("Poiseuille order u_max %.3f, ubar %.3f\n", order,
                std::log(err_mean[g] / err_mean[g + 1]) / std::log(3.0));
    EXPECT_NEAR(order, 2.0, 0.05);
  }
}

TEST(Ns2dBoundary, TotalPressureInletLosesTheDynamicPressureOfItsMeanVelocity) {
  // Total-pressure inlet p0: the static pressure held is p0 - ubar^2/2 (ubar lagged one step),
  // so the fully developed flow has dp = p0 - ubar^2/2 with ubar = dp H^2 / (12 mu L): the
  // quadratic H^2/(24 nu L) ubar^2 + ubar - p0 H^2/(12 nu L) = 0. p0 = 0.6 m^2/s^2, nu = 0.05:
  // ubar = 0.42481 m/s (Re = 8.5), 15 % below the 0.5 m/s of a static inlet at p0. Tolerance:
  // the discretization's 2 (h/H)^2 = 0.27 % at ny = 27 (previous test), doubled.
  Channel c;
  c.nu = 0.05;
  c.p_in = 0.6;
  c.total = true;
  const double a = c.H * c.H / (24.0 * c.nu * c.L), k = c.p_in * c.H * c.H / (12.0 * c.nu * c.L);
  const double ubar = (-1.0 + std::sqrt(1.0 + 4.0 * a * k)) / (2.0 * a);
  const auto s = run_channel(c, 27, 27, 0.05, 40.0);
  const auto q = mean_velocities(*s);
  std::printf("Total-pressure inlet: ubar %.6f, closed form %.6f (static inlet at p0: %.6f), "
              "rel. error %.3e, static pressure held %.6f\n",
              q[0], ubar, k, (q[0] - ubar) / ubar, s->inlet_static_pressure());
  EXPECT_NEAR(q[0], ubar, 2.0 * 2.0 / (27.0 * 27.0) * ubar);
  EXPECT_NEAR(s->inlet_static_pressure(), c.p_in - 0.5 * q[0] * q[0], 1e-12);
}

TEST(Ns2dBoundary, CouetteFlowUnderASlidingWallIsLinear) {
  // Periodic in x, the south wall at rest, the north wall sliding at U: u = U y / H. A linear
  // profile is exact in the MAC scheme (the wall ghost 2 U - u is the linear extrapolation), so
  // the only error is the transient exp(-pi^2 nu t / H^2): 1.5e-13 at nu t / H^2 = 3. Bound
  // 1e-10 U; checked on three grids, the step from rest, for both signs of U.
  for (int n : {8, 16, 32}) {
    for (double U : {1.0, -0.5}) {
      BoundaryConditions bc;
      bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::wall,
                 BoundaryKind::wall};
      bc.wall_speed[static_cast<std::size_t>(Side::north)] = U;
      const double H = 1.0, nu = 0.1;
      Solver s(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 2.0, H), bc), nu);
      s.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
      for (int k = 0; k < 300; ++k) s.step(0.1);
      const auto& m = s.layout();
      double e = 0.0;
      for (int j = 0; j < m.ny(); ++j) {
        for (int i = 0; i < m.nux(); ++i) {
          e = std::max(e, std::abs(s.u()[m.u_index(i, j)] - U * m.grid().yc(j) / H));
        }
      }
      std::printf("Couette %2d x %2d, U = %4.1f: max error %.2e m/s, max |v| %.1e\n", n, n, U, e,
                  s.v().cwiseAbs().maxCoeff());
      EXPECT_LT(e, 1e-10 * std::abs(U));
      EXPECT_LT(s.v().cwiseAbs().maxCoeff(), 1e-10 * std::abs(U));
    }
  }
}

namespace {

// Ghia, Ghia & Shin (1982), "High-Re solutions for incompressible flow using the Navier-Stokes
// equations and a multigrid method", J. Comput. Phys. 48, 387-411,
// doi:10.1016/0021-9991(82)90058-4, Table I: u/U along the vertical centre line x = L/2 of the
// lid-driven square cavity at Re = U L / nu = 100 (their 129 x 129 grid), interior points.
struct GhiaPoint {
  double y, u;
};
constexpr GhiaPoint kGhiaRe100[] = {
    {0.9766, 0.84123},  {0.9688, 0.78871},  {0.9609, 0.73722},  {0.9531, 0.68717},
    {0.8516, 0.23151},  {0.7344, 0.00332},  {0.6172, -0.13641}, {0.5000, -0.20581},
    {0.4531, -0.21090}, {0.2813, -0.15662}, {0.1719, -0.10150}, {0.1016, -0.06434},
    {0.0703, -0.04775}, {0.0625, -0.04192}, {0.0547, -0.03717}};

// The cavity [0, 1]^2 with the lid (north) at 1 m/s, nu = 0.01 m^2/s, run from rest until u
// changes by less than 1e-7 m/s per unit time (at most t = 40 s); the largest departure from
// Ghia's Table I of u on x = 1/2 (linear in y between the face values, and the lid's 1 above the
// last centre), and u at y = 0.4531, next to the minimum.
struct CavityResult {
  double error = 0.0, u_min = 0.0;
};
CavityResult cavity(int n) {
  BoundaryConditions bc;  // walls all round
  bc.wall_speed[static_cast<std::size_t>(Side::north)] = 1.0;
  Solver s(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), bc), 0.01);
  s.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
  const double dt = 0.5 / n;  // Courant 0.5 at the lid speed
  Vec last = s.u();
  for (int k = 0; s.time() < 40.0; ++k) {
    s.step(dt);
    if (k % 50 == 49) {
      if ((s.u() - last).cwiseAbs().maxCoeff() < 1e-7 * 50 * dt) break;
      last = s.u();
    }
  }
  const auto& m = s.layout();
  const auto& g = m.grid();
  CavityResult r;
  for (const auto& p : kGhiaRe100) {
    const double f = p.y * n - 0.5;  // position among the centres yc_j = (j + 1/2)/n
    const int j = std::clamp(static_cast<int>(std::floor(f)), 0, n - 1);
    const double ua = s.u()[m.u_index(n / 2, j)];
    const double ub = j + 1 < n ? s.u()[m.u_index(n / 2, j + 1)] : 1.0;  // the lid beyond
    const double yb = j + 1 < n ? g.yc(j + 1) : 1.0;
    const double u = ua + (ub - ua) * (p.y - g.yc(j)) / (yb - g.yc(j));
    if (p.y == 0.4531) r.u_min = u;
    r.error = std::max(r.error, std::abs(u - p.u));
  }
  std::printf("cavity Re = 100, %3d x %3d: t = %.2f s, max |u - Ghia| on x = 1/2: %.4f m/s, "
              "u(0.4531) = %.5f m/s (Ghia -0.21090)\n",
              n, n, s.time(), r.error, r.u_min);
  return r;
}

}  // namespace

TEST(Ns2dBoundary, LidDrivenCavityMatchesGhiaAtRe100) {
  // Measured: max |u - Ghia| 0.0188, 0.0020, 0.0038 m/s at 16^2, 32^2, 64^2 (0.0049 at 128^2,
  // 31 s, not run here): the solution converges at second order (u(0.4531) = -0.19394,
  // -0.20893, -0.21258, -0.21363 m/s from 16^2 to 128^2, differences in the ratio 4.1 and 3.5)
  // to a value Richardson puts at -0.2140, 0.003 beyond Ghia's -0.21090: their 129^2 grid's own
  // error, so the departure from the table stops falling at about 0.004. Bounds: 0.005 m/s on
  // 32^2 and 64^2 (Ghia's error plus ours at 64^2, 0.001 at the minimum), 0.025 on 16^2; the
  // order at the minimum between 1.7 and 2.3.
  const auto c16 = cavity(16), c32 = cavity(32), c64 = cavity(64);
  EXPECT_LT(c16.error, 0.025);
  EXPECT_LT(c32.error, 0.005);
  EXPECT_LT(c64.error, 0.005);
  const double order = std::log2((c32.u_min - c16.u_min) / (c64.u_min - c32.u_min));
  std::printf("cavity: order at the minimum %.2f, Richardson u_min %.5f m/s\n", order,
              c64.u_min + (c64.u_min - c32.u_min) / 3.0);
  EXPECT_GT(order, 1.7);
  EXPECT_LT(order, 2.3);
}

TEST(Ns2dBoundary, InflowOnTheEastKeepsItsParabolaFlowingWest) {
  // The mirror of Ns2dChannel.InflowOutflowKeepsParabola: a parabolic inflow of mean 1 m/s on the
  // east (directed west), leaving through a pressure inlet at p = 0 on the west, which holds
  // du/dx = 0 like the outflow. The developed profile at the exit is the inflow parabola to the
  // same O(h^2) bound (2e-2; measured 4.769e-3, as for the eastward channel).
  const double H = 1.0, nu = 0.5;
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::pressure_inlet, BoundaryKind::inflow, BoundaryKind::wall,
             BoundaryKind::wall};
  bc.inflows[static_cast<std::size_t>(Side::east)] = parabolic_inflow(1.0, 0.0, H, 0.0);
  Solver s(MacLayout(Grid::uniform(32, 16, 0.0, 0.0, 2.0, H), bc), nu);
  s.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
  for (int k = 0; k < 400; ++k) s.step(0.01);
  const auto& m = s.layout();
  double e = 0.0;
  for (int j = 0; j < m.ny(); ++j) {
    const double y = m.grid().yc(j);
    e = std::max(e, std::abs(s.u()[m.u_index(0, j)] + 6.0 * y * (H - y)));
  }
  const auto q = mean_velocities(s);
  std::printf("East inflow: exit profile error %.3e, mean velocities west %.6f east %.6f m/s\n",
              e, q[0], q[1]);
  EXPECT_LT(e, 2e-2);
  // The inflow parabola's mean over the faces: the midpoint rule of 6 y (1 - y), 1 + h^2/2.
  EXPECT_NEAR(q[1], -(1.0 + 0.5 / (16.0 * 16.0)), 1e-12);
  EXPECT_NEAR(q[0], q[1], 1e-10);
}

TEST(Ns2dBoundary, InflowThroughTheSouthLeavesThroughTheOutflow) {
  // A uniform inflow of 0.2 m/s through the whole south side of a 2 m x 1 m box, walls west and
  // north, the outflow east: the flow rate out is the 0.4 m^2/s in, to the projection's
  // round-off, at any time (also while the flow develops), and the south faces hold 0.2 m/s.
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::wall, BoundaryKind::outflow, BoundaryKind::inflow, BoundaryKind::wall};
  bc.inflows[static_cast<std::size_t>(Side::south)] = uniform_inflow(0.2, 0.0);
  Solver s(MacLayout(Grid::uniform(32, 16, 0.0, 0.0, 2.0, 1.0), bc), 0.05);
  s.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
  const auto& m = s.layout();
  for (int k = 0; k < 200; ++k) {
    s.step(0.02);
    if (k % 50 == 49) {
      const double q_out = mean_velocities(s)[1] * 1.0;
      std::printf("South inflow: t = %.1f s, outflow %.12f m^2/s (in: 0.4)\n", s.time(), q_out);
      EXPECT_NEAR(q_out, 0.4, 1e-10);
    }
  }
  for (int i = 0; i < m.nx(); ++i) EXPECT_EQ(s.v()[m.v_index(i, 0)], 0.2);
  EXPECT_LT(s.max_divergence(), 1e-10);
}
