// Moving sharp bodies (Solver::move_sharp_body, docs/fluid_ns2d.md "Moving sharp bodies"): a
// body moved to where it is reproduces the fixed body bit for bit; a translating body carries
// a uniform flow exactly; Galilean invariance of the drag against the fixed body in a stream;
// Taylor-Couette flow round a turning cylinder (wall velocity and torque against the closed
// form); the stress traction against the momentum balance; refactorization counts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"

using namespace partita::ns2d;

namespace {

using Outline = std::vector<std::array<double, 2>>;

BoundaryConditions periodic_box() {
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic,
             BoundaryKind::periodic};
  return bc;
}

Outline shifted(const Outline& o, double dx, double dy) {
  Outline out = o;
  for (auto& p : out) p = {p[0] + dx, p[1] + dy};
  return out;
}

Outline uniform_velocity(std::size_t n, double ux, double uy) {
  return Outline(n, std::array<double, 2>{ux, uy});
}

// A circle of radius r about (cx, cy) turned by `angle`, vertices every <= ds, and its vertex
// velocities for a rotation rate omega (rad/s, counter-clockwise).
struct Turning {
  Outline outline, velocity;
};
Turning turning_circle(double cx, double cy, double r, double ds, double angle, double omega) {
  Turning t;
  const Outline base = circle_outline(0.0, 0.0, r, ds);
  const double c = std::cos(angle), s = std::sin(angle);
  for (const auto& p : base) {
    const double x = c * p[0] - s * p[1], y = s * p[0] + c * p[1];
    t.outline.push_back({cx + x, cy + y});
    t.velocity.push_back({-omega * y, omega * x});
  }
  return t;
}

}  // namespace

TEST(Ns2dSharpMoving, ABodyMovedToWhereItIsIsTheFixedBodyBitForBit) {
  // Moved every step to its own outline at rest: the same classification, so the same
  // targets (u_B = 0 gives w u_E operation for operation, sharp.hpp), the same forced set (no
  // refactorization) and the same fields and forces, bit for bit, for the linear and the
  // quadratic reconstruction.
  for (const bool quadratic : {false, true}) {
    const int n = 40;
    const double h = 1.0 / n;
    const Outline outline = circle_outline(0.51, 0.47, 0.17, 0.25 * h);
    auto make = [&] {
      auto s = std::make_unique<Solver>(
          MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), periodic_box()), 2e-3);
      s->set_initial(
          [](double, double y) { return 1.0 + 0.3 * std::sin(2.0 * std::numbers::pi * y); },
          [](double x, double) { return 0.2 * std::cos(2.0 * std::numbers::pi * x); });
      s->add_sharp_body(outline, quadratic);
      return s;
    };
    auto fixed = make();
    auto moved = make();
    const double dt = fixed->stable_dt(0.4, 1.5);
    for (int k = 0; k < 30; ++k) {
      moved->move_sharp_body(0, outline, {});
      fixed->step(dt);
      moved->step(dt);
      const auto fa = fixed->body_force(1.0), fb = moved->body_force(1.0);
      ASSERT_EQ(fa[0], fb[0]) << "step " << k;
      ASSERT_EQ(fa[1], fb[1]) << "step " << k;
    }
    EXPECT_EQ((fixed->u() - moved->u()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((fixed->v() - moved->v()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((fixed->p() - moved->p()).cwiseAbs().maxCoeff(), 0.0);
    const auto& st = moved->sharp_move_stats();
    EXPECT_EQ(st.moves, 30);
    EXPECT_EQ(st.analyses + st.refactorizations, 0);
    EXPECT_EQ(st.fresh_faces + st.covered_faces, 0);
  }
}

TEST(Ns2dSharpMoving, RefactorizesOnlyWhenTheForcedSetChanges) {
  // A circle translated in steps of 0.03 h along a diagonal: every move whose classification
  // (the forced faces before the release) differs from the last one costs one factorization
  // (the first an analysis of D G's pattern, the rest numeric), the others none; a move by
  // 1e-7 h changes no face and costs nothing.
  const int n = 32;
  const double h = 1.0 / n;
  Solver s(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), periodic_box()), 1e-2);
  s.set_initial([](double, double) { return 0.5; }, [](double, double) { return 0.25; });
  const Outline base = circle_outline(0.5, 0.5, 0.2, 0.25 * h);
  s.add_sharp_body(base);
  auto forced_of = [&](const Outline& o) {
    const SharpBody b(s.layout(), s.operators(), o);
    std::vector<char> fu(static_cast<std::size_t>(s.layout().n_u()), 0);
    std::vector<char> fv(static_cast<std::size_t>(s.layout().n_v()), 0);
    b.mark_forced(fu, fv);
    fu.insert(fu.end(), fv.begin(), fv.end());
    return fu;
  };
  // The matrix is a function of the forced faces after the release (a released face is free).
  auto released_of = [&] {
    const SharpBody& b = *s.sharp_bodies()[0];
    auto f = forced_of(b.outline());
    for (const auto& r : b.interface_u()) f[static_cast<std::size_t>(r.face)] *= !r.released;
    for (const auto& r : b.interface_v()) {
      f[static_cast<std::size_t>(s.layout().n_u() + r.face)] *= !r.released;
    }
    return f;
  };
  auto last = released_of();
  long changes = 0, class_changes = 0;
  auto last_class = forced_of(base);
  const double dt = 0.03 * h / 0.5;
  for (int k = 1; k <= 20; ++k) {
    const Outline o = shifted(base, 0.03 * h * k, 0.015 * h * k);
    s.move_sharp_body(0, o, uniform_velocity(o.size(), 0.5, 0.25));
    const auto now = released_of();
    changes += now != last ? 1 : 0;
    last = now;
    const auto cls = forced_of(o);
    class_changes += cls != last_class ? 1 : 0;
    last_class = cls;
    s.step(dt);
  }
  const auto st = s.sharp_move_stats();
  std::printf(
      "20 moves of 0.03 h: %ld changed the classification, %ld the forced set after "
      "the release; %ld analyses, %ld numeric "
      "refactorizations, %.3f s factorizing, %.3f s masks, %.3f s classifying; %ld fresh, "
      "%ld covered faces\n",
      class_changes, changes, st.analyses, st.refactorizations, st.factorize_seconds,
      st.mask_seconds, st.classify_seconds, st.fresh_faces, st.covered_faces);
  EXPECT_GT(changes, 3);  // the test exercises both outcomes
  EXPECT_LT(changes, 20);
  EXPECT_EQ(st.analyses, 1);
  EXPECT_EQ(st.analyses + st.refactorizations, changes);
  const Outline tiny = shifted(base, 0.03 * h * 20 + 1e-7 * h, 0.015 * h * 20);
  s.move_sharp_body(0, tiny, uniform_velocity(tiny.size(), 0.5, 0.25));
  EXPECT_EQ(s.sharp_move_stats().analyses + s.sharp_move_stats().refactorizations, changes);
  // Bad input names what was wrong.
  try {
    s.move_sharp_body(0, tiny, uniform_velocity(3, 0.0, 0.0));
    ADD_FAILURE() << "a velocity per vertex missing was accepted";
  } catch (const partita::Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex velocities"), std::string::npos) << e.what();
  }
  EXPECT_THROW(s.move_sharp_body(1, tiny, {}), partita::Error);
}

