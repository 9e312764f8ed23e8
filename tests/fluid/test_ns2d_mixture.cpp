// Mixture density of the semi-implicit IFEM (solver.hpp, mixture.hpp; docs/fluid_ns2d.md,
// "Mixture density"): reduction to the constant-density solver, second order in space and
// time with a prescribed rho_bar(x, y), hydrostatics, the solid indicator, the stability at
// large density ratios that plain IFEM lacks, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"

using namespace partita::ns2d;

namespace {

constexpr double kPi = std::numbers::pi;

BoundaryConditions periodic_box() {
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic,
             BoundaryKind::periodic};
  return bc;
}

BoundaryConditions closed_box(double lid = 0.0) {
  BoundaryConditions bc;  // walls by default
  bc.wall_speed = {0.0, 0.0, 0.0, lid};
  return bc;
}

// Largest |a - b| over both face families.
double max_diff(const Solver& a, const Solver& b) {
  return std::max((a.u() - b.u()).cwiseAbs().maxCoeff(), (a.v() - b.v()).cwiseAbs().maxCoeff());
}

// Volume points on the cell centres (spacing h/m, area (h/m)^2) inside `inside(x, y)`.
template <class F>
LagrangianPoints lattice_points(const Grid& g, int m, F inside) {
  LagrangianPoints p;
  const double hx = g.dx() / m;
  const double hy = g.dy() / m;
  for (int j = 0; j < g.ny() * m; ++j) {
    for (int i = 0; i < g.nx() * m; ++i) {
      const double x = g.x0() + (i + 0.5) * hx;
      const double y = g.y0() + (j + 0.5) * hy;
      if (!inside(x, y)) continue;
      p.x.push_back(x);
      p.y.push_back(y);
      p.dv.push_back(hx * hy);
    }
  }
  return p;
}

// ---------------------------------------------------------------------------------------------
// Manufactured solution on the periodic [0, 2 pi]^2 with r = rho_bar/rho_f = 5.5 + 4.5 sin x sin y
// (from 1 to 10): u = sin x cos y T(t), v = -cos x sin y T(t), p = T(t) cos x cos y (p/rho_f),
// T = 1 + sin(2 t)/2; the force per unit mass is
//   f = du/dt + (u.grad)u + (grad p - nu lap u)/r,
// with (u.grad)u = T^2 (sin 2x, sin 2y)/2 and lap u = -2 u.
struct Manufactured {
  double nu;
  static double T(double t) { return 1.0 + 0.5 * std::sin(2.0 * t); }
  static double dT(double t) { return std::cos(2.0 * t); }
  static double r(double x, double y) { return 5.5 + 4.5 * std::sin(x) * std::sin(y); }
  double u(double x, double y, double t) const { return std::sin(x) * std::cos(y) * T(t); }
  double v(double x, double y, double t) const { return -std::cos(x) * std::sin(y) * T(t); }
  double p(double x, double y, double t) const { return T(t) * std::cos(x) * std::cos(y); }
  double fx(double x, double y, double t) const {
    const double sc = std::sin(x) * std::cos(y);
    return dT(t) * sc + 0.5 * T(t) * T(t) * std::sin(2 * x) +
           (-T(t) * sc + 2.0 * nu * T(t) * sc) / r(x, y);
  }
  double fy(double x, double y, double t) const {
    const double cs = std::cos(x) * std::sin(y);
    return -dT(t) * cs + 0.5 * T(t) * T(t) * std::sin(2 * y) +
           (-T(t) * cs - 2.0 * nu * T(t) * cs) / r(x, y);
  }
};

std::unique_ptr<Solver> manufactured(int n, double dt, MixturePressure mode) {
  const double nu = 0.05;
  auto s = std::make_unique<Solver>(
      MacLayout(Grid::uniform(n, n, 0.0, 0.0, 2 * kPi, 2 * kPi), periodic_box()), nu);
  const Manufactured ms{nu};
  s->set_mixture_density([](double x, double y) { return 1000.0 * Manufactured::r(x, y); },
                         1000.0);
  s->set_mixture_pressure(mode);
  s->set_initial([ms](double x, double y) { return ms.u(x, y, 0.0); },
                 [ms](double x, double y) { return ms.v(x, y, 0.0); },
                 [ms, dt](double x, double y) { return ms.p(x, y, -0.5 * dt); });
  s->set_body_force([ms](double x, double y, double t) { return ms.fx(x, y, t); },
                    [ms](double x, double y, double t) { return ms.fy(x, y, t); });
  return s;
}

double manufactured_error(const Solver& s) {
  const Manufactured ms{s.viscosity()};
  const auto& m = s.layout();
  const auto& g = m.grid();
  double e = 0.0;
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      e = std::max(e, std::abs(s.u()[m.u_index(i, j)] - ms.u(g.xf(i), g.yc(j), s.time())));
    }
  }
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) {
      e = std::max(e, std::abs(s.v()[m.v_index(i, j)] - ms.v(g.xc(i), g.yf(j), s.time())));
    }
  }
  return e;
}

void run_to(Solver& s, double dt, double t_end) {
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < steps; ++k) s.step(dt);
}

}  // namespace

