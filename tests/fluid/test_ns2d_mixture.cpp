// Mixture density of the semi-implicit IFEM (solver.hpp, mixture.hpp; docs/fluid_ns2d.md,
// "Mixture density"): reduction to the constant-density solver, second order in space and
// time with a prescribed rho_bar(x, y), hydrostatics, the solid indicator, the stability at
// large density ratios that plain IFEM lacks, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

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
// Manufactured solution on the periodic [0, 2 pi]^2 with r = rho_bar/rho_f
// = (q + 1)/2 + (q - 1)/2 sin x sin y, from 1 to the ratio q (10 unless said): u = sin x cos y T(t), v = -cos x sin y T(t), p = T(t) cos x cos y (p/rho_f),
// T = 1 + sin(2 t)/2; the force per unit mass is
//   f = du/dt + (u.grad)u + (grad p - nu lap u)/r,
// with (u.grad)u = T^2 (sin 2x, sin 2y)/2 and lap u = -2 u.
struct Manufactured {
  double nu;
  double q = 10.0;
  static double T(double t) { return 1.0 + 0.5 * std::sin(2.0 * t); }
  static double dT(double t) { return std::cos(2.0 * t); }
  double r(double x, double y) const {
    return 0.5 * (q + 1.0) + 0.5 * (q - 1.0) * std::sin(x) * std::sin(y);
  }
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

std::unique_ptr<Solver> manufactured(int n, double dt, MixturePressure mode, double q = 10.0) {
  const double nu = 0.05;
  auto s = std::make_unique<Solver>(
      MacLayout(Grid::uniform(n, n, 0.0, 0.0, 2 * kPi, 2 * kPi), periodic_box()), nu);
  const Manufactured ms{nu, q};
  s->set_mixture_density([ms](double x, double y) { return 1000.0 * ms.r(x, y); }, 1000.0);
  s->set_mixture_pressure(mode);
  s->set_initial([ms](double x, double y) { return ms.u(x, y, 0.0); },
                 [ms](double x, double y) { return ms.v(x, y, 0.0); },
                 [ms, dt](double x, double y) { return ms.p(x, y, -0.5 * dt); });
  s->set_body_force([ms](double x, double y, double t) { return ms.fx(x, y, t); },
                    [ms](double x, double y, double t) { return ms.fy(x, y, t); });
  return s;
}

double manufactured_error(const Solver& s, double q = 10.0) {
  const Manufactured ms{s.viscosity(), q};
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

TEST(Ns2dMixture, TimeErrorOfBothProjectionsAtDensityRatiosUpTo1000) {
  // The manufactured solution at q = 10, 100, 1000 on 32^2, dt = 0.04 ... 0.005 to t = 1:
  // differences of successive solutions (the time error of the coarser one, about).
  // Variable-coefficient: second order at every ratio. Dodd-Ferrante: converges, but its
  // splitting error is fed back through the extrapolated pressure with the gain r/r0 of the
  // relaxation e^{n+1} = 2 b e^n - b e^{n-1} (b = 1 - r0/r; a forced error is amplified by
  // 1/(1 - b) = r/r0), so it is larger and reaches its asymptotic order later as q grows
  // (table in docs/fluid_ns2d.md, "Mixture density").
  for (const double q : {10.0, 100.0, 1000.0}) {
    std::array<std::array<double, 3>, 2> d{};
    for (const auto mode :
         {MixturePressure::constant_coefficient, MixturePressure::variable_coefficient}) {
      std::vector<Vec> sol;
      for (double dt : {0.04, 0.02, 0.01, 0.005}) {
        auto s = manufactured(32, dt, mode, q);
        run_to(*s, dt, 1.0);
        Vec uv(s->u().size() + s->v().size());
        uv << s->u(), s->v();
        sol.push_back(uv);
      }
      auto& dm = d[static_cast<std::size_t>(mode)];
      for (std::size_t k = 0; k < 3; ++k) dm[k] = (sol[k] - sol[k + 1]).cwiseAbs().maxCoeff();
      std::printf("q = %6g, %s: differences %.3e %.3e %.3e\n", q,
                  mode == MixturePressure::constant_coefficient ? "Dodd-Ferrante " : "variable-coef.",
                  dm[0], dm[1], dm[2]);
    }
    const auto& df = d[0];
    const auto& vc = d[1];
    EXPECT_NEAR(std::log2(vc[1] / vc[2]), 2.0, 0.2) << q;
    EXPECT_LT(df[2], df[1]) << q;
    EXPECT_LT(df[1], df[0]) << q;
  }
}

TEST(Ns2dMixture, StratifiedBoxUnderGravityStaysAtRest) {
  // r(y) = 10 - 9 (1 + tanh((y - 1/2)/0.1))/2 (heavy below, ratio 10), gravity g = -9.81 m/s^2
  // in y, on [0, 1/4] x [0, 1] with walls at y = 0, 1. r g depends on y only, so it is a
  // discrete gradient and the exact discrete state is u = 0 with
  //     p_j - p_{j-1} = dy r(y_j) g   on the y-faces.
  // (1) Periodic in x, started at rest with p = 0: each column is one-dimensional and its only
  //     solenoidal field with v = 0 on the walls is zero, so both projections keep u = 0 to
  //     round-off in every step while the pressure converges. The variable-coefficient one
  //     reaches it at once (up to the rotational term's nu dt/h^2 transient); Dodd-Ferrante
  //     relaxes: with e = G p - r g on a face and b = 1 - r0/r,
  //         e^{n+1} = 2 b e^n - b e^{n-1} (+ O(nu dt k^2) for rough modes),  |roots| = sqrt(b),
  //     so the error decays like sqrt(1 - 1/r_max)^n = 0.949^n (measured below).
  // (2) Walls all round, started from the discrete hydrostatic pressure: stays at rest to
  //     round-off. (Started from p = 0 instead, the no-slip side walls make the first
  //     predictors non-solenoidal in 2D and the box sloshes while p converges (6e-3 m/s after
  //     the first step with nu = 0.01; 4e-3 with r = 1): a start-up transient of the pressure-correction
  //     scheme, not of the density.)
  const double g = -9.81;
  const auto r = [](double y) { return 10.0 - 4.5 * (1.0 + std::tanh((y - 0.5) / 0.1)); };
  // p(y) - p(1/2) = g int_{1/2}^y r = g [5.5 (y - 1/2) - 0.45 ln cosh((y - 1/2)/0.1)] (p/rho_f).
  const auto p_exact = [&](double y) {
    return g * (5.5 * (y - 0.5) - 0.45 * std::log(std::cosh((y - 0.5) / 0.1)));
  };
  const int n = 32;
  const double dt = 0.01;
  for (const auto mode :
       {MixturePressure::constant_coefficient, MixturePressure::variable_coefficient}) {
    for (int walls = 0; walls < 2; ++walls) {
      BoundaryConditions bc = closed_box();
      if (walls == 0) {
        bc.set(Side::west, BoundaryKind::periodic);
        bc.set(Side::east, BoundaryKind::periodic);
      }
      Solver s(MacLayout(Grid::uniform(8, n, 0.0, 0.0, 0.25, 1.0), bc), 1e-3);
      const auto& m = s.layout();
      const auto& gr = m.grid();
      s.set_mixture_density([&](double, double y) { return 1.2 * r(y); }, 1.2);
      s.set_mixture_pressure(mode);
      s.set_body_force({}, [&](double, double, double) { return g; });
      const auto hydro_error = [&]() {  // max |p_j - p_{j-1} - dy r g|
        double e = 0.0;
        for (int j = 1; j < n; ++j) {
          for (int i = 0; i < m.nx(); ++i) {
            const double dp = s.p()[m.p_index(i, j)] - s.p()[m.p_index(i, j - 1)];
            e = std::max(e, std::abs(dp - gr.dy() * r(gr.yf(j)) * g));
          }
        }
        return e;
      };
      if (walls == 1) {  // the discrete hydrostatic pressure
        std::vector<double> ph(n, 0.0);
        for (int j = 1; j < n; ++j) ph[j] = ph[j - 1] + gr.dy() * r(gr.yf(j)) * g;
        s.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; },
                      [&](double, double y) { return ph[static_cast<std::size_t>(y * n)]; });
      }
      double umax = 0.0;
      std::vector<double> err;
      const int steps = (mode == MixturePressure::constant_coefficient && walls == 0) ? 700 : 50;
      for (int k = 0; k < steps; ++k) {
        s.step(dt);
        umax = std::max(umax, std::max(s.u().cwiseAbs().maxCoeff(), s.v().cwiseAbs().maxCoeff()));
        err.push_back(hydro_error());
      }
      // The closed form (midpoint rule: error at most (1/2) h^2/24 max |r'' g| on each half,
      // max |r''| = 4.5 * 0.770 / 0.01 with max |tanh''| = 4/(3 sqrt 3)).
      double e_exact = 0.0;
      const double p_mid = 0.5 * (s.p()[m.p_index(0, n / 2 - 1)] + s.p()[m.p_index(0, n / 2)]);
      const double c_mid = 0.5 * (p_exact(gr.yc(n / 2 - 1)) + p_exact(gr.yc(n / 2)));
      for (int j = 0; j < n; ++j) {
        e_exact = std::max(e_exact, std::abs(s.p()[m.p_index(3, j)] - p_mid -
                                             (p_exact(gr.yc(j)) - c_mid)));
      }
      const double bound = 0.5 * gr.dy() * gr.dy() / 24.0 * 4.5 * (4.0 / (3.0 * std::sqrt(3.0))) /
                           0.01 * std::abs(g) * 2.0;
      std::printf(
          "hydrostatics (mode %d, %s): max |u| %.2e, |dp - dy r g| %.2e, |p - closed form| "
          "%.2e (bound %.2e, p range %.1f)\n",
          static_cast<int>(mode), walls ? "walls, hydrostatic start" : "periodic x, p = 0",
          umax, err.back(), e_exact, bound, std::abs(p_exact(0) - p_exact(1)));
      EXPECT_LT(umax, 1e-13);         // g dt = 0.1 m/s: round-off
      EXPECT_LT(err.back(), 1e-11);  // dp ~ 3 m^2/s^2 per cell
      EXPECT_LT(e_exact, bound);
      if (mode == MixturePressure::constant_coefficient && walls == 0) {
        // Envelope decay rate over steps 100..400 against sqrt(1 - r0/r_max).
        auto env = [&](int k) { return *std::max_element(err.begin() + k - 10, err.begin() + k + 10); };
        const double rate = std::pow(env(400) / env(100), 1.0 / 300.0);
        const double rmax = r(gr.yf(1)), b = 1.0 - 1.0 / rmax;
        std::printf("Dodd-Ferrante relaxation: measured %.4f per step, sqrt(1 - r0/r_max) = %.4f\n",
                    rate, std::sqrt(b));
        EXPECT_NEAR(rate, std::sqrt(b), 0.01);
      }
    }
  }
}