TEST(Ns2dSharpMoving, ATranslatingBodyCarriesAUniformFlowExactly) {
  // Fluid and body moving together at U: u = U, p = const is the exact solution, and every
  // piece of the moving body reproduces it to round-off: targets u_B + w (u_E - u_B) = U, solid
  // faces at U, cut-face fluxes u_B + k (u_E - u_B) = U, fresh faces start at U. Both
  // reconstructions, with the forced set changing on most steps.
  for (const bool quadratic : {false, true}) {
    const int n = 32;
    const double h = 1.0 / n, ux = 0.8, uy = -0.3;
    Solver s(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), periodic_box()), 1e-2);
    s.set_initial([=](double, double) { return ux; }, [=](double, double) { return uy; });
    const Outline base = circle_outline(0.45, 0.55, 0.18, 0.25 * h);
    s.add_sharp_body(base, quadratic);
    const double dt = 0.3 * h;
    double worst = 0.0, force = 0.0;
    for (int k = 1; k <= 25; ++k) {
      const Outline o = shifted(base, ux * dt * k, uy * dt * k);
      s.move_sharp_body(0, o, uniform_velocity(o.size(), ux, uy));
      s.step(dt);
      worst = std::max(
          {worst, (s.u().array() - ux).abs().maxCoeff(), (s.v().array() - uy).abs().maxCoeff()});
      const auto f = s.body_force(1.0);
      force = std::max({force, std::abs(f[0]), std::abs(f[1])});
    }
    const auto& st = s.sharp_move_stats();
    std::printf(
        "%s: uniform flow carried, max |u - U| %.2e m/s, max |F| %.2e N/m, %ld "
        "factorizations, %ld fresh faces\n",
        quadratic ? "quadratic" : "linear", worst, force, st.analyses + st.refactorizations,
        st.fresh_faces);
    EXPECT_GT(st.fresh_faces, 20);  // the body swept over faces
    EXPECT_LT(worst, 1e-12);        // round-off of O(1) values (measured ~1e-15)
    EXPECT_LT(force, 1e-10);        // against the Galilean drag's O(1) N/m
  }
}

