// Immersed-boundary transfer and direct forcing: kernel moments, adjointness of spreading and
// interpolation, conservation of total force and torque, no-slip enforcement.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"

using namespace partita::ns2d;

namespace {

MacLayout periodic_layout(int n, double l) {
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic,
             BoundaryKind::periodic};
  return MacLayout(Grid::uniform(n, n, 0.0, 0.0, l, l), bc);
}

MacLayout channel_layout() {
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::inflow, BoundaryKind::outflow, BoundaryKind::wall, BoundaryKind::wall};
  bc.inflow = parabolic_inflow(1.0, 0.0, 1.0, 0.0);
  return MacLayout(Grid::uniform(40, 20, 0.0, 0.0, 2.0, 1.0), bc);
}

// Scattered points with random weights, away from the boundaries.
LagrangianPoints random_points(int n, double lo, double hi, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> pos(lo, hi), w(0.5e-3, 2e-3);
  LagrangianPoints p;
  for (int k = 0; k < n; ++k) {
    p.x.push_back(pos(gen));
    p.y.push_back(pos(gen));
    p.dv.push_back(w(gen));
  }
  return p;
}

Vec random_vec(Eigen::Index n, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> d;
  Vec x(n);
  for (auto& e : x) e = d(gen);
  return x;
}

}  // namespace

TEST(Ns2dDelta, KernelsSatisfyZerothAndFirstMoments) {
  for (auto k : {DeltaKernel::roma3, DeltaKernel::peskin4}) {
    for (double r : {0.0, 0.13, 0.5, 0.77, 0.999}) {
      double m0 = 0.0, m1 = 0.0;
      for (int j = -3; j <= 3; ++j) {
        m0 += delta_kernel(k, r - j);
        m1 += (r - j) * delta_kernel(k, r - j);
      }
      EXPECT_NEAR(m0, 1.0, 1e-14) << "r = " << r;
      EXPECT_NEAR(m1, 0.0, 1e-14) << "r = " << r;
    }
    EXPECT_EQ(delta_kernel(k, kernel_half_width(k) + 1e-9), 0.0);
  }
}

TEST(Ns2dDelta, SpreadingIsTheAdjointOfInterpolation) {
  for (auto layout : {periodic_layout(32, 1.0), channel_layout()}) {
    const auto pts = random_points(57, 0.3, 0.7, 3);
    for (auto k : {DeltaKernel::roma3, DeltaKernel::peskin4}) {
      Transfer tr(layout, pts, k);
      const Vec u = random_vec(layout.n_u(), 1);
      const Vec v = random_vec(layout.n_v(), 2);
      const Vec fx = random_vec(static_cast<Eigen::Index>(pts.size()), 4);
      const Vec fy = random_vec(static_cast<Eigen::Index>(pts.size()), 5);
      Vec gu, gv, ux, uy;
      tr.spread(fx, fy, gu, gv);
      tr.interpolate(u, v, ux, uy);
      const double h2 = layout.grid().dx() * layout.grid().dy();
      const Eigen::Map<const Vec> dv(pts.dv.data(), static_cast<Eigen::Index>(pts.size()));
      const double grid_side = h2 * (gu.dot(u) + gv.dot(v));
      const double point_side = fx.cwiseProduct(dv).dot(ux) + fy.cwiseProduct(dv).dot(uy);
      EXPECT_NEAR(grid_side, point_side, 1e-13 * std::abs(point_side) + 1e-16);
    }
  }
}

TEST(Ns2dDelta, SpreadingConservesForceAndTorque) {
  const auto layout = periodic_layout(40, 1.0);
  const auto& g = layout.grid();
  const auto pts = random_points(33, 0.3, 0.7, 9);
  const auto n = static_cast<Eigen::Index>(pts.size());
  const Vec fx = random_vec(n, 10);
  const Vec fy = random_vec(n, 11);
  for (auto k : {DeltaKernel::roma3, DeltaKernel::peskin4}) {
    Transfer tr(layout, pts, k);
    Vec gu, gv;
    tr.spread(fx, fy, gu, gv);
    const double h2 = g.dx() * g.dy();
    double Fx = 0, Fy = 0, T = 0, fX = 0, fY = 0, tq = 0;
    for (int j = 0; j < layout.ny(); ++j) {
      for (int i = 0; i < layout.nux(); ++i) {
        const double f = gu[layout.u_index(i, j)] * h2;
        Fx += f;
        T -= g.yc(j) * f;  // torque about the origin, z component: x f_y - y f_x
      }
    }
    for (int j = 0; j < layout.nvy(); ++j) {
      for (int i = 0; i < layout.nvx(); ++i) {
        const double f = gv[layout.v_index(i, j)] * h2;
        Fy += f;
        T += g.xc(i) * f;
      }
    }
    for (Eigen::Index q = 0; q < n; ++q) {
      const auto s = static_cast<std::size_t>(q);
      fX += fx[q] * pts.dv[s];
      fY += fy[q] * pts.dv[s];
      tq += (pts.x[s] * fy[q] - pts.y[s] * fx[q]) * pts.dv[s];
    }
    EXPECT_NEAR(Fx, fX, 1e-15 + 1e-13 * std::abs(fX));
    EXPECT_NEAR(Fy, fY, 1e-15 + 1e-13 * std::abs(fY));
    EXPECT_NEAR(T, tq, 1e-15 + 1e-13 * std::abs(tq));
  }
}

