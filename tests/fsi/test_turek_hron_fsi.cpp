// cases/turek_hron_fsi1 and fsi3, short and on the cases' coarsest grid (D/20): the coupling
// converges within an iteration bound, the flag moves the way the flow pushes it, and explicit
// coupling of FSI3 stops with the added-mass error after the stability probe warned. Accuracy
// against Turek & Hron is measured on the full runs (BENCHMARKS.md, "Turek-Hron FSI"); the
// bounds here are the coarse runs' measured values with a stated margin.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "integration/run_support.hpp"

using namespace partita::testing;

namespace {

// The last row of a CSV, as numbers.
std::vector<double> last_row(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::vector<double> v;
  std::stringstream ss(last);
  std::string cell;
  while (std::getline(ss, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
  return v;
}

}  // namespace

// FSI1 to t = 3 s (300 windows of 0.01 s). Measured at D/20 with the flag's peskin4 kernel
// (cases/turek_hron_fsi1/README.md): 3.37 iterations per window on average over these 3 s, at
// most 8; at t = 3 s u_y(A) = 8.06e-4 m (reference 8.209e-4 m, Turek & Hron level 7,
// shared/reference/turek_hron.toml), u_x(A) = 1.62e-5 m (reference 2.27e-5: u_x is 29 % low at
// D/20), drag 14.568 N/m (reference 14.294), lift 0.687 N/m (reference 0.7637). With roma3 they
// were 3.37 and 7, 7.83e-4, 1.60e-5, 14.48, 0.700.
TEST(TurekHronFsi, Fsi1CouplesWithinItsIterationBoundAndTheFlagBendsUpward) {
  const auto r = fsi("run", source("cases/turek_hron_fsi1"), {"run.end_time=3.0"}, "fsi1");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_LT(summary_number(r.dir, "mean_iterations"), 5.0);             // measured 3.37
  EXPECT_LE(summary_number(r.dir, "max_iterations_in_a_window"), 12.0);  // measured 8
  EXPECT_EQ(summary_number(r.dir, "windows_not_converged"), 0.0);
  const auto a = last_row(r.dir / "solid.points.csv");  // window, time, u_x(A), u_y(A)
  ASSERT_EQ(a.size(), 4u);
  EXPECT_NEAR(a[1], 3.0, 1e-9);
  EXPECT_GT(a[2], 0.0);                          // stretched by the drag
  EXPECT_NEAR(a[3], 8.208773e-4, 0.10 * 8.208773e-4);  // -1.8 % measured; 10 %: the coarse grid
  // fluid.forces.csv: window, time, cylinder fx fy, flag fx fy, total fx fy, ...: drag and lift
  // of cylinder + flag, the benchmark's.
  const auto f = last_row(r.dir / "fluid.forces.csv");
  ASSERT_GE(f.size(), 8u);
  EXPECT_NEAR(f[6], 14.29426, 0.05 * 14.29426);  // +1.9 % measured
  EXPECT_NEAR(f[7], 0.7637460, 0.15 * 0.7637460);  // -10.0 % measured at t = 3 s
  EXPECT_NEAR(f[6], f[2] + f[4], 1e-9 * std::abs(f[6]));
  // The mappings are in the summary: two consistent projections to the fluid, one to the solid.
  const std::string summary = slurp(r.dir / "summary.json");
  EXPECT_NE(summary.find("displacement: nearest-projection, consistent, 293 -> 152 points"),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("traction: nearest-projection, consistent, 152 -> 293 points"),
            std::string::npos)
      << summary;
}

// FSI1 with the flag as a sharp coupled body (cylinder and flag one `cylinder_flag` outline;
// docs/fluid_ns2d.md, "A sharp coupled body"), to t = 0.6 s past the inflow ramp, at about D/20
// (h = 0.41/83 m: the flag's edges off the grid lines). Measured (BENCHMARKS.md, "Turek-Hron
// FSI1 with a sharp coupled flag"): 5.9 iterations per window over 1 s (24 in window 1, the
// start-up), max |lift| 0.31 N/m from window 10 to 60 (the ramp's end at 0.5 s); drag at
// t = 0.6 s 16.59 N/m against the delta-function flag's 16.67 on the same grid (-0.5 %).
// About 60 s of wall time alone (150 s on the loaded machine).
TEST(TurekHronFsi, Fsi1WithASharpFlagCouplesAndItsLiftStaysSmall) {
  const auto r = fsi(
      "run", source("cases/turek_hron_fsi1"),
      {"run.end_time=0.6", "participants.fluid.settings.grid.spacing=0.0049397590361445783",
       "participants.fluid.settings.body=[{shape=\"cylinder_flag\",center=[0.2,0.2],radius=0.05,"
       "flag_length=0.35,flag_thickness=0.02,forcing=\"sharp\",coupling=\"velocity\"}]"},
      "fsi1sharp");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_LT(summary_number(r.dir, "mean_iterations"), 8.0);  // 6.3 measured over 0.6 s
  EXPECT_EQ(summary_number(r.dir, "windows_not_converged"), 0.0);
  const std::string summary = slurp(r.dir / "summary.json");
  EXPECT_NE(summary.find("displacement: nearest-projection, consistent, 293 -> 415 points"),
            std::string::npos)
      << summary;
  // fluid.forces.csv: window, time, body fx fy (the one outline), total fx fy, ...
  std::ifstream in(r.dir / "fluid.forces.csv");
  std::string line;
  std::getline(in, line);
  double worst_lift = 0.0;
  std::vector<double> v;
  while (std::getline(in, line)) {
    v.clear();
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
    ASSERT_GE(v.size(), 6u);
    EXPECT_EQ(v[2], v[4]);  // one body: the total is its force
    if (v[0] >= 10) worst_lift = std::max(worst_lift, std::abs(v[5]));
  }
  EXPECT_LT(worst_lift, 1.0);  // 0.31 measured; the delta flag at D/40 grew past 4 by t = 0.6 s
  EXPECT_NEAR(v[1], 0.6, 1e-9);
  EXPECT_NEAR(v[4], 16.67, 0.03 * 16.67);  // -0.5 % measured against the delta flag
  const auto a = last_row(r.dir / "solid.points.csv");
  ASSERT_EQ(a.size(), 4u);
  EXPECT_LT(a[3], 0.0);  // -1.27e-4 m measured at 0.6 s: the sharp flag first sinks
}

// FSI3 through the ramp's first 0.15 s (150 windows of 1e-3 s): IQN-ILS converges every window
// in about 4 iterations (measured 3.65 on average, 15 in window 1 while IQN-ILS has no columns
// yet, at most 8 after window 2); the starting flow's pressure pushes the tip upstream
// (u_x(A) < 0) before the drag stretches it.
TEST(TurekHronFsi, Fsi3StartsWithinItsIterationBound) {
  const auto r = fsi("run", source("cases/turek_hron_fsi3"), {"run.end_time=0.15"}, "fsi3");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_LT(summary_number(r.dir, "mean_iterations"), 6.0);             // measured 3.65
  EXPECT_LE(summary_number(r.dir, "max_iterations_in_a_window"), 20.0);  // measured 15
  const auto a = last_row(r.dir / "solid.points.csv");
  ASSERT_EQ(a.size(), 4u);
  EXPECT_LT(a[2], 0.0);
  EXPECT_TRUE(std::isfinite(a[3]));
}

// FSI3 with explicit coupling: rho_s = rho_f, the added-mass case. The stability probe warns
// before window 0 (measured amplification 1.19 per pass with the default 3 Arnoldi passes), and
// the run stops with the added-mass divergence error (measured: window 27, growth 1.48 per
// window) instead of running on until the solid inverts an element (window 52 before the watch).
TEST(TurekHronFsi, Fsi3ExplicitIsWarnedAboutAndStopsWithTheAddedMassError) {
  const auto r = fsi("run", source("cases/turek_hron_fsi3"),
                     {"coupling.scheme=\"serial-explicit\"", "coupling.max_iterations=1",
                      "run.end_time=0.1"},
                     "fsi3-explicit");
  EXPECT_EQ(r.code, 3) << r.output;  // a numerical failure of the coupling
  const auto warning = r.output.find("WARNING: stability probe");
  ASSERT_NE(warning, std::string::npos) << r.output;
  EXPECT_NE(r.output.find("is unstable for this case (added-mass effect)"), std::string::npos)
      << r.output;
  const auto error = r.output.find("explicit coupling diverged in window");
  ASSERT_NE(error, std::string::npos) << r.output;
  EXPECT_LT(warning, error);
  EXPECT_NE(r.output.find("added-mass instability of serial-explicit coupling"), std::string::npos)
      << r.output;
  EXPECT_GT(summary_number(r.dir, "probe_amplification"), 1.0);
  EXPECT_LT(summary_number(r.dir, "windows"), 60.0);  // stopped, not run to the solid's failure
}

// --set reaches an element of an array of tables by its index (the density-ratio sweep sets
// participants.solid.settings.materials.0.density); a missing index or element says so.
TEST(TurekHronFsi, SetNamesAnArrayOfTablesElementByItsIndex) {
  const auto ok = fsi("check", source("cases/turek_hron_fsi3"),
                      {"participants.solid.settings.materials.0.density=500.0"}, "set-index");
  EXPECT_EQ(ok.code, 0) << ok.output;
  const auto far = fsi("check", source("cases/turek_hron_fsi3"),
                       {"participants.solid.settings.materials.3.density=500.0"}, "set-far");
  EXPECT_EQ(far.code, 2) << far.output;
  EXPECT_NE(far.output.find("has 1 elements (indices 0 to 0), and its element 3 is not there"),
            std::string::npos)
      << far.output;
  const auto bare = fsi("check", source("cases/turek_hron_fsi3"),
                        {"participants.solid.settings.materials.density=500.0"}, "set-bare");
  EXPECT_EQ(bare.code, 2) << bare.output;
  EXPECT_NE(bare.output.find("is an array (1 elements): name an element by its index from 0"),
            std::string::npos)
      << bare.output;
}
