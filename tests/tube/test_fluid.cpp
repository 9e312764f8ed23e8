// The tube fluid alone, against what the continuous equations say for a rigid tube, and the
// discrete properties the coupling relies on (mass conservation, Newton, Jacobians).
#include <gtest/gtest.h>

#include <Eigen/SparseLU>
#include <cmath>
#include <functional>
#include <numbers>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/tube/banded_lu.hpp"
#include "partita/tube/fluid.hpp"

using namespace partita::tube;
using Eigen::VectorXd;

namespace {

FluidOptions reference_options(Outlet outlet) {
  FluidOptions o;  // the reference parameter set (elastic_tube_1d.toml)
  o.outlet = outlet;
  o.outlet_wave_speed = outlet == Outlet::non_reflecting ? 94.14 : 0.0;
  return o;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const partita::Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// Rigid tube, steady inlet: v = v_in on every face, p = p_L everywhere (no losses, no
// acceleration), for both outlets.
TEST(TubeFluid, RigidTubeSteadyStateIsUniform) {
  for (Outlet outlet : {Outlet::fixed_pressure, Outlet::non_reflecting}) {
    FluidOptions o = reference_options(outlet);
    o.inlet.amplitude = 0.0;
    o.outlet_pressure = 3.0;
    o.initial_pressure = 3.0;
    o.initial_velocity = 7.0;  // starts off the inlet value: one window accelerates the column
    TubeFluid f(o);
    const VectorXd area = VectorXd::Constant(o.cells, 1.0);
    for (int n = 0; n < 4; ++n) {
      f.solve_window(area, 0.01);
      f.commit();
    }
    const auto& s = f.state();
    EXPECT_LT((s.velocity.array() - 10.0).abs().maxCoeff(), 1e-12);
    // After the first window the column no longer accelerates: p = p_L exactly (fixed
    // pressure); the non-reflecting p_L itself moved once by c (v_N - v_N^n) = c * 3.
    const double p_l = outlet == Outlet::fixed_pressure ? 3.0 : 3.0 + 94.14 * 3.0;
    EXPECT_LT((s.pressure.array() - p_l).abs().maxCoeff(), 1e-9);
  }
}

// Rigid tube, unsteady inlet: the whole column moves with v_in(t) and
// p(x) = p_L + (L - x) dv/dt, with the backward-Euler dv/dt = (v_in^{n+1} - v_in^n)/dt:
// linear in x, exactly, on the staggered grid.
TEST(TubeFluid, RigidTubeUnsteadyPressureIsLinear) {
  for (Outlet outlet : {Outlet::fixed_pressure, Outlet::non_reflecting}) {
    const FluidOptions o = reference_options(outlet);
    TubeFluid f(o);
    const VectorXd area = VectorXd::Constant(o.cells, 1.0);
    const auto x = f.cell_centres();
    const double dt = 0.01;
    for (int n = 0; n < 10; ++n) {
      const double v_old = f.state().velocity[0];
      const VectorXd p = f.solve_window(area, dt);
      const double v_new = o.inlet((n + 1) * dt);
      EXPECT_LT((f.pending().velocity.array() - v_new).abs().maxCoeff(), 1e-11);
      const double dvdt = (v_new - v_old) / dt;
      const double p_l = f.pending().outlet_pressure;
      for (int i = 0; i < o.cells; ++i) {
        EXPECT_NEAR(p[i], p_l + (o.length - x[static_cast<std::size_t>(i)]) * dvdt,
                    1e-9 * (1.0 + std::abs(dvdt) * o.length));
      }
      f.commit();
    }
  }
}

// Summing the mass rows: dx sum_i (A_i^{n+1} - A_i^n)/dt = Q_0 - Q_N, to round-off, for any
// area history.
TEST(TubeFluid, MassIsConservedToRoundOffEveryWindow) {
  const FluidOptions o = reference_options(Outlet::non_reflecting);
  TubeFluid f(o);
  const auto x = f.cell_centres();
  const double dt = 0.01;
  for (int n = 0; n < 20; ++n) {
    const double t = (n + 1) * dt;
    VectorXd area(o.cells);
    for (int i = 0; i < o.cells; ++i) {
      const double xi = x[static_cast<std::size_t>(i)];
      area[i] = 1.0 + 0.05 * std::sin(2 * std::numbers::pi * xi / o.length - 20 * t);
    }
    const VectorXd area_old = f.state().area;
    f.solve_window(area, dt);
    const VectorXd& v = f.pending().velocity;
    const double stored = f.dx() * (area - area_old).sum() / dt;
    const double through = area[0] * v[0] - area[o.cells - 1] * v[o.cells];
    const double scale = area[0] * std::abs(v[0]);
    EXPECT_LT(std::abs(stored - through), 1e-13 * scale) << "window " << n;
    f.commit();
  }
}

// Newton: the residual history falls quadratically, r_{k+1} <= C r_k^2. With the area given
// the mass rows are linear in v, so Newton reaches round-off in two steps; the first step's
// residual is the quadratic remainder of the momentum flux.
TEST(TubeFluid, NewtonConvergesQuadratically) {
  FluidOptions o = reference_options(Outlet::non_reflecting);
  o.newton_tolerance = 1e-14;
  TubeFluid f(o);
  const auto x = f.cell_centres();
  VectorXd area(o.cells);
  for (int i = 0; i < o.cells; ++i) {
    area[i] = 1.0 + 0.1 * std::cos(std::numbers::pi * x[static_cast<std::size_t>(i)] / o.length);
  }
  f.solve_window(area, 0.01);
  const auto& h = f.newton_history();
  ::testing::Test::RecordProperty("newton_history", ::testing::PrintToString(h));
  // Exactly two steps: v from the (linear) mass rows, then p; the second step lands on
  // round-off, far below C r_1^2 for any C of order one (C = 1 here; r_1 is about 3e-2).
  ASSERT_EQ(h.size(), 3u) << ::testing::PrintToString(h);
  EXPECT_GT(h[1], 1e-6);
  EXPECT_LT(h[2], 1.0 * h[1] * h[1]);
  EXPECT_LT(h[2], 1e-14);
}

// The analytic Jacobians d_x R and d_A R (used by Newton, the monolithic solver and the
// stability analysis) against central differences.
TEST(TubeFluid, JacobiansMatchFiniteDifferences) {
  for (Outlet outlet : {Outlet::fixed_pressure, Outlet::non_reflecting}) {
    FluidOptions o = reference_options(outlet);
    o.cells = 8;
    TubeFluid f(o);
    VectorXd area(o.cells), v(o.cells + 1), p(o.cells);
    for (int i = 0; i < o.cells; ++i) area[i] = 1.0 + 0.1 * std::sin(i);
    for (int j = 0; j <= o.cells; ++j) v[j] = 10.0 + std::cos(j);
    v[3] = -0.5;  // a reversed face exercises the other upwind branch
    for (int i = 0; i < o.cells; ++i) p[i] = 100.0 * std::sin(0.3 * i);
    const VectorXd x = f.pack(v, p);
    VectorXd r, rp, rm;
    SparseMatrix jx, ja;
    f.assemble(area, x, 0.01, r, &jx, &ja);
    const Eigen::MatrixXd jxd(jx), jad(ja);
    const double h = 1e-6;
    for (int c = 0; c < x.size(); ++c) {
      VectorXd xp = x, xm = x;
      xp[c] += h;
      xm[c] -= h;
      f.assemble(area, xp, 0.01, rp, nullptr, nullptr);
      f.assemble(area, xm, 0.01, rm, nullptr, nullptr);
      const VectorXd fd = (rp - rm) / (2 * h);
      EXPECT_LT((fd - jxd.col(c)).cwiseAbs().maxCoeff(), 1e-5 * (1 + fd.cwiseAbs().maxCoeff()))
          << "unknown " << c;
    }
    for (int c = 0; c < area.size(); ++c) {
      VectorXd ap = area, am = area;
      ap[c] += h;
      am[c] -= h;
      f.assemble(ap, x, 0.01, rp, nullptr, nullptr);
      f.assemble(am, x, 0.01, rm, nullptr, nullptr);
      const VectorXd fd = (rp - rm) / (2 * h);
      EXPECT_LT((fd - jad.col(c)).cwiseAbs().maxCoeff(), 1e-5 * (1 + fd.cwiseAbs().maxCoeff()))
          << "area " << c;
    }
  }
}

// solve_window does not commit; restore() brings back a checkpoint exactly.
TEST(TubeFluid, CheckpointRestoreRepeatsTheWindow) {
  TubeFluid f(reference_options(Outlet::non_reflecting));
  const VectorXd a1 = VectorXd::Constant(100, 1.01), a2 = VectorXd::Constant(100, 0.99);
  f.solve_window(a1, 0.01);
  f.commit();
  const TubeFluid::State saved = f.state();
  const VectorXd first = f.solve_window(a2, 0.01);
  f.solve_window(a1, 0.01);  // another coupling iteration
  f.restore(saved);
  const VectorXd again = f.solve_window(a2, 0.01);
  EXPECT_LT((first - again).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(f.state().time, saved.time);
}

TEST(TubeFluid, BadAreaIsANumericalErrorNamingTheCell) {
  TubeFluid f(reference_options(Outlet::fixed_pressure));
  VectorXd a = VectorXd::Constant(100, 1.0);
  a[7] = -0.2;
  const std::string msg = error_of([&] { f.solve_window(a, 0.01); });
  EXPECT_NE(msg.find("cell 7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("positive"), std::string::npos) << msg;
}

TEST(TubeFluidSettings, ReadsKeysAndNamesTyposAndMissingKeys) {
  const auto ok = partita::Config::parse(
      "length = 10.0\ncells = 50\noutlet = \"non-reflecting\"\noutlet_wave_speed = 94.14\n"
      "inlet_velocity_amplitude = 2.0\n",
      "fluid.toml");
  const FluidOptions o = read_fluid_options(ok);
  EXPECT_EQ(o.cells, 50);
  EXPECT_EQ(o.outlet, Outlet::non_reflecting);
  EXPECT_DOUBLE_EQ(o.inlet.amplitude, 2.0);
  EXPECT_DOUBLE_EQ(o.inlet.frequency, 5.0);

  const auto typo = partita::Config::parse(
      "length = 10.0\ncells = 50\noutlet = \"fixed-pressure\"\ninlet_velocity_amplitde = 2.0\n",
      "fluid.toml");
  std::string msg = error_of([&] { read_fluid_options(typo); });
  EXPECT_NE(msg.find("fluid.toml:4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Did you mean `inlet_velocity_amplitude`?"), std::string::npos) << msg;

  const auto missing = partita::Config::parse(
      "length = 10.0\ncells = 50\noutlet = \"non-reflecting\"\n", "fluid.toml");
  msg = error_of([&] { read_fluid_options(missing); });
  EXPECT_NE(msg.find("`outlet_wave_speed`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("required"), std::string::npos) << msg;

  const auto outlet = partita::Config::parse(
      "length = 10.0\ncells = 50\noutlet = \"non-reflectin\"\n", "fluid.toml");
  msg = error_of([&] { read_fluid_options(outlet); });
  EXPECT_NE(msg.find("Did you mean `non-reflecting`?"), std::string::npos) << msg;

  const auto range = partita::Config::parse(
      "length = -1.0\ncells = 50\noutlet = \"fixed-pressure\"\n", "fluid.toml");
  msg = error_of([&] { read_fluid_options(range); });
  EXPECT_NE(msg.find("`length` = -1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
}

// The banded LU on the interleaved ordering against Eigen's general sparse LU, on a fluid
// Jacobian with both upwind branches and a non-reflecting outlet row.
TEST(BandedLU, SolvesTheFluidJacobianLikeSparseLU) {
  FluidOptions o = reference_options(Outlet::non_reflecting);
  o.cells = 12;
  TubeFluid f(o);
  VectorXd area(o.cells), v(o.cells + 1), p(o.cells);
  for (int i = 0; i < o.cells; ++i) area[i] = 1.0 + 0.2 * std::sin(i);
  for (int j = 0; j <= o.cells; ++j) v[j] = 5.0 + 8.0 * std::cos(j);
  for (int i = 0; i < o.cells; ++i) p[i] = 50.0 * std::cos(0.7 * i);
  VectorXd r;
  SparseMatrix jx;
  f.assemble(area, f.pack(v, p), 0.01, r, &jx, nullptr);
  BandedLU banded;
  ASSERT_TRUE(banded.factorize(jx, f.band_ordering()));
  EXPECT_EQ(banded.lower_bandwidth(), 2);
  EXPECT_EQ(banded.upper_bandwidth(), 2);
  Eigen::SparseLU<SparseMatrix> lu(jx);
  ASSERT_EQ(lu.info(), Eigen::Success);
  const VectorXd x_ref = lu.solve(r), x = banded.solve(r);
  EXPECT_LT((x - x_ref).cwiseAbs().maxCoeff(), 1e-10 * x_ref.cwiseAbs().maxCoeff());
  EXPECT_LT((jx * x - r).cwiseAbs().maxCoeff(), 1e-10 * r.cwiseAbs().maxCoeff());
}