TEST(Ns2dMixtureIndicator, SumsToTheSolidAreaExactly) {
  // Irregular volume points (rings of a polar disk, areas of the annular sectors): the
  // kernels' zeroth moment makes sum_f I_f hx hy = sum_k dV_k on each face family.
  const Grid g = Grid::uniform(40, 32, 0.0, 0.0, 1.25, 1.0);
  const MacLayout m(g, closed_box());
  LagrangianPoints p;
  const double R = 0.3, h = g.dx();
  const int rings = static_cast<int>(std::ceil(R / h));
  for (int a = 0; a < rings; ++a) {
    const double r0 = R * a / rings, r1 = R * (a + 1) / rings;
    const int ns = std::max(1, static_cast<int>(std::lround(kPi * (r0 + r1) / h)));
    for (int b = 0; b < ns; ++b) {
      const double th = 2 * kPi * (b + 0.37 * a) / ns;
      const double rm = 0.5 * (r0 + r1);
      p.x.push_back(0.6 + rm * std::cos(th));
      p.y.push_back(0.5 + rm * std::sin(th));
      p.dv.push_back(kPi * (r1 * r1 - r0 * r0) / ns);
    }
  }
  for (const auto k : {DeltaKernel::roma3, DeltaKernel::peskin4}) {
    const Indicator ind = solid_indicator(m, p, k);
    const double area = kPi * R * R;  // = sum dV
    const double su = ind.u.sum() * g.dx() * g.dy();
    const double sv = ind.v.sum() * g.dx() * g.dy();
    std::printf("indicator sums: %.15f %.15f, area %.15f, max I %.4f, min I %.2e\n", su, sv, area,
                ind.u.maxCoeff(), ind.u.minCoeff());
    EXPECT_NEAR(su, area, 1e-14);
    EXPECT_NEAR(sv, area, 1e-14);
    EXPECT_GE(ind.u.minCoeff(), 0.0);
    EXPECT_GE(ind.v.minCoeff(), 0.0);
  }
}