TEST(Ns2dDelta, PointTooCloseToAWallIsAnError) {
  LagrangianPoints p;
  p.x = {1.0};
  p.y = {0.01};
  p.dv = {1e-3};
  EXPECT_THROW(Transfer(channel_layout(), p, DeltaKernel::roma3), partita::Error);
}

TEST(Ns2dDirectForcing, HoldsAFixedCylinderAtRest) {
  // Uniform periodic flow past a fixed cylinder held by direct forcing; after the forcing the
  // interpolated velocity at the points is small against the free stream.
  const auto layout = periodic_layout(64, 1.0);
  Solver s(layout, 0.01);
  s.set_initial([](double, double) { return 1.0; }, [](double, double) { return 0.0; });
  const double h = layout.grid().dx();
  auto& body =
      s.add_body(circle_points(0.5, 0.5, 0.1, h), DeltaKernel::roma3, 3, std::numbers::pi * 0.01);
  for (int k = 0; k < 20; ++k) s.step(0.2 * h);
  Vec ux, uy;
  body.transfer().interpolate(s.u(), s.v(), ux, uy);
  const double slip = std::max(ux.cwiseAbs().maxCoeff(), uy.cwiseAbs().maxCoeff());
  std::printf("direct forcing: slip after projection %.3e m/s, before %.3e\n", slip, body.slip());
  EXPECT_LT(body.slip(), 0.05);
  EXPECT_LT(slip, 0.1);
  const auto f = body.body_force(1.0);
  EXPECT_GT(f[0], 0.0);  // drag along the flow
}

namespace {

// Couette flow between two immersed lines in a box periodic both ways: line A at y = a at
// rest, line B at y = b moving at U (m/s). Steady exact solution: u linear from 0 to U across
// [a, b] and back from U to 0 across the rest of the period. The kink at each line is smoothed
// over the delta support, so the max error is expected to fall as O(h).
double immersed_couette_error(int ny) {
  const double ly = 1.0;
  const double h = ly / ny;
  const double a = 0.2512;
  const double b = 0.7431;
  const double U = 1.0;
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic,
             BoundaryKind::periodic};
  Solver s(MacLayout(Grid::uniform(4, ny, 0.0, 0.0, 4 * h, ly), bc), 1.0);
  LagrangianPoints pts;
  for (double y : {a, b}) {
    for (int k = 0; k < 4; ++k) {
      pts.x.push_back((k + 0.3) * h);
      pts.y.push_back(y);
      pts.dv.push_back(h * h);
    }
  }
  auto& body = s.add_body(pts, DeltaKernel::roma3, 0, 0.0);
  Vec tx = Vec::Zero(8), ty = Vec::Zero(8);
  tx.tail(4).setConstant(U);
  body.set_target_velocity(tx, ty);
  for (int k = 0; k < 200; ++k) s.step(0.01);  // viscous time (b-a)^2/nu = 0.25 s
  const auto& m = s.layout();
  double e = 0.0;
  for (int j = 0; j < m.ny(); ++j) {
    const double y = m.grid().yc(j);
    const double exact = (y >= a && y <= b) ? U * (y - a) / (b - a)
                         : y > b            ? U * (1.0 - (y - b) / (ly - b + a))
                                            : U * (a - y) / (ly - b + a);
    e = std::max(e, std::abs(s.u()[m.u_index(0, j)] - exact));
  }
  return e;
}

}  // namespace

TEST(Ns2dDirectForcing, FirstOrderOrBetterNearTheBoundary) {
  const double e1 = immersed_couette_error(32);
  const double e2 = immersed_couette_error(64);
  const double e3 = immersed_couette_error(128);
  const double p1 = std::log2(e1 / e2);
  const double p2 = std::log2(e2 / e3);
  std::printf("immersed Couette: max errors %.3e %.3e %.3e, orders %.2f %.2f\n", e1, e2, e3, p1,
              p2);
  EXPECT_GT(p2, 0.9);
  EXPECT_LT(e3, 0.02);
}

TEST(Ns2dForcedPoints, SpreadForceChangesMomentumByImpulseAndReturnsVelocity) {
  // Fluid at rest in a periodic box; points push with a total force F (N/m). Convection,
  // diffusion and projection conserve momentum on a periodic MAC grid, so after n steps
  // rho sum(u) hx hy = n dt sum_k F_k exactly.
  const auto layout = periodic_layout(32, 1.0);
  Solver s(layout, 0.01);
  const double rho = 1000.0;
  const auto pts = random_points(12, 0.3, 0.7, 21);
  auto& fp = s.add_forced_points(pts, DeltaKernel::peskin4, rho);
  const Vec fx = random_vec(12, 22);
  const Vec fy = random_vec(12, 23);
  fp.set_force(fx, fy);
  const double dt = 0.01;
  for (int k = 0; k < 5; ++k) s.step(dt);
  const double h2 = layout.grid().dx() * layout.grid().dy();
  EXPECT_NEAR(rho * s.u().sum() * h2, 5 * dt * fx.sum(), 1e-12 * std::abs(fx.sum()) + 1e-14);
  EXPECT_NEAR(rho * s.v().sum() * h2, 5 * dt * fy.sum(), 1e-12 * std::abs(fy.sum()) + 1e-14);
  Vec ux, uy;
  Transfer(layout, pts, DeltaKernel::peskin4).interpolate(s.u(), s.v(), ux, uy);
  EXPECT_LT((fp.velocity_x() - ux).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((fp.velocity_y() - uy).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW(fp.set_force(Vec::Zero(3), Vec::Zero(3)), partita::Error);
}
