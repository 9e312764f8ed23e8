// The semi-implicit convection (implicit_convection.hpp): its linearized operator is the
// explicit term's own discretization, it conserves kinetic energy, it is second order in time,
// and it runs stably at Courant numbers where AB2 cannot.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "partita/common/error.hpp"
#include "partita/ns2d/implicit_convection.hpp"
#include "partita/ns2d/solver.hpp"
#include "flow_fixtures.hpp"

using namespace partita::ns2d;
using partita::test::periodic_box;
using partita::test::TaylorGreen;

namespace {

constexpr double kPi = std::numbers::pi;

// A channel on a stretched grid: inflow west, outflow east, a wall at rest south and a moving
// one north, so that every ghost rule of the convection's padding is exercised.
MacLayout channel_layout() {
  std::vector<double> xf{0.0}, yf{0.0};
  for (int i = 0; i < 23; ++i) xf.push_back(xf.back() + 0.05 * std::pow(1.07, i));
  for (int j = 0; j < 17; ++j) yf.push_back(yf.back() + 0.04 * (1.0 + 0.3 * std::sin(0.7 * j)));
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::inflow, BoundaryKind::outflow, BoundaryKind::wall, BoundaryKind::wall};
  bc.inflow = parabolic_inflow(1.0, 0.0, yf.back(), 0.0);
  bc.wall_speed[static_cast<std::size_t>(Side::north)] = 0.7;
  return MacLayout(Grid::from_faces(xf, yf), bc);
}

// The same channel with a pressure inlet west (a free face with the mirrored ghost) and a
// sliding south wall.
MacLayout pressure_inlet_layout() {
  std::vector<double> xf{0.0}, yf{0.0};
  for (int i = 0; i < 19; ++i) xf.push_back(xf.back() + 0.05 * std::pow(1.05, i));
  for (int j = 0; j < 13; ++j) yf.push_back(yf.back() + 0.04 * (1.0 + 0.3 * std::cos(0.9 * j)));
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::pressure_inlet, BoundaryKind::outflow, BoundaryKind::wall,
             BoundaryKind::wall};
  bc.inlet_pressure = 2.0;
  bc.wall_speed[static_cast<std::size_t>(Side::south)] = -0.4;
  return MacLayout(Grid::from_faces(xf, yf), bc);
}

// Velocity inlets on the east (parabolic, westward) and the south (uniform), leaving through a
// pressure inlet on the west, the north wall sliding.
MacLayout side_inlets_layout() {
  std::vector<double> xf{0.0}, yf{0.0};
  for (int i = 0; i < 17; ++i) xf.push_back(xf.back() + 0.05 * std::pow(1.04, i));
  for (int j = 0; j < 15; ++j) yf.push_back(yf.back() + 0.04 * (1.0 + 0.2 * std::sin(1.3 * j)));
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::pressure_inlet, BoundaryKind::inflow, BoundaryKind::inflow,
             BoundaryKind::wall};
  bc.inflows[static_cast<std::size_t>(Side::east)] = parabolic_inflow(0.8, 0.0, yf.back(), 0.0);
  bc.inflows[static_cast<std::size_t>(Side::south)] = uniform_inflow(0.3, 0.0);
  bc.wall_speed[static_cast<std::size_t>(Side::north)] = 0.5;
  return MacLayout(Grid::from_faces(xf, yf), bc);
}

Vec random_field(long n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Vec x(n);
  for (long k = 0; k < n; ++k) x[k] = d(gen);
  return x;
}

}  // namespace

TEST(Ns2dSemiImplicit, LinearizedConvectionOfTheAdvectingFieldIsTheExplicitTerm) {
  // C(u) u + c(u) = N(u) for any u holding its boundary values: the same fluxes, regrouped
  // (padded.hpp), so equal to the round-off of |C| |u| (relative 1e-13 here).
  for (const MacLayout& m : {channel_layout(), pressure_inlet_layout(), side_inlets_layout(),
                             MacLayout(Grid::uniform(12, 9, 0.0, 0.0, 1.2, 0.9), periodic_box())}) {
    const double t = 0.3;
    Vec u = random_field(m.n_u(), 1), v = random_field(m.n_v(), 2);
    apply_dirichlet(m, t, u, v);
    Vec nu, nv;
    convection(m, u, v, t, nu, nv);
    LinearizedConvection lc(m);
    lc.update(u, v, t);
    const Vec cu = lc.cu() * u + lc.wall_u();
    const Vec cv = lc.cv() * v + lc.wall_v();
    const double scale = nu.cwiseAbs().maxCoeff() + nv.cwiseAbs().maxCoeff();
    EXPECT_LT((cu - nu).cwiseAbs().maxCoeff(), 1e-13 * scale);
    EXPECT_LT((cv - nv).cwiseAbs().maxCoeff(), 1e-13 * scale);
    // And bilinear: linear in the transported field for a fixed advecting one.
    Vec q = random_field(m.n_u(), 3);
    Vec r = random_field(m.n_v(), 4);
    apply_dirichlet(m, t, q, r);
    EXPECT_GT((lc.cu() * q - lc.cu() * u).norm(), 1e-3 * scale);  // not a constant operator
  }
}