namespace {

// Galilean pair in a periodic box (1 m x 1 m, no driving): (A) a cylinder of diameter
// D = 0.2 m held fixed at the centre in fluid started at U = 1 m/s, (B) the same cylinder
// moving at -U through fluid at rest. u_B = u_A - U, x_B = x_A - U t, so the fluid's force on
// the cylinder is the same; Re = U D / nu = 20. Mean drag over t in (T/2, T], T = D/U.
struct Galilean {
  double drag_fixed, drag_moving;          // momentum balance, N/m (rho = 1)
  double traction_fixed, traction_moving;  // stress traction, the same mean, N/m
  double balance_fixed, balance_moving;    // momentum balance at the last step, N/m
  double max_slip_moving;
};

Galilean galilean(int n, FreshHistory fresh = FreshHistory::euler,
                  SharpProjection projection = SharpProjection::masked, double dt_factor = 1.0) {
  const double h = 1.0 / n, u0 = 1.0, d = 0.2, nu = u0 * d / 20.0, t_end = d / u0;
  const double dt = dt_factor * std::min(0.25 * h / u0, 0.9 * h * h / (4.0 * nu));
  const int steps = static_cast<int>(std::ceil(t_end / dt - 1e-9));
  const Outline base = circle_outline(0.5, 0.5, 0.5 * d, 0.25 * h);
  Solver a(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), periodic_box()), nu);
  Solver b(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), periodic_box()), nu);
  a.set_initial([=](double, double) { return u0; }, [](double, double) { return 0.0; });
  b.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
  a.add_sharp_body(base);
  b.add_sharp_body(base, false);
  b.set_fresh_history(fresh);
  a.set_sharp_projection(projection);
  b.set_sharp_projection(projection);
  Galilean g{};
  int counted = 0;
  for (int k = 1; k <= steps; ++k) {
    const Outline o = shifted(base, -u0 * dt * k, 0.0);
    b.move_sharp_body(0, o, uniform_velocity(o.size(), -u0, 0.0));
    a.step(dt);
    b.step(dt);
    g.max_slip_moving = std::max(g.max_slip_moving, b.max_slip());
    if (k * dt > 0.5 * t_end) {
      g.drag_fixed += a.body_force(1.0)[0];
      g.drag_moving += b.body_force(1.0)[0];
      g.traction_fixed += a.sharp_traction(0, 1.0).total[0];
      g.traction_moving += b.sharp_traction(0, 1.0).total[0];
      ++counted;
    }
  }
  g.drag_fixed /= counted;
  g.drag_moving /= counted;
  g.traction_fixed /= counted;
  g.traction_moving /= counted;
  g.balance_fixed = a.body_force(1.0)[0];
  g.balance_moving = b.body_force(1.0)[0];
  return g;
}

}  // namespace

