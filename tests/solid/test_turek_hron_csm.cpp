// Verification: Turek & Hron CSM1 and CSM2 (static flag under gravity), the case files in
// cases/turek_hron_csm{1,2}/ run at a CI-size mesh. Reference (level 5+1) in
// ../shared/reference/turek_hron.toml. The bounds come from the convergence table in
// BENCHMARKS.md (docs/solid_fem.md): at the CI mesh the error is the discretization error
// measured there, plus a margin; the full-size case files meet the 0.5 %.
#include <gtest/gtest.h>

#include <chrono>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/fem/case_setup.hpp"

namespace partita::fem {
namespace {

// CI mesh: quad9, h = 0.005 m (71 x 4 elements, 2556 DOFs, ~1 s). Convergence table
// (docs/solid_fem.md, BENCHMARKS.md), relative error of point A against the reference:
//   h = 0.005 m:   CSM1 ux -0.15 %, uy -0.086 %;  CSM2 ux -0.16 %, uy -0.090 %
//   h = 0.00125 m: CSM1 ux -0.015 %, uy -0.008 %; CSM2 ux -0.016 %, uy -0.009 %
// Bounds: about twice the CI-mesh error, so a regression of the element or the solver shows,
// while staying inside the 0.5 %.
constexpr double kCiSize = 0.005;
constexpr double kCsm1Ux = 0.003, kCsm1Uy = 0.002, kCsm2Ux = 0.003, kCsm2Uy = 0.002;

struct Displacement {
  double ux, uy;
};

Displacement tip(const std::string& test_case, double size) {
  test::scratch_dir("turek_hron_" + test_case);
  const auto file = std::filesystem::path(PARTITA_SOURCE_DIR) / "cases" /
                    ("turek_hron_" + test_case) / "case.toml";
  SolidCase sc = setup_solid_case(Config::load(file).table("solid"),
                                  {.size = size, .order = {}, .time_step = {}, .end_time = {}});
  const StaticResult r = solve_static(*sc.model, sc.loads, sc.statics);
  const std::size_t a = sc.probes.at(0).node;
  return {r.u(static_cast<Eigen::Index>(2 * a)), r.u(static_cast<Eigen::Index>(2 * a + 1))};
}

TEST(TurekHronCSM, CSM1TipDisplacement) {
  const Displacement d = tip("csm1", kCiSize);
  // The discrete solution approaches the reference from below (|u| too small) on this mesh.
  EXPECT_NEAR(d.ux / -7.18767e-3, 1.0, kCsm1Ux) << d.ux;
  EXPECT_NEAR(d.uy / -66.1023e-3, 1.0, kCsm1Uy) << d.uy;
}

// CSM3 at CI size: h = 0.01 m (72 elements), dt = 0.01 s, 10 s (1000 steps, ~5-12 s wall).
// Table (docs/solid_fem.md), error of this run against the reference: uy mean +0.93 %,
// amplitude -0.29 %, ux mean +1.45 %, amplitude +1.51 %, frequency (last period) +0.29 %,
// (mean over all periods) -0.59 %; the case file (h = 0.005, dt = 0.005) is within 0.3 % and
// 0.74 %. Bounds: 3 % for means and amplitudes, 1.5 % for the frequencies.
TEST(TurekHronCSM, CSM3PeriodicResponse) {
  test::scratch_dir("turek_hron_csm3");
  const auto file =
      std::filesystem::path(PARTITA_SOURCE_DIR) / "cases" / "turek_hron_csm3" / "case.toml";
  SolidCase sc = setup_solid_case(Config::load(file).table("solid"),
                                  {.size = 0.01, .order = {}, .time_step = 0.01, .end_time = 10.0});
  GeneralizedAlpha ga(*sc.model, sc.loads.force, sc.dynamics);
  const Eigen::VectorXd zero =
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc.model->num_dofs()));
  ga.start(zero, zero);
  const auto a = static_cast<Eigen::Index>(sc.probes.at(0).node);
  std::vector<double> t{0.0}, ux{0.0}, uy{0.0};
  while (ga.time() < 10.0 - 1e-9) {
    ga.step();
    t.push_back(ga.time());
    ux.push_back(ga.u()(2 * a));
    uy.push_back(ga.u()(2 * a + 1));
  }
  const PeriodicStats y = periodic_stats(t, uy), x = periodic_stats(t, ux, y.last_period);
  EXPECT_NEAR(y.mean / -63.607e-3, 1.0, 0.03) << y.mean;
  EXPECT_NEAR(y.amplitude / 65.160e-3, 1.0, 0.03) << y.amplitude;
  EXPECT_NEAR(x.mean / -14.305e-3, 1.0, 0.03) << x.mean;
  EXPECT_NEAR(x.amplitude / 14.305e-3, 1.0, 0.03) << x.amplitude;
  EXPECT_NEAR(y.frequency / 1.0995, 1.0, 0.015) << y.frequency;
  EXPECT_NEAR(y.mean_frequency / 1.0995, 1.0, 0.015) << y.mean_frequency;
  EXPECT_GE(y.periods, 9);
  EXPECT_EQ(ga.symbolic_analyses(), 1);
}

TEST(TurekHronCSM, CSM2TipDisplacement) {
  const Displacement d = tip("csm2", kCiSize);
  EXPECT_NEAR(d.ux / -0.469000e-3, 1.0, kCsm2Ux) << d.ux;
  EXPECT_NEAR(d.uy / -16.9739e-3, 1.0, kCsm2Uy) << d.uy;
}

}  // namespace
}  // namespace partita::fem