TEST(Ns2dSemiImplicit, ConvectionIsSkewForADivergenceFreeAdvectingField) {
  // q . W C(a) q = 0 when D a = 0 (W the face volumes), the discrete form of
  // int q . (a . grad) q = -1/2 int |q|^2 div a: the transport neither makes nor destroys
  // kinetic energy. `a` is a random field projected by one solver step (divergence 1e-12).
  const double L = 2 * kPi;
  Solver s(MacLayout(Grid::uniform(24, 20, 0.0, 0.0, L, L), periodic_box()), 1e-3);
  s.set_initial([](double x, double y) { return std::sin(x) * std::cos(2 * y) + 0.3 * std::cos(3 * x); },
                [](double x, double y) { return std::cos(x) * std::sin(y) + 0.2 * std::sin(2 * x + y); });
  s.step(1e-3);
  ASSERT_LT(s.max_divergence(), 1e-10);
  const auto& m = s.layout();
  LinearizedConvection lc(m);
  lc.update(s.u(), s.v(), s.time());
  const Operators op = build_operators(m);
  const Vec q = random_field(m.n_u(), 7), r = random_field(m.n_v(), 8);
  const double energy = q.dot(op.vol_u.cwiseProduct(lc.cu() * q)) +
                        r.dot(op.vol_v.cwiseProduct(lc.cv() * r));
  const double scale = q.cwiseAbs().dot(op.vol_u.cwiseProduct((lc.cu() * q).cwiseAbs()));
  std::printf("skew: q.W C q = %.3e against |q| W |C q| = %.3e\n", energy, scale);
  EXPECT_LT(std::abs(energy), 1e-10 * scale);
}

namespace {

// The Taylor-Green vortex (u = sin x cos y F(t), F = exp(-2 nu t)) plus a uniform stream
// (U0, V0), on [0, 2 pi]^2 periodic: the vortex is carried by the stream, so the convection is
// not the pressure gradient alone and its time error shows.
std::unique_ptr<Solver> advected_vortex(int n, double nu, double dt, ConvectionScheme scheme,
                                        double u0) {
  auto s = std::make_unique<Solver>(
      MacLayout(Grid::uniform(n, n, 0.0, 0.0, 2 * kPi, 2 * kPi), periodic_box()), nu);
  s->set_convection(scheme);
  TaylorGreen tg{nu};
  s->set_initial([&](double x, double y) { return u0 + tg.u(x, y, 0.0); },
                [&](double x, double y) { return 0.5 * u0 + tg.v(x, y, 0.0); },
                [&](double x, double y) { return tg.p(x, y, -0.5 * dt); });
  return s;
}

}  // namespace

TEST(Ns2dSemiImplicit, SecondOrderInTimeAtCourantNumbersAboveOne) {
  // Self-convergence on one grid (the spatial error cancels in the differences): with the
  // stream U0 = 2 m/s the Courant numbers are (2 + 1 + 1.5) dt / h = 2.9, 1.4, 0.7 at the three
  // steps. Second order: the ratio of successive differences near 4.
  const int n = 32;
  const double nu = 0.05, t_end = 0.8;
  std::vector<Vec> sol;
  for (double dt : {0.04, 0.02, 0.01}) {
    auto s = advected_vortex(n, nu, dt, ConvectionScheme::semi_implicit, 2.0);
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int k = 0; k < steps; ++k) s->step(dt);
    sol.push_back(s->u());
  }
  const auto [d1, d2, order] = partita::test::self_convergence(sol);
  std::printf("semi-implicit time: differences %.3e %.3e, order %.3f\n", d1, d2, order);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(order, 2.3);
}

