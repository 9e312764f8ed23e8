// The 1D elastic tube coupled end to end: `fsi run cases/elastic_tube_1d` with real coupler,
// fluid and solid processes over ZeroMQ ipc, checked against the targets, against each
// other, and against a monolithic solve of the same discrete equations.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"
#include "partita/tube/fluid.hpp"
#include "partita/tube/wall.hpp"
#include "tube/monolithic.hpp"

using namespace partita;
using namespace partita::testing;

namespace {

const fs::path kCase = source("cases/elastic_tube_1d");

// Runs once per test binary and shares the results: each run takes about a second.
struct Runs {
  RunResult iqn = fsi("run", kCase, {}, "iqn");
  RunResult aitken = fsi("run", kCase, {"coupling.acceleration.kind=\"aitken\""}, "aitken");
};
const Runs& runs() {
  static Runs r;
  return r;
}

Eigen::MatrixXd monolithic_pressure() {
  const Config root = Config::load(kCase / "case.toml");
  const auto fluid = tube::read_fluid_options(root.table("participants").table("fluid").table("settings"));
  const auto wall = tube::read_wall_settings(root.table("participants").table("solid").table("settings"));
  tube::MonolithicTube mono(fluid, wall.tube_law);
  Eigen::MatrixXd p(100, fluid.cells);
  for (int n = 0; n < 100; ++n) {
    mono.step(0.01);
    p.row(n) = mono.state().pressure.transpose();
  }
  return p;
}

double max_relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  // Per window, |a - b| / |b| in the 2-norm over the interface (the convergence measure's norm).
  double worst = 0;
  for (Eigen::Index n = 0; n < a.rows(); ++n) {
    worst = std::max(worst, (a.row(n) - b.row(n)).norm() / b.row(n).norm());
  }
  return worst;
}

}  // namespace

TEST(TubeCoupled, IqnIlsMeetsTheIterationTarget) {
  const auto& r = runs().iqn;
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(summary_number(r.dir, "windows"), 100);
  EXPECT_EQ(summary_number(r.dir, "windows_not_converged"), 0);
  // Issue target: at most 6 iterations per window on average with relative tolerance 1e-5 on
  // both fields (preCICE 3.4.1 needs 8.50 with its tutorial settings: reference file).
  const double mean = summary_number(r.dir, "mean_iterations");
  EXPECT_LE(mean, 6.0) << r.output;
  EXPECT_GE(mean, 2.0);  // two passes at least: the pressure measure needs a previous iterate
  const Eigen::MatrixXd p = interface_field(r.dir, "pressure");
  EXPECT_EQ(p.rows(), 100);
  EXPECT_EQ(p.cols(), 100);
  EXPECT_TRUE(p.allFinite());
}

TEST(TubeCoupled, AitkenConvergesInEveryWindowWithoutStalling) {
  const auto& r = runs().aitken;
  ASSERT_EQ(r.code, 0) << r.output;  // on_max_iterations = "stop": any stall fails the run
  EXPECT_EQ(summary_number(r.dir, "windows_not_converged"), 0);
  // Issue target: at most 40 per window on average (preCICE: 60 with max 300 iterations).
  EXPECT_LE(summary_number(r.dir, "mean_iterations"), 40.0);
}

TEST(TubeCoupled, AitkenIqnIlsAndMonolithicAgree) {
  const auto& r = runs();
  ASSERT_EQ(r.iqn.code, 0);
  ASSERT_EQ(r.aitken.code, 0);
  const Eigen::MatrixXd p_iqn = interface_field(r.iqn.dir, "pressure");
  const Eigen::MatrixXd p_ait = interface_field(r.aitken.dir, "pressure");
  const Eigen::MatrixXd p_mono = monolithic_pressure();
  // Each window stops once the relative change is below the tolerance 1e-5; the remaining error
  // of a converging iteration is of the order of its last correction, and it carries into later
  // windows through the state. Bound: 2 x tolerance against the exact discrete solution, so
  // 4 x tolerance between two partitioned runs (measured 8.7e-6, 8.5e-6 and 1.5e-5:
  // BENCHMARKS.md).
  const double tol = 2e-5;
  std::cout << "measured max relative pressure difference per window: IQN-ILS vs monolithic "
            << max_relative_difference(p_iqn, p_mono) << ", Aitken vs monolithic "
            << max_relative_difference(p_ait, p_mono) << ", Aitken vs IQN-ILS "
            << max_relative_difference(p_ait, p_iqn) << std::endl;
  EXPECT_LT(max_relative_difference(p_iqn, p_mono), tol);
  EXPECT_LT(max_relative_difference(p_ait, p_mono), tol);
  EXPECT_LT(max_relative_difference(p_ait, p_iqn), 2 * tol);
  // ... and the measure can fail: the same solution one window out of step differs by far more.
  EXPECT_GT(max_relative_difference(p_mono.topRows(99), p_mono.bottomRows(99)), 100 * tol);
}