TEST(Ns2dMixture, EqualDensitiesGiveTheConstantDensitySolver) {
  // rho_s = rho_f: r = 1 on every face, r0 = 1, the Dodd-Ferrante correction vanishes and the
  // Helmholtz diagonal is W; the step is the constant-density one up to the order of the
  // floating-point operations. Periodic Taylor-Green and a lid-driven box (wall ghosts, pinned
  // pressure), 20 steps; both pressure modes.
  const auto tg_u = [](double x, double y) { return std::sin(x) * std::cos(y); };
  const auto tg_v = [](double x, double y) { return -std::cos(x) * std::sin(y); };
  for (const auto mode :
       {MixturePressure::constant_coefficient, MixturePressure::variable_coefficient}) {
    for (int c = 0; c < 2; ++c) {
      const MacLayout layout =
          c == 0 ? MacLayout(Grid::uniform(24, 24, 0.0, 0.0, 2 * kPi, 2 * kPi), periodic_box())
                 : MacLayout(Grid::uniform(24, 20, 0.0, 0.0, 1.2, 1.0), closed_box(1.0));
      Solver ref(layout, 0.01);
      Solver mix(layout, 0.01);
      const Grid& g = layout.grid();
      // A solid disk of the fluid's density.
      const auto disk = lattice_points(g, 1, [&](double x, double y) {
        return std::hypot(x - g.x0() - 0.5 * g.lx(), y - g.y0() - 0.5 * g.ly()) < 0.3 * g.ly();
      });
      mix.set_solid(disk, DeltaKernel::roma3, 1000.0, 1000.0);
      mix.set_mixture_pressure(mode);
      if (c == 0) {
        ref.set_initial(tg_u, tg_v);
        mix.set_initial(tg_u, tg_v);
      }
      const double dt = c == 0 ? 0.05 : 0.01;
      for (int k = 0; k < 20; ++k) {
        ref.step(dt);
        mix.step(dt);
      }
      const double d = max_diff(ref, mix);
      const double dp = (ref.p() - mix.p()).cwiseAbs().maxCoeff();
      std::printf("rho_s = rho_f, case %d, mode %d: max |u_mix - u_ref| = %.2e, |p| %.2e\n", c,
                  static_cast<int>(mode), d, dp);
      // |u| <= 1 m/s: round-off of 20 steps is ~1e-14.
      EXPECT_LT(d, 1e-12);
      EXPECT_LT(dp, 1e-11);
      EXPECT_GT(ref.u().cwiseAbs().maxCoeff(), 0.1);  // something moved
    }
  }
}

TEST(Ns2dMixture, SecondOrderInSpaceWithAVaryingDensity) {
  // Manufactured solution above (density ratio 10). dt = 0.05 h keeps the time error well
  // below the spatial one. Bound: the asymptotic order is 2 (second-order MAC operators, the
  // density multiplies the rows pointwise); 1.8 allows the pre-asymptotic deviation seen in the
  // constant-density Taylor-Green test (1.97, 1.99).
  const double t_end = 0.5;
  for (const auto mode :
       {MixturePressure::constant_coefficient, MixturePressure::variable_coefficient}) {
    std::vector<double> err;
    for (int n : {16, 32, 64}) {
      const double h = 2 * kPi / n;
      const double dt = t_end / std::ceil(t_end / (0.05 * h));
      auto s = manufactured(n, dt, mode);
      run_to(*s, dt, t_end);
      err.push_back(manufactured_error(*s));
      EXPECT_LT(s->max_divergence(), 1e-11);
    }
    const double p1 = std::log2(err[0] / err[1]);
    const double p2 = std::log2(err[1] / err[2]);
    std::printf("mixture space (mode %d): errors %.3e %.3e %.3e, orders %.3f %.3f\n",
                static_cast<int>(mode), err[0], err[1], err[2], p1, p2);
    EXPECT_GT(p1, 1.8);
    EXPECT_GT(p2, 1.8);
    EXPECT_LT(p2, 2.2);
  }
}

TEST(Ns2dMixture, SecondOrderInTimeWithAVaryingDensity) {
  // Self-convergence on the 32^2 grid (the spatial error cancels in the differences):
  // order = log2(|u_dt - u_dt/2| / |u_dt/2 - u_dt/4|). Bound: AB2 + Crank-Nicolson + the
  // rotational incremental projection are second order; the Dodd-Ferrante split adds
  // dt (1/r - 1/r0) G (p^{n+1/2} - p^) = O(dt^3) per step, second order globally.
  const int n = 32;
  const double t_end = 1.0;
  for (const auto mode :
       {MixturePressure::constant_coefficient, MixturePressure::variable_coefficient}) {
    std::vector<Vec> sol;
    std::vector<double> err;
    for (double dt : {0.04, 0.02, 0.01}) {
      auto s = manufactured(n, dt, mode);
      run_to(*s, dt, t_end);
      Vec uv(s->u().size() + s->v().size());
      uv << s->u(), s->v();
      sol.push_back(uv);
      err.push_back(manufactured_error(*s));
    }
    const double d1 = (sol[0] - sol[1]).cwiseAbs().maxCoeff();
    const double d2 = (sol[1] - sol[2]).cwiseAbs().maxCoeff();
    const double order = std::log2(d1 / d2);
    std::printf(
        "mixture time (mode %d): differences %.3e %.3e, order %.3f; errors vs exact %.3e %.3e "
        "%.3e\n",
        static_cast<int>(mode), d1, d2, order, err[0], err[1], err[2]);
    EXPECT_GT(order, 1.8);
    EXPECT_LT(order, 2.2);
  }
}
