// The static Newton solver's globalization (static_solver.cpp): the watchdog line search keeps
// the full Newton steps that converge (CSM1 at the CI-coarse mesh: the same iterations as plain
// Newton) and rescues a load step on which plain Newton inverts an element.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <numeric>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/fem/case_setup.hpp"

namespace partita::fem {
namespace {

int iterations(const StaticResult& r) {
  int n = 0;
  for (const auto& s : r.steps) n += static_cast<int>(s.residuals.size()) - 1;
  return n;
}

SolidCase csm1(double size, double gravity, int load_steps, LineSearch ls) {
  test::scratch_dir("static_csm1");
  const auto file =
      std::filesystem::path(PARTITA_SOURCE_DIR) / "cases" / "turek_hron_csm1" / "case.toml";
  SolidCase sc = setup_solid_case(Config::load(file).table("solid"),
                                  {.size = size, .order = {}, .time_step = {}, .end_time = {}});
  sc.loads.force *= gravity / 2.0;  // the case's gravity is 2 m/s^2
  sc.statics.load_steps = load_steps;
  sc.statics.line_search = ls;
  sc.statics.max_iterations = 60;
  return sc;
}

// CSM1, h = 0.01 (72 quad9): plain Newton takes 7 iterations in one load step and 4 x 5-6 in
// four; the energy line search of the first version took 16 and 36 (BENCHMARKS.md).
TEST(StaticSolver, LineSearchKeepsTheFullNewtonStepsOnCSM1) {
  for (int steps : {1, 4}) {
    SolidCase plain = csm1(0.01, 2.0, steps, LineSearch::none);
    const StaticResult a = solve_static(*plain.model, plain.loads, plain.statics);
    SolidCase ls = csm1(0.01, 2.0, steps, LineSearch::backtracking);
    const StaticResult b = solve_static(*ls.model, ls.loads, ls.statics);
    EXPECT_EQ(iterations(b), iterations(a)) << steps << " load steps";
    EXPECT_LE(iterations(b), steps == 1 ? 7 : 24);
    for (const auto& s : b.steps) EXPECT_EQ(s.watchdog_reverts, 0);
    EXPECT_LT((b.u - a.u).norm(), 1e-9 * a.u.norm());
    std::cout << steps << " load steps: " << iterations(a) << " Newton iterations plain, "
              << iterations(b) << " with the line search\n";
  }
}

const char* const kStrip = test::kStripGeo;

SolidCase strip(double traction, int load_steps, LineSearch ls) {
  const auto dir = test::scratch_dir("static_strip");
  test::write_file(dir, "strip.geo", kStrip);
  const auto file = test::write_file(dir, "case.toml", R"(
[solid]
[solid.mesh]
file = "strip.geo"
order = 1
[[solid.materials]]
group = "body"
model = "saint-venant-kirchhoff"
youngs_modulus = 1e6
poisson_ratio = 0.3
[[solid.dirichlet]]
group = "clamp"
[[solid.traction]]
group = "tip"
value = [0.0, -1.0]
)");
  SolidCase sc = setup_solid_case(Config::load(file).table("solid"));
  sc.loads.force *= traction;
  sc.statics.load_steps = load_steps;
  sc.statics.line_search = ls;
  sc.statics.max_iterations = 60;
  return sc;
}

// A 1 m x 0.1 m SVK strip (E = 1e6 Pa, tri3) under a tip shear of 2e4 Pa in one load step
// (P L^2 / EI = 24: the tip swings down by about 0.8 L): the first full Newton step turns an
// element inside out and plain Newton stops there; the line search halves that step and
// converges to the solution that 20 load steps of plain Newton reach.
TEST(StaticSolver, LineSearchRescuesALargeLoadStep) {
  SolidCase plain = strip(2e4, 1, LineSearch::none);
  plain.statics.max_cutbacks = 0;  // a failed step is an error at once
  EXPECT_THROW(solve_static(*plain.model, plain.loads, plain.statics), InvertedElementError);
  SolidCase ls = strip(2e4, 1, LineSearch::backtracking);
  const StaticResult r = solve_static(*ls.model, ls.loads, ls.statics);
  SolidCase stepped = strip(2e4, 20, LineSearch::none);
  const StaticResult ref = solve_static(*stepped.model, stepped.loads, stepped.statics);
  EXPECT_LT((r.u - ref.u).norm(), 1e-8 * ref.u.norm());
  EXPECT_GT(r.steps.at(0).backtracks, 0);
  std::cout << "strip, 2e4 Pa in one step: " << iterations(r) << " Newton iterations, "
            << r.steps.at(0).backtracks << " reduced steps; 20 plain load steps: "
            << iterations(ref) << "\n";
}

}  // namespace
}  // namespace partita::fem