TEST(TubeCoupled, ExplicitCouplingIsFlaggedByTheStabilityProbe) {
  const auto r = fsi("run", kCase, {"coupling.scheme=\"serial-explicit\"", "coupling.max_iterations=1"},
                     "explicit");
  // The probe warns before window 0 is solved; the explicit run then goes wrong (preCICE's
  // "runs, but wrong", reference file) or, here, leaves the tube law's range and stops.
  // The probe's power iteration finds the dominant eigenvalue of one Gauss-Seidel pass: -54.68
  // for this discretization with the non-reflecting outlet, from the assembled 100x100 iteration
  // matrix, and -54.69 from the closed form -1/(kappa z_1)^2 (docs/tube_stability.md). 2 %
  // allows for the probe's three passes and its finite-difference step.
  EXPECT_NEAR(summary_number(r.dir, "probe_amplification"), 54.68, 0.02 * 54.68);
  const auto warning = r.output.find("WARNING: stability probe");
  ASSERT_NE(warning, std::string::npos) << r.output;
  // Deterministic: the solid reports the range error, so the coupler stops the run (exit 4).
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_LT(warning, r.output.find("run failed")) << r.output;
  EXPECT_NE(r.output.find("tube law's range"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is not used"), std::string::npos) << r.output;  // the acceleration
}

TEST(TubeCoupled, ExplicitMatchesImplicitToFirstOrderWhereStable) {
  // A stiff wall (E = 1e9, c = 42100 m/s) keeps one Gauss-Seidel pass below |lambda| = 0.2 even
  // for the smallest window (the probe measures it), inside the explicit scheme's bound 1/4
  // (docs/tube_stability.md), so it is stable and its splitting error is O(dt).
  const double c = std::sqrt(1e9 * 1.0 / (2 * 1.0 * 0.5641895835477563));
  std::vector<double> err;
  for (double dt : {0.008, 0.004, 0.002}) {
    const std::vector<std::string> common{
        "participants.solid.settings.young_modulus=1e9",
        "participants.fluid.settings.outlet_wave_speed=" + std::to_string(c),
        "run.window_size=" + std::to_string(dt), "run.end_time=0.2"};
    auto exp_sets = common;
    exp_sets.push_back("coupling.scheme=\"serial-explicit\"");
    exp_sets.push_back("coupling.max_iterations=1");
    const auto& imp_sets = common;
    const auto e = fsi("run", kCase, exp_sets, "order-exp");
    const auto i = fsi("run", kCase, imp_sets, "order-imp");
    ASSERT_EQ(e.code, 0) << e.output;
    ASSERT_EQ(i.code, 0) << i.output;
    EXPECT_LT(summary_number(e.dir, "probe_amplification"), 0.25) << "dt " << dt;
    // The explicit scheme lags the area by a window (the solid sees p^n, not p^{n+1}), so the
    // area is where the splitting error shows; in the pressure it enters only through the wall's
    // compliance (~1/c^2), which for this stiff wall leaves an apparent order near 2
    // (BENCHMARKS.md).
    const Eigen::MatrixXd ae = interface_field(e.dir, "area");
    const Eigen::MatrixXd ai = interface_field(i.dir, "area");
    err.push_back((ae.bottomRows(1) - ai.bottomRows(1)).norm());
  }
  const double order1 = std::log2(err[0] / err[1]);
  const double order2 = std::log2(err[1] / err[2]);
  std::cout << "explicit - implicit area at t = 0.2 s, dt = 0.008, 0.004, 0.002: " << err[0]
            << " " << err[1] << " " << err[2] << "; observed orders " << order1 << " " << order2
            << std::endl;
  RecordProperty("explicit_area_error", std::to_string(err[0]) + " " + std::to_string(err[1]) +
                                            " " + std::to_string(err[2]));
  // First order: the observed order between successive halvings is 1 (0.8-1.2 leaves room for
  // the pre-asymptotic range, not for order 0 or 2).
  EXPECT_GT(order1, 0.8) << err[0] << " " << err[1];
  EXPECT_LT(order1, 1.2) << err[0] << " " << err[1];
  EXPECT_GT(order2, 0.8) << err[1] << " " << err[2];
  EXPECT_LT(order2, 1.2) << err[1] << " " << err[2];
}

TEST(TubeCoupled, SolidWrittenInPythonGivesTheSameRun) {
  if (std::system("/usr/bin/python3 -c 'import zmq' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 cannot import zmq (Debian package python3-zmq)";
  }
  const auto& cpp = runs().iqn;
  ASSERT_EQ(cpp.code, 0);
  const auto py = fsi("run", kCase,
                      {"participants.solid.program=\"" +
                       source("solid/tube/python/tube_law_solid.py").string() + "\""},
                      "python");
  ASSERT_EQ(py.code, 0) << py.output;
  // Same equations, evaluated in a different order of operations: round-off differences move
  // where inside the 1e-5 tolerance band each window stops (measured 2.8e-6), so the bound is
  // that of the Aitken/IQN-ILS agreement above, and the iteration counts match to a tenth.
  EXPECT_LT(max_relative_difference(interface_field(py.dir, "pressure"),
                                    interface_field(cpp.dir, "pressure")),
            1e-4);
  EXPECT_NEAR(summary_number(py.dir, "mean_iterations"), summary_number(cpp.dir, "mean_iterations"),
              0.1);
}

TEST(TubeCoupled, WallWithInertiaIsOneLineAndHeavierWallsCoupleMoreEasily) {
  // model = "ring": the wall gets a density, so the density ratio becomes a knob. A heavier
  // wall weakens the added-mass coupling (beta = (omega dt)^2 / (1 + (omega dt)^2) in
  // docs/tube_stability.md), so IQN-ILS needs fewer iterations.
  auto ring = [](double density) {
    return fsi("run", kCase,
               {"participants.solid.settings.model=\"ring\"",
                "participants.solid.settings.wall_density=" + std::to_string(density),
                "run.end_time=0.3"},
               "ring");
  };
  const auto light = ring(1.0), heavy = ring(1000.0);
  ASSERT_EQ(light.code, 0) << light.output;
  ASSERT_EQ(heavy.code, 0) << heavy.output;
  EXPECT_LT(summary_number(heavy.dir, "mean_iterations"),
            summary_number(light.dir, "mean_iterations"));
  EXPECT_TRUE(interface_field(heavy.dir, "area").allFinite());
}