TEST(Ns2dSemiImplicit, AgreesWithAb2WithinTheTimeErrorAndStaysBoundedWhereAb2BlowsUp) {
  const int n = 32;
  const double nu = 1e-3, t_end = 4.0;  // nearly inviscid: AB2's instability is not damped
  const double h = 2 * kPi / n;
  // AB2 at Courant 0.4 is the reference; the semi-implicit step at Courant 2 (5x longer) lands
  // within its O(dt^2) error of it; AB2 at Courant 2 grows without bound.
  const double speed = 2.0 + 1.0 + 1.0 + 1.0;  // |U0| + |V0| + the vortex's |u| + |v|, m/s
  const double dt_small = 0.4 * h / speed, dt_big = 2.0 * h / speed;
  auto run = [&](ConvectionScheme scheme, double dt, double& peak) {
    auto s = advected_vortex(n, nu, dt, scheme, 2.0);
    peak = 0.0;
    try {
      while (s->time() < t_end - 1e-12) {
        s->step(std::min(dt, t_end - s->time()));
        peak = std::max(peak, s->u().cwiseAbs().maxCoeff());
        if (peak > 100.0) break;
      }
    } catch (const partita::NumericalError&) {
      peak = std::numeric_limits<double>::infinity();
    }
    return Vec(s->u());
  };
  double peak_ref, peak_semi, peak_ab2;
  const Vec ref = run(ConvectionScheme::ab2, dt_small, peak_ref);
  const Vec semi = run(ConvectionScheme::semi_implicit, dt_big, peak_semi);
  run(ConvectionScheme::ab2, dt_big, peak_ab2);
  const double diff = (semi - ref).cwiseAbs().maxCoeff();
  std::printf("Courant 2: semi-implicit peak %.3f (reference %.3f), difference %.3e; AB2 peak %.3g\n",
              peak_semi, peak_ref, diff, peak_ab2);
  EXPECT_LT(peak_semi, 1.05 * peak_ref);  // bounded: the transport conserves energy
  // Measured 0.085 (2.8 % of |u|max = 3 m/s) after the vortex has crossed the box 1.3 times:
  // the phase error of Courant-2 steps, O(dt^2) by the test above; bound 5 % of |u|max.
  EXPECT_LT(diff, 0.05 * peak_ref);
  EXPECT_GT(peak_ab2, 10.0);  // AB2 beyond its limit blows up (or stops with an error)
}

TEST(Ns2dSemiImplicit, RepeatedStepsFromARestoredStateAreBitForBitAFreshSolversSteps) {
  // A coupling iteration restores the window's state and steps again: the systems kept from the
  // last step with the same advecting field must give what a fresh solver restored to that
  // state computes, bit for bit, and a state of another time must not reuse them.
  auto a = advected_vortex(24, 0.05, 0.05, ConvectionScheme::semi_implicit, 2.0);
  for (int k = 0; k < 3; ++k) a->step(0.05);
  const Solver::State s = a->state();
  EXPECT_EQ(s.history, ConvectionScheme::semi_implicit);
  a->step(0.05);
  const Vec first = a->u();
  a->step(0.05);  // another advecting field in the kept systems
  a->restore(s);
  a->step(0.05);
  EXPECT_TRUE(a->u() == first);
  auto b = advected_vortex(24, 0.05, 0.05, ConvectionScheme::semi_implicit, 2.0);
  b->restore(s);
  b->step(0.05);
  EXPECT_TRUE(b->u() == first);
  // A state written under AB2 holds N(u^{n-1}), not u^{n-1}: restored here it is dropped, and
  // the step is the semi-implicit first step from that field (a = u^n).
  auto c = advected_vortex(24, 0.05, 0.05, ConvectionScheme::ab2, 2.0);
  for (int k = 0; k < 3; ++k) c->step(0.05);
  const Solver::State ab2_state = c->state();
  EXPECT_EQ(ab2_state.history, ConvectionScheme::ab2);
  auto d = advected_vortex(24, 0.05, 0.05, ConvectionScheme::semi_implicit, 2.0);
  d->restore(ab2_state);
  d->step(0.05);
  Solver::State no_history = ab2_state;
  no_history.nu_old.resize(0);
  no_history.nv_old.resize(0);
  auto e = advected_vortex(24, 0.05, 0.05, ConvectionScheme::semi_implicit, 2.0);
  e->restore(no_history);
  e->step(0.05);
  EXPECT_TRUE(d->u() == e->u());
}