TEST(Ns2dSharpMoving, TheMovingCylindersDragApproachesTheFixedOnesUnderRefinement) {
  double last = 0.0;
  std::vector<double> diffs;
  for (const int n : {40, 60, 80}) {
    const Galilean g = galilean(n);
    const double diff = std::abs(g.drag_moving - g.drag_fixed) / std::abs(g.drag_fixed);
    std::printf(
        "h = D/%d: mean drag fixed %.5f, moving %.5f N/m (%.2f %%); mean traction "
        "fixed %.5f (%+.2f %%), moving %.5f (%+.2f %%); last step's momentum balance "
        "%.5f / %.5f N/m; moving slip %.2e m/s\n",
        n / 5, g.drag_fixed, g.drag_moving, 100.0 * diff, g.traction_fixed,
        100.0 * (g.traction_fixed / g.drag_fixed - 1.0), g.traction_moving,
        100.0 * (g.traction_moving / g.drag_moving - 1.0), g.balance_fixed, g.balance_moving,
        g.max_slip_moving);
    if (n == 80) {  // the traction against the momentum balance, fixed and moving
      EXPECT_NEAR(g.traction_fixed, g.drag_fixed, 0.05 * g.drag_fixed);
      EXPECT_NEAR(g.traction_moving, g.drag_moving, 0.05 * g.drag_moving);
    }
    diffs.push_back(diff);
    last = diff;
  }
  // The fresh faces' AB2 history: restarted by Euler (the default) or kept.
  const Galilean kept = galilean(80, FreshHistory::kept);
  std::printf("h = D/16 with the fresh faces' history kept: mean drag moving %.5f N/m (%.2f %%)\n",
              kept.drag_moving,
              100.0 * std::abs(kept.drag_moving - kept.drag_fixed) / std::abs(kept.drag_fixed));
  // Fadlun's projection over the whole grid (both frames): the pressure matrix never changes.
  const Galilean whole = galilean(80, FreshHistory::euler, SharpProjection::whole_grid);
  std::printf(
      "h = D/16, whole-grid projection: mean drag fixed %.5f, moving %.5f N/m (%.2f %%), "
      "moving slip %.2e m/s\n",
      whole.drag_fixed, whole.drag_moving,
      100.0 * std::abs(whole.drag_moving - whole.drag_fixed) / std::abs(whole.drag_fixed),
      whole.max_slip_moving);
  // Measured 0.16 %; the masked scheme's bound below (2 %) holds for it too.
  EXPECT_LT(std::abs(whole.drag_moving - whole.drag_fixed), 0.02 * std::abs(whole.drag_fixed));
  // A quarter of the time step: the moving body frees and covers faces as often per unit time,
  // each now a velocity jump over a shorter step (a spurious pressure of order |du| h/dt where
  // the projection corrects the forced faces, the whole-grid scheme).
  for (const auto proj : {SharpProjection::masked, SharpProjection::whole_grid}) {
    const Galilean q = galilean(80, FreshHistory::euler, proj, 0.25);
    std::printf("h = D/16, dt/4, %s: mean drag fixed %.5f, moving %.5f N/m (%.2f %%)\n",
                proj == SharpProjection::masked ? "masked" : "whole grid", q.drag_fixed,
                q.drag_moving,
                100.0 * std::abs(q.drag_moving - q.drag_fixed) / std::abs(q.drag_fixed));
    if (proj == SharpProjection::masked) {
      EXPECT_LT(std::abs(q.drag_moving - q.drag_fixed), 0.02 * std::abs(q.drag_fixed));
    }
  }
  // The fresh faces' history does not matter at this level (measured 0.45 % against 0.49 %).
  EXPECT_LT(std::abs(kept.drag_moving - kept.drag_fixed), 0.02 * std::abs(kept.drag_fixed));
  // Measured 0.66, 0.85, 0.49 % at D/8, D/12, D/16: the difference falls from the coarsest to
  // the finest grid, not monotonically (the forced set's changes make the moving drag noisy).
  EXPECT_LT(diffs[2], diffs[0]);
  EXPECT_LT(last, 0.02);  // 4x the measured 0.49 %
}