TEST(Ns2dMixtureIndicator, IsOneInsideZeroOutsideWithTheKernelsWidth) {
  // Lattice volume points (spacing h/m, area (h/m)^2). Per direction the kernel's zeroth moment
  // holds for every shift, so a face whose kernel support (half width w = 1.5 h for roma3, 2 h
  // for peskin4) meets only solid points has I = 1 exactly, one whose support meets none I = 0.
  // (1) Half-plane x < x_s of cell-centre points (m = 1), periodic in y: I = 1 for
  //     x_f <= x_s - (w - h/2), 0 for x_f >= x_s + (w - h/2), strictly between inside, and 1/2
  //     at x_f = x_s (phi is even): the transition is the kernel's support less one point
  //     spacing, 2h (roma3) and 3h (peskin4).
  const Grid g = Grid::uniform(32, 8, 0.0, 0.0, 1.0, 0.25);
  BoundaryConditions bc = periodic_box();
  const MacLayout m(g, bc);
  const double h = g.dx();
  for (const auto k : {DeltaKernel::roma3, DeltaKernel::peskin4}) {
    const double w = kernel_half_width(k) - 0.5;  // in h
    const double xs = 0.5;                       // a face
    const Indicator ind =
        solid_indicator(m, lattice_points(g, 1, [&](double x, double) { return x > 0.2 && x < xs; }), k);
    double lo = 1e9, hi = -1e9;  // the transition band seen on the faces
    for (int j = 0; j < m.nuy(); ++j) {
      for (int i = 0; i < m.nux(); ++i) {
        const double x = g.xf(i);
        const double I = ind.u[m.u_index(i, j)];
        if (x < 0.35) continue;  // away from the strip's other edge
        if (x <= xs - w * h + 1e-12) {
          EXPECT_NEAR(I, 1.0, 1e-14) << x;
        }
        if (x >= xs + w * h - 1e-12) {
          EXPECT_EQ(I, 0.0) << x;
        }
        if (I > 1e-14 && I < 1.0 - 1e-14) {
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        if (std::abs(x - xs) < 1e-12) {
          EXPECT_NEAR(I, 0.5, 1e-14);
        }
      }
    }
    for (int j = 0; j < m.nvy(); ++j) {  // v-faces sit at the centres, h/2 off the faces
      for (int i = 0; i < m.nvx(); ++i) {
        const double x = g.xc(i);
        if (x < 0.35) continue;
        const double I = ind.v[m.v_index(i, j)];
        if (x <= xs - w * h + 1e-12) {
          EXPECT_NEAR(I, 1.0, 1e-14) << x;
        }
        if (x >= xs + w * h - 1e-12) {
          EXPECT_EQ(I, 0.0) << x;
        }
        if (I > 1e-14 && I < 1.0 - 1e-14) {
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
    }
    std::printf("indicator transition (%s): faces with 0 < I < 1 from x_s%+.2fh to x_s%+.2fh\n",
                k == DeltaKernel::roma3 ? "roma3" : "peskin4", (lo - xs) / h, (hi - xs) / h);
    EXPECT_NEAR(lo - xs, -(w - 0.5) * h, 1e-12);  // the innermost strictly-between face
    EXPECT_NEAR(hi - xs, (w - 0.5) * h, 1e-12);
  }
  // (2) A disk of radius R of points at spacing h/2 (area h^2/4): I = 1 where the support
  //     square lies inside the disk (distance + w sqrt 2 <= R), 0 where it lies outside
  //     (distance - w sqrt 2 >= R).
  const Grid gd = Grid::uniform(32, 32, 0.0, 0.0, 1.0, 1.0);
  const MacLayout md(gd, closed_box());
  const double R = 0.3;
  const auto in_disk = [&](double x, double y) { return std::hypot(x - 0.5, y - 0.5) < R; };
  const Indicator ind = solid_indicator(md, lattice_points(gd, 2, in_disk), DeltaKernel::roma3);
  const double reach = 1.5 * std::sqrt(2.0) * gd.dx();
  int ones = 0, zeros = 0, between = 0;
  for (int j = 0; j < md.nuy(); ++j) {
    for (int i = 0; i < md.nux(); ++i) {
      const double d = std::hypot(gd.xf(i) - 0.5, gd.yc(j) - 0.5);
      const double I = ind.u[md.u_index(i, j)];
      if (d + reach <= R) {
        EXPECT_NEAR(I, 1.0, 1e-14);
        ++ones;
      } else if (d - reach >= R) {
        EXPECT_EQ(I, 0.0);
        ++zeros;
      } else {
        EXPECT_GE(I, 0.0);
        EXPECT_LE(I, 1.0 + 1e-14);  // a lattice of points never exceeds the full cover
        ++between;
      }
    }
  }
  EXPECT_GT(ones, 100);
  EXPECT_GT(zeros, 100);
  EXPECT_GT(between, 50);
}

TEST(Ns2dMixture, BadInputIsAnErrorNamingTheValue) {
  const Grid g = Grid::uniform(16, 16, 0.0, 0.0, 1.0, 1.0);
  Solver s(MacLayout(g, closed_box()), 0.01);
  const auto& m = s.layout();
  auto expect_error = [](auto&& f, const std::string& what) {
    try {
      f();
      ADD_FAILURE() << "no error for " << what;
    } catch (const partita::Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Vec ru = Vec::Constant(m.n_u(), 1000.0), rv = Vec::Constant(m.n_v(), 1000.0);
  ru[m.u_index(3, 5)] = -5.0;
  expect_error([&] { s.set_mixture_density(ru, rv, 1000.0); }, "rho_bar = -5 kg/m^3 on the x-face (3, 5)");
  ru[m.u_index(3, 5)] = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { s.set_mixture_density(ru, rv, 1000.0); }, "rho_bar = nan");
  ru[m.u_index(3, 5)] = 1000.0;
  expect_error([&] { s.set_mixture_density(ru, rv, -1.0); }, "fluid density must be finite and positive, got -1");
  expect_error([&] { s.set_mixture_density(Vec::Ones(3), rv, 1000.0); }, "got 3 x-face");
  EXPECT_FALSE(s.has_mixture());  // nothing was taken from the failed calls

  LagrangianPoints p = lattice_points(g, 1, [](double x, double y) { return std::hypot(x - 0.5, y - 0.5) < 0.2; });
  expect_error([&] { s.set_solid(p, DeltaKernel::roma3, 1000.0, -2.0); }, "solid density must be finite and positive, got -2");
  expect_error([&] { s.set_solid(p, DeltaKernel::roma3, 1000.0, std::numeric_limits<double>::infinity()); }, "solid density");
  LagrangianPoints bad = p;
  bad.x[3] = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { s.set_solid(bad, DeltaKernel::roma3, 1000.0, 2000.0); }, "volume point 3 has position (nan");
  bad = p;
  bad.dv[4] = 0.0;
  expect_error([&] { s.set_solid(bad, DeltaKernel::roma3, 1000.0, 2000.0); }, "area dV = 0");
  bad = p;
  bad.x[2] = 0.02;  // kernel reaches the west wall
  expect_error([&] { s.set_solid(bad, DeltaKernel::roma3, 1000.0, 2000.0); }, "ns2d solid indicator: ");
  // A much lighter solid with an indicator above 1 (overlapping points) makes rho_bar < 0.
  LagrangianPoints twice = p;
  for (std::size_t k = 0; k < p.size(); ++k) twice.dv[k] *= 3.0;
  expect_error([&] { s.set_solid(twice, DeltaKernel::roma3, 1000.0, 100.0); }, "must be finite and positive (with an indicator above 1");
  EXPECT_FALSE(s.has_mixture());

  // Stretched grid: a point outside the uniform block.
  const double hb = 0.02;
  const Grid gs = Grid::from_faces(stretched_faces(0.0, 2.0, Stretch{0.6, 1.2, hb, 1.1, 4 * hb}, "x"),
                                   stretched_faces(0.0, 1.0, Stretch{0.3, 0.7, hb, 1.1, 4 * hb}, "y"));
  Solver st(MacLayout(gs, closed_box()), 0.01);
  LagrangianPoints out;
  out.x = {0.9, 0.3};
  out.y = {0.5, 0.5};
  out.dv = {hb * hb, hb * hb};
  expect_error([&] { st.set_solid(out, DeltaKernel::roma3, 1000.0, 2000.0); }, "needs uniform spacing under its delta kernel");
}

namespace {

// A heavy disk (radius 0.15 m about the centre of the closed unit box, 32^2 cells, volume
// points on the cell centres inside it, dV = h^2) under gravity g = -1 m/s^2, nu = 1e-3 m^2/s,
// from rest. rho_bar is frozen at the start (valid while the disk moves less than h/2:
// a t^2/2 < 0.016 m for t <= 0.15 s). Methods:
//   0, 1  mixture density, Dodd-Ferrante / variable-coefficient projection;
//   2     plain IFEM: constant density rho_f, the solid's excess weight and inertia as a force
//         at the points, F_k = (rho_s - rho_f) dV_k (g - (V_k^n - V_k^{n-1})/dt), V_k = J v
//         lagged by one step (Zhang et al. 2004).
// Returns the mean v of the interior points (distance < R - 2h, where I = 1), or NaN when the
// run diverged (a non-finite field, or |v| above the free-fall speed 10 times over).
double heavy_disk(double q, double dt, int steps, int method) {
  const int n = 32;
  const double R = 0.15, gy = -1.0;
  Solver s(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), closed_box()), 1e-3);
  const Grid& g = s.layout().grid();
  const auto pts = lattice_points(g, 1, [&](double x, double y) {
    return std::hypot(x - 0.5, y - 0.5) < R;
  });
  s.set_body_force({}, [gy](double, double, double) { return gy; });
  ForcedPoints* fp = nullptr;
  if (method == 2) {
    fp = &s.add_forced_points(pts, DeltaKernel::roma3, 1.0);
  } else {
    s.set_mixture_pressure(method == 0 ? MixturePressure::constant_coefficient
                                       : MixturePressure::variable_coefficient);
    s.set_solid(pts, DeltaKernel::roma3, 1.0, q);
  }
  const Transfer tr(s.layout(), pts, DeltaKernel::roma3);
  const Eigen::Map<const Vec> dv(pts.dv.data(), static_cast<Eigen::Index>(pts.size()));
  Vec v_old = Vec::Zero(dv.size()), v_now = Vec::Zero(dv.size()), ix, iy;
  double mean = 0.0;
  for (int k = 0; k < steps; ++k) {
    if (fp) {
      fp->set_force(Vec::Zero(dv.size()),
                    ((q - 1.0) * dv.array() * (gy - (v_now - v_old).array() / dt)).matrix());
    }
    try {
      s.step(dt);
    } catch (const partita::NumericalError&) {
      return std::numeric_limits<double>::quiet_NaN();
    }
    tr.interpolate(s.u(), s.v(), ix, iy);
    v_old = v_now;
    v_now = iy;
    double sum = 0.0;
    int cnt = 0;
    for (std::size_t p = 0; p < pts.size(); ++p) {
      if (std::hypot(pts.x[p] - 0.5, pts.y[p] - 0.5) >= R - 2.0 * g.dx()) continue;
      sum += iy[static_cast<Eigen::Index>(p)];
      ++cnt;
    }
    mean = sum / cnt;
    if (!(std::abs(mean) < 10.0 * std::abs(gy) * s.time())) {
      return std::numeric_limits<double>::quiet_NaN();
    }
  }
  return mean;
}

}  // namespace

TEST(Ns2dMixture, HeavyDiskIsStableWherePlainIfemDiverges) {
  // Derivation (plain IFEM, lagged inertia): for a mode whose implicit fluid inertia is
  // rho_f (1 + C) per unit of the disk's own mass (C: added mass coefficient of that mode)
  // and whose lagged force is (rho_s - rho_f) sigma (sigma <= 1: what interpolation and
  // spreading pass of it), the step increments obey d^{n+1} = -kappa d^n + const,
  //     kappa = (q - 1) sigma / (1 + C),  q = rho_s/rho_f,
  // independent of dt (while nu dt/R^2 << 1): divergence for q > q_c = 1 + (1 + C)/sigma. The
  // disk's translation (potential flow, C = C_a = 1 for a circle) gives q_c = 3, a mode inside
  // the disk that displaces no outer fluid (C = 0, sigma = 1) q_c = 2: q_c lies in [2, 3].
  // The mixture density puts all of rho_bar in the implicit operator: no such limit.
  const double dt = 0.005;  // Courant number < 0.03 over the run; nu dt/R^2 = 2e-4
  const int steps = 30;     // t = 0.15 s
  const double t = dt * steps;
  for (const double q : {100.0, 1000.0}) {
    const double plain = heavy_disk(q, dt, steps, 2);
    EXPECT_TRUE(std::isnan(plain)) << "plain IFEM at q = " << q << " gave " << plain;
    for (int method = 0; method < 2; ++method) {
      const double v = heavy_disk(q, dt, steps, method);
      const double fine = heavy_disk(q, dt / 4, 4 * steps, method);
      // Impulsive start of a heavy cylinder: a = g (q - 1)/(q + C_a), C_a between 1 (circle,
      // unbounded) and 3 (box walls, the kernel-widened disk, viscous drag; 1.8-2.2 seen).
      const double a = -v / t;
      std::printf("heavy disk q = %g, method %d: a/|g| = %.4f (bracket %.4f-%.4f), dt/4 %.4f, "
                  "plain IFEM %s\n",
                  q, method, a, (q - 1) / (q + 3), (q - 1) / (q + 1), -fine / t,
                  std::isnan(plain) ? "diverged" : "bounded");
      ASSERT_FALSE(std::isnan(v));
      EXPECT_GT(a, (q - 1) / (q + 3));
      EXPECT_LT(a, (q - 1) / (q + 1));
      EXPECT_NEAR(v, fine, 1e-3 * std::abs(fine));  // time-step converged at this dt
    }
  }
  // Plain IFEM at q = 2 is bounded and agrees with the mixture density; the threshold q_c,
  // bisected over 400 steps (t = 2 s) between 2 and 4, lies in the derived bracket [2, 3].
  const double mix2 = heavy_disk(2.0, dt, steps, 0);
  const double plain2 = heavy_disk(2.0, dt, steps, 2);
  std::printf("q = 2: mixture a/|g| = %.4f, plain IFEM %.4f\n", -mix2 / t, -plain2 / t);
  ASSERT_FALSE(std::isnan(plain2));
  EXPECT_NEAR(plain2, mix2, 0.1 * std::abs(mix2));  // both O(dt) apart (lagged inertia)
  double lo = 2.0, hi = 4.0;
  EXPECT_TRUE(std::isnan(heavy_disk(hi, dt, 400, 2)));
  EXPECT_FALSE(std::isnan(heavy_disk(lo, dt, 400, 2)));
  for (int it = 0; it < 5; ++it) {
    const double mid = 0.5 * (lo + hi);
    (std::isnan(heavy_disk(mid, dt, 400, 2)) ? hi : lo) = mid;
  }
  std::printf("plain IFEM stability threshold (400 steps, dt = %g s): q_c in [%.3f, %.3f]\n", dt,
              lo, hi);
  EXPECT_GE(lo, 2.0);
  EXPECT_LE(hi, 3.0);
}

TEST(Ns2dMixture, IterativeAndRefactorizedHelmholtzAgreeWhenTheSolidMoves) {
  // The solid moves every 3 steps (set_solid again at the same dt): Jacobi-PCG (tolerance
  // 1e-12, default) and CHOLMOD numeric refactorization solve the same systems, so they agree
  // to the CG tolerance times the condition number (<= 1 + 2 nu dt (1/hx^2 + 1/hy^2) ~ 1.1
  // here), accumulated over 12 steps; with both projections (the variable-coefficient one
  // refactorizes D R^-1 G at each move).
  const Grid g = Grid::uniform(24, 24, 0.0, 0.0, 1.0, 1.0);
  for (const auto mode :
       {MixturePressure::constant_coefficient, MixturePressure::variable_coefficient}) {
    std::vector<std::unique_ptr<Solver>> s;
    for (const auto helm : {MixtureHelmholtz::jacobi_cg, MixtureHelmholtz::refactorize}) {
      s.push_back(std::make_unique<Solver>(MacLayout(g, closed_box(1.0)), 1e-2));
      s.back()->set_mixture_pressure(mode);
      s.back()->set_mixture_helmholtz(helm);
      s.back()->set_body_force({}, [](double, double, double) { return -1.0; });
    }
    for (int k = 0; k < 12; ++k) {
      if (k % 3 == 0) {
        const double cx = 0.5 + 0.02 * k;
        const auto disk = lattice_points(g, 2, [&](double x, double y) {
          return std::hypot(x - cx, y - 0.5) < 0.2;
        });
        for (auto& si : s) si->set_solid(disk, DeltaKernel::roma3, 1.0, 50.0);
      }
      for (auto& si : s) si->step(0.01);
    }
    const double d = max_diff(*s[0], *s[1]);
    const auto it = s[0]->helmholtz_iterations();
    std::printf("mode %d: |u_cg - u_refactorized| = %.2e (max |u| %.2f), CG iterations %d %d, "
                "refactorizations %ld\n",
                static_cast<int>(mode), d, s[1]->u().cwiseAbs().maxCoeff(), it[0], it[1],
                s[1]->times().refactorizations);
    EXPECT_LT(d, 1e-10);
    EXPECT_GT(it[0], 0);
    EXPECT_EQ(s[1]->helmholtz_iterations()[0], 0);  // factorized
    EXPECT_EQ(s[1]->times().refactorizations, 3);   // moves at steps 3, 6, 9
  }
  Solver bad(MacLayout(g, closed_box()), 1e-2);
  EXPECT_THROW(bad.set_mixture_helmholtz(MixtureHelmholtz::jacobi_cg, 0.1), partita::Error);
}

TEST(Ns2dMixture, RestoredStateRepeatsTheStepsBitForBit) {
  // Solver::State carries the Dodd-Ferrante pressure history: a window solved again from a
  // restored state (coupling iterations, checkpoints) repeats the same operations exactly.
  const Grid g = Grid::uniform(24, 24, 0.0, 0.0, 1.0, 1.0);
  Solver s(MacLayout(g, closed_box(1.0)), 1e-2);
  s.set_body_force({}, [](double, double, double) { return -1.0; });
  s.set_solid(lattice_points(g, 1, [](double x, double y) { return std::hypot(x - 0.5, y - 0.5) < 0.2; }),
              DeltaKernel::roma3, 1.0, 100.0);
  for (int k = 0; k < 3; ++k) s.step(0.01);
  const Solver::State saved = s.state();
  for (int k = 0; k < 3; ++k) s.step(0.01);
  const Vec u1 = s.u(), p1 = s.p();
  s.restore(saved);
  for (int k = 0; k < 3; ++k) s.step(0.01);
  EXPECT_EQ((s.u() - u1).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((s.p() - p1).cwiseAbs().maxCoeff(), 0.0);
}

TEST(Ns2dMixture, RestoredStateRepeatsTheStepsBitForBitWhenTheSolidMoves) {
  // The documented coupled use: set_solid at every window / coupling iteration, a rejected
  // iterate with the solid elsewhere between save and restore, and a restart into a fresh
  // solver. Each must repeat the uninterrupted run bit for bit, in both Helmholtz modes and
  // both pressure modes: the Helmholtz matrix is a function of the current density only (not
  // of the densities set before) and State carries the density, so restore() alone suffices.
  // (Before the fix, jacobi_cg differed by ~2e-15 after a move and a restore without a new
  // set_solid stepped with the rejected iterate's density, ~0.4 m/s off: review.md 1, 2.)
  const Grid g = Grid::uniform(24, 24, 0.0, 0.0, 1.0, 1.0);
  const auto disk = [&g](double cx) {
    return lattice_points(g, 1, [cx](double x, double y) { return std::hypot(x - cx, y - 0.5) < 0.2; });
  };
  const auto bitwise = [](const Solver& a, const Solver& b) {
    return a.u() == b.u() && a.v() == b.v() && a.p() == b.p() && a.time() == b.time();
  };
  for (const auto helm : {MixtureHelmholtz::jacobi_cg, MixtureHelmholtz::refactorize}) {
    for (const auto pres :
         {MixturePressure::constant_coefficient, MixturePressure::variable_coefficient}) {
      SCOPED_TRACE(std::string(helm == MixtureHelmholtz::jacobi_cg ? "jacobi_cg" : "refactorize") +
                   (pres == MixturePressure::constant_coefficient ? ", constant" : ", variable"));
      const auto make = [&] {
        auto s = std::make_unique<Solver>(MacLayout(g, closed_box(1.0)), 1e-2);
        s->set_mixture_helmholtz(helm);
        s->set_mixture_pressure(pres);
        s->set_body_force({}, [](double, double, double) { return -1.0; });
        return s;
      };
      const auto steps = [](Solver& s) {
        for (int k = 0; k < 3; ++k) s.step(0.01);
      };
      // Uninterrupted: solid at 0.50 for 3 steps, then at 0.54 for 3 steps.
      auto ref = make();
      ref->set_solid(disk(0.50), DeltaKernel::roma3, 1.0, 100.0);
      steps(*ref);
      const Solver::State saved = ref->state();
      ref->set_solid(disk(0.54), DeltaKernel::roma3, 1.0, 100.0);
      steps(*ref);
      // Same solver, a rejected iterate with the solid at 0.60 between save and restore.
      auto a = make();
      a->set_solid(disk(0.50), DeltaKernel::roma3, 1.0, 100.0);
      steps(*a);
      const Solver::State sa = a->state();
      a->set_solid(disk(0.60), DeltaKernel::roma3, 1.0, 100.0);
      steps(*a);
      a->restore(sa);
      a->set_solid(disk(0.54), DeltaKernel::roma3, 1.0, 100.0);
      steps(*a);
      EXPECT_GT((a->u() - saved.u).cwiseAbs().maxCoeff(), 1e-3);  // it did step
      EXPECT_TRUE(bitwise(*a, *ref)) << "rejected iterate: |du| = " << max_diff(*a, *ref);
      // A restart: a fresh solver that never saw a solid, restored, then the solid moved.
      auto c = make();
      c->restore(saved);
      c->set_solid(disk(0.54), DeltaKernel::roma3, 1.0, 100.0);
      steps(*c);
      EXPECT_TRUE(bitwise(*c, *ref)) << "fresh solver: |du| = " << max_diff(*c, *ref);

      // restore() alone returns the density: no set_solid after it. Reference: 6 steps at 0.50.
      auto ref6 = make();
      ref6->set_solid(disk(0.50), DeltaKernel::roma3, 1.0, 100.0);
      steps(*ref6);
      steps(*ref6);
      auto d = make();
      d->set_solid(disk(0.50), DeltaKernel::roma3, 1.0, 100.0);
      steps(*d);
      const Solver::State sd = d->state();
      d->set_solid(disk(0.60), DeltaKernel::roma3, 1.0, 100.0);  // rejected iterate
      steps(*d);
      d->restore(sd);
      EXPECT_TRUE(d->density_ratio_u() == sd.r_u && d->indicator().v == sd.indicator.v);
      steps(*d);
      EXPECT_TRUE(bitwise(*d, *ref6)) << "restore without set_solid: |du| = " << max_diff(*d, *ref6);
      auto e = make();  // the same into a fresh solver
      e->restore(sd);
      steps(*e);
      EXPECT_TRUE(bitwise(*e, *ref6)) << "fresh, no set_solid: |du| = " << max_diff(*e, *ref6);
    }
  }
}

TEST(Ns2dMixture, RestoreRefusesAStateThatDoesNotFit) {
  // A mis-sized field or a non-positive density ratio is an error naming the field, not a
  // silently dropped history (review.md 2: p_prev used to be ignored when mis-sized).
  const Grid g = Grid::uniform(16, 16, 0.0, 0.0, 1.0, 1.0);
  Solver s(MacLayout(g, closed_box(1.0)), 1e-2);
  s.set_solid(lattice_points(g, 1, [](double x, double y) { return std::hypot(x - 0.5, y - 0.5) < 0.2; }),
              DeltaKernel::roma3, 1.0, 100.0);
  s.step(0.01);
  s.step(0.01);
  const Solver::State good = s.state();
  ASSERT_EQ(good.p_prev.size(), s.p().size());
  const auto message = [&s](const Solver::State& bad) {
    try {
      s.restore(bad);
    } catch (const partita::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Solver::State bad = good;
  bad.p_prev = Vec::Zero(good.p_prev.size() - 1);
  EXPECT_NE(message(bad).find("p_prev"), std::string::npos) << message(bad);
  bad = good;
  bad.r_v = Vec();
  EXPECT_NE(message(bad).find("mixture density"), std::string::npos) << message(bad);
  bad = good;
  bad.indicator.u = Vec::Zero(3);
  EXPECT_NE(message(bad).find("indicator"), std::string::npos) << message(bad);
  bad = good;
  bad.r_u[5] = std::nan("");
  EXPECT_NE(message(bad).find("x-face of index 5"), std::string::npos) << message(bad);
  // After the refusals the solver still holds its own state and steps on.
  EXPECT_TRUE(s.density_ratio_u() == good.r_u && s.p() == good.p);
  s.restore(good);
  s.step(0.01);
  EXPECT_TRUE(s.u().allFinite());
}

TEST(Ns2dMixture, UniformHeavyFluidIsTheConstantDensitySolverInItsUnits) {
  // A uniform rho_bar = q rho_f is a fluid of density q rho_f: the solver with r = q must give
  // the constant-density solver with nu/q (the same mu), IFEM point forces divided by q rho_f
  // and the same per-unit-mass body force, its pressure q times larger (p/rho_f against
  // p/(q rho_f)); and a direct-forcing body the same velocity. To round-off, both projections
  // (uniform r: the rotational update is kept, the Helmholtz systems factorized).
  const double q = 7.0, nu = 0.02;
  const Grid g = Grid::uniform(32, 32, 0.0, 0.0, 2 * kPi, 2 * kPi);
  const auto tg_u = [](double x, double y) { return std::sin(x) * std::cos(y); };
  const auto tg_v = [](double x, double y) { return -std::cos(x) * std::sin(y); };
  for (const auto mode :
       {MixturePressure::constant_coefficient, MixturePressure::variable_coefficient}) {
    Solver mix(MacLayout(g, periodic_box()), nu);
    Solver ref(MacLayout(g, periodic_box()), nu / q);
    mix.set_mixture_density([q](double, double) { return q * 1000.0; }, 1000.0);
    mix.set_mixture_pressure(mode);
    const LagrangianPoints ring = circle_points(2.0, 3.0, 0.8, g.dx());
    const LagrangianPoints cyl = circle_points(4.5, 3.0, 0.6, g.dx());
    const Vec fx = Vec::Constant(static_cast<Eigen::Index>(ring.size()), 30.0);  // N/m
    const Vec fy = Vec::Constant(static_cast<Eigen::Index>(ring.size()), -10.0);
    mix.add_forced_points(ring, DeltaKernel::roma3, 1000.0).set_force(fx, fy);
    ref.add_forced_points(ring, DeltaKernel::roma3, q * 1000.0).set_force(fx, fy);
    for (Solver* s : {&mix, &ref}) {
      s->set_initial(tg_u, tg_v);
      s->set_body_force([](double, double y, double) { return 0.3 * std::cos(y); }, {});
      s->add_body(cyl, DeltaKernel::roma3, 0, kPi * 0.36);  // held at rest
    }
    for (int k = 0; k < 15; ++k) {
      mix.step(0.02);
      ref.step(0.02);
    }
    const double d = max_diff(mix, ref);
    const double dp = (mix.p() / q - ref.p()).cwiseAbs().maxCoeff();
    std::printf("uniform r = %g (mode %d): |u - u_ref| = %.2e, |p/q - p_ref| = %.2e, slip %.2e\n",
                q, static_cast<int>(mode), d, dp, mix.bodies()[0]->slip());
    EXPECT_LT(d, 1e-12);   // |u| ~ 1 m/s
    EXPECT_LT(dp, 1e-11);  // |p| ~ 0.5 m^2/s^2
    EXPECT_GT(std::abs(mix.u().mean()), 1e-3);  // the forces did something
  }
}