namespace partita::fem {
namespace {

// CSM1 with gravity raised 3x to 20x in one load step: plain Newton converges (the flag hangs,
// stable) in 9-14 iterations, but its |r| stays above the start for 5-11 of them, so the
// watchdog (reference over passing states only) returns to the checkpoint once and converges
// to the same solution in 20-26 iterations. The first watchdog version matched plain Newton
// here only because the watched states' raised |r| entered its reference (a ratchet that lets
// |r| grow without bound, WatchdogReferenceDoesNotRatchet).
TEST(StaticSolver, LineSearchRevertsOnHeavierLoadsAndConverges) {
  for (double g : {6.0, 20.0, 40.0}) {
    SolidCase plain = csm1(0.01, g, 1, LineSearch::none);
    const StaticResult a = solve_static(*plain.model, plain.loads, plain.statics);
    SolidCase ls = csm1(0.01, g, 1, LineSearch::backtracking);
    const StaticResult b = solve_static(*ls.model, ls.loads, ls.statics);
    std::cout << "gravity " << g << ": plain " << iterations(a) << ", line search "
              << iterations(b) << " (" << b.steps[0].watchdog_reverts << " reverts)\n";
    EXPECT_GE(b.steps[0].watchdog_reverts, 1) << g;
    EXPECT_LE(iterations(b), 30) << g;
    EXPECT_LT((b.u - a.u).norm(), 1e-8 * a.u.norm()) << g;
  }
}

// The acceptance rule on the reviewer's sequence |r| = 1 -> 1e4 -> 5e3 -> 5e7 -> 2.5e7 -> ...:
// every state after the first is above the checkpoint's |r| = 1, so none passes and the fifth
// non-passing step reverts; the reference stays 1.
TEST(StaticSolver, WatchdogReferenceDoesNotRatchet) {
  using W = detail::Watchdog;
  W w(5, 1.0);
  for (double r : {1e4, 5e3, 5e7, 2.5e7}) {
    EXPECT_EQ(w.judge(r, 1.0, true), W::Verdict::watch) << r;
    EXPECT_EQ(w.reference(), 1.0);
  }
  EXPECT_EQ(w.judge(1e7, 1.0, true), W::Verdict::revert);
  EXPECT_EQ(w.watched(), 0);
  // Non-monotone over passing states (GLL): a checkpoint may rise, but only below the largest
  // of the last 5 checkpoints, which never grows.
  W v(5, 1.0);
  EXPECT_EQ(v.judge(2.0, 1.0, true), W::Verdict::watch);
  EXPECT_EQ(v.judge(0.5, 1.0, true), W::Verdict::pass);
  EXPECT_EQ(v.judge(0.9, 1.0, true), W::Verdict::pass);
  EXPECT_EQ(v.reference(), 1.0);
  for (double r : {0.8, 0.7, 0.6}) EXPECT_EQ(v.judge(r, 1.0, true), W::Verdict::pass);
  EXPECT_DOUBLE_EQ(v.reference(), 0.9);  // the 1.0 and 0.5 left the memory of 5
  EXPECT_EQ(v.judge(0.95, 1.0, true), W::Verdict::watch);
  // A non-finite or inverted watched step reverts at once.
  EXPECT_EQ(v.judge(0.1, 1.0, false), W::Verdict::revert);
  EXPECT_THROW(W(0, 1.0), Error);
}

TEST(StaticSolver, WatchdogStepsIsValidated) {
  SolidCase sc = csm1(0.01, 2.0, 1, LineSearch::backtracking);
  sc.statics.watchdog_steps = 0;
  try {
    solve_static(*sc.model, sc.loads, sc.statics);
    FAIL() << "watchdog_steps = 0 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("watchdog_steps"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace partita::fem