TEST(Ns2dSharpMoving, TaylorCouetteRoundATurningCylinder) {
  // A cylinder of radius R1 = 0.25 m turning at omega inside a fixed ring of radius R2 = 0.45 m
  // (a keyhole outline: the box minus the ring's disc, joined through a slit of zero width,
  // which the crossing test does not see). Steady Couette flow
  //   u_theta = A r + B / r,  A = -omega R1^2 / (R2^2 - R1^2),  B = omega R1^2 R2^2 / (R2^2 -
  //   R1^2),
  // and the torque of the fluid on the inner cylinder -4 pi mu B (rho = 1). The inner outline
  // turns with the cylinder (its vertices move at omega x r), so the wall velocity enters the
  // targets only through the vertex velocities.
  const double r1 = 0.25, r2 = 0.45, omega = 2.0, nu = 0.02, ys = 0.0123;
  const double bb = omega * r1 * r1 * r2 * r2 / (r2 * r2 - r1 * r1);
  const double aa = -omega * r1 * r1 / (r2 * r2 - r1 * r1);
  std::vector<double> errors;
  // turn = false: the outline kept where it starts, its vertices given the same velocities (the
  // wall moves along itself): the staircase is then fixed, which separates its error from the
  // moving outline's.
  for (const bool turn : {true, false})
    for (const int n : {40, 80}) {
      const double h = 1.0 / n;
      Solver s(MacLayout(Grid::uniform(n, n, -0.5, -0.5, 1.0, 1.0), BoundaryConditions{}), nu);
      s.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
      Outline ring = {{0.6, 0.6}, {-0.6, 0.6}, {-0.6, -0.6}, {0.6, -0.6}, {0.6, ys}};
      const double t0 = std::asin(ys / r2);
      const int nc = static_cast<int>(std::ceil(2.0 * std::numbers::pi * r2 / (0.25 * h)));
      for (int k = 0; k <= nc; ++k) {  // clockwise, from the slit round to it
        const double t = t0 - 2.0 * std::numbers::pi * k / nc;
        ring.push_back({r2 * std::cos(t), r2 * std::sin(t)});
      }
      ring.push_back({0.6, ys});
      s.add_sharp_body(ring, true);
      auto turning = turning_circle(0.0, 0.0, r1, 0.25 * h, 0.0, omega);
      s.add_sharp_body(turning.outline, true);
      const double dt = 0.9 * h * h / (4.0 * nu);
      const double t_end = 2.0;  // the slowest mode decays like exp(-nu (pi/(R2-R1))^2 t): e^-10
      const int steps = static_cast<int>(std::ceil(t_end / dt));
      for (int k = 1; k <= steps; ++k) {
        turning = turning_circle(0.0, 0.0, r1, 0.25 * h, turn ? omega * dt * k : 0.0, omega);
        s.move_sharp_body(1, turning.outline, turning.velocity);
        s.step(dt);
      }
      const auto& m = s.layout();
      const auto& g = m.grid();
      double err = 0.0;
      for (int j = 0; j < m.nuy(); ++j) {
        for (int i = 0; i < m.nux(); ++i) {
          const double x = g.xf(i), y = g.yc(j), r = std::hypot(x, y);
          if (r < r1 + h || r > r2 - h) continue;
          const double ut = aa * r + bb / r;
          err = std::max(err, std::abs(s.u()[m.u_index(i, j)] - (-ut * y / r)));
        }
      }
      const auto tr = s.sharp_traction(1, 1.0);
      double torque = 0.0;
      for (std::size_t k = 0; k < tr.force.size(); ++k) {
        const auto& p = turning.outline[k];
        torque += p[0] * tr.force[k][1] - p[1] * tr.force[k][0];
      }
      const double exact = -4.0 * std::numbers::pi * nu * bb;
      std::printf(
          "Taylor-Couette (%s) h = 1/%d: max |u - u_exact| %.3e m/s (U = %.2f), torque from the "
          "traction %.5f N (exact %.5f, %.2f %%), force (%.1e, %.1e) N/m; %ld moves, %ld "
          "factorizations\n",
          turn ? "turning outline" : "outline at rest", n, err, omega * r1, torque, exact,
          100.0 * (torque / exact - 1.0), tr.total[0], tr.total[1], s.sharp_move_stats().moves,
          s.sharp_move_stats().analyses + s.sharp_move_stats().refactorizations);
      errors.push_back(err);
      EXPECT_NEAR(torque, exact, 0.05 * std::abs(exact));
    }
  EXPECT_LT(errors[1], 0.5 * errors[0]);  // at least first order (measured 2.01x)
  // The turning outline adds nothing measurable to the error of the curved wall at rest
  // (measured 0.2 % apart at h = 1/80; 5 % allowed).
  EXPECT_NEAR(errors[1], errors[3], 0.05 * errors[3]);
}

TEST(Ns2dSharpMoving, TheStressTractionAgreesWithTheMomentumBalanceOnAFixedCylinder) {
  // CFD1-like: the Turek-Hron channel (2.2 m x 0.41 m, cylinder D = 0.1 m at (0.2, 0.2)),
  // nu = 1e-3, parabolic inflow of mean 0.2 m/s, at D/20, run to t = 3 s (drag near its
  // steady 14.29 N/m with rho = 1000).
  const double h = 0.005;
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::inflow, BoundaryKind::outflow, BoundaryKind::wall, BoundaryKind::wall};
  bc.inflow = parabolic_inflow(0.2, 0.0, 0.41, 0.5);
  Solver s(MacLayout(Grid::uniform(440, 82, 0.0, 0.0, 2.2, 0.41), bc), 1e-3);
  s.set_initial([](double, double) { return 0.0; }, [](double, double) { return 0.0; });
  s.add_sharp_body(circle_outline(0.2, 0.2, 0.05, 0.25 * h), true);
  const double dt = std::min(s.stable_dt(0.5, 0.3), 0.5 * h / 0.3);
  const int steps = static_cast<int>(std::ceil(3.0 / dt));
  for (int k = 0; k < steps; ++k) s.step(dt);
  const auto f = s.body_force(1000.0);
  const auto t = s.sharp_traction(0, 1000.0);
  std::printf(
      "CFD1-like D/20, t = %.2f s: momentum balance (%.4f, %.4f) N/m, traction (%.4f, "
      "%.4f) N/m: %.2f %% in drag\n",
      s.time(), f[0], f[1], t.total[0], t.total[1], 100.0 * (t.total[0] / f[0] - 1.0));
  EXPECT_NEAR(t.total[0], f[0], 0.05 * std::abs(f[0]));
}
