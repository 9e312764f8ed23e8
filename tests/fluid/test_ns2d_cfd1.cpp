// Verification: cases/turek_hron_cfd1 and cfd2 at the CI grid, run as real processes the way a
// user runs them.
// The delta-function variant (case_diffuse.toml) at 250 x 41 cells, h = D/10: the expected
// values are the first rows of the grid-convergence tables in the cases' READMEs (steady
// values, measured), not the reference:
// at h = D/10 the diffuse immersed boundary is still 9.5 % high in CFD1 drag (CFD2, whose points
// are retracted by 0.3 h, is 1.2 % low).
// The runs stop early (CFD1 t = 8 s, CFD2 t = 4 s), where drag is within 0.01 % and lift within
// 0.3 % of the steady values. Bounds: 1 % (drag) and 3 % (lift), for platform and round-off
// differences; a regression in the numerics moves the forces far more than that.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <fstream>
#include <sstream>
#include <filesystem>
#include <string>
#include <vector>

#include "partita/common/config.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/common/version.hpp"

namespace {

partita::Config run_case(const std::string& name, const std::string& end,
                         const std::string& grid = "--cells 250x41",
                         const std::string& file = "case.toml") {
  const std::string stem = std::filesystem::path(file).stem().string();
  const std::filesystem::path out =
      std::filesystem::path(PARTITA_BINARY_DIR) / "test-output" /
      (name + (stem == "case" ? "" : "_" + stem) + "_" + grid.substr(2, 5));
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  // HOME: gmsh, which meshes a .geo body, writes there.
  const std::string cmd = "HOME=" + out.string() + " " + std::string(PARTITA_BINARY_DIR) +
                          "/bin/partita-fluid2d " + PARTITA_SOURCE_DIR + "/cases/" + name + "/" +
                          file + " " + grid + " --end " + end + " --quiet --output " + out.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return partita::Config::load(out / "summary.toml");
}

// Columns time, drag and lift of a run's forces.csv.
struct Forces {
  std::vector<double> t, drag, lift;
};
Forces read_forces(const std::filesystem::path& file) {
  Forces f;
  std::ifstream csv(file);
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::stringstream row(line);
    std::string cell;
    double v[4];
    for (double& x : v) {
      std::getline(row, cell, ',');
      x = std::stod(cell);
    }
    f.t.push_back(v[0]);
    f.drag.push_back(v[2]);
    f.lift.push_back(v[3]);
  }
  return f;
}

}  // namespace

TEST(Ns2dVerification, TurekHronCfd1CoarseGrid) {
  const auto s = run_case("turek_hron_cfd1", "8", "--cells 250x41", "case_diffuse.toml");
  const double drag = s.number("drag");
  const double lift = s.number("lift");
  std::printf("CFD1 at 250 x 41: drag %.5f N/m, lift %.5f N/m, %.1f s cpu\n", drag, lift,
              s.number("cpu_seconds"));
  EXPECT_NEAR(drag, 15.648, 0.01 * 15.648);
  EXPECT_NEAR(lift, 2.192, 0.03 * 2.192);
  // The slip is solved exactly on the predictor; at a steady state it vanishes at the points.
  EXPECT_LT(s.number("slip"), 1e-5);  // m/s, against a peak inflow of 0.3 m/s
}

TEST(Ns2dVerification, TurekHronCfd2CoarseGrid) {
  const auto s = run_case("turek_hron_cfd2", "4", "--cells 250x41", "case_diffuse.toml");
  const double drag = s.number("drag");
  const double lift = s.number("lift");
  std::printf("CFD2 at 250 x 41: drag %.4f N/m, lift %.4f N/m, %.1f s cpu\n", drag, lift,
              s.number("cpu_seconds"));
  // The case retracts the points by 0.3 h (its README): steady at 250 x 41, t = 7.44 s,
  // drag 135.032, lift 28.153 N/m (BENCHMARKS.md); at t = 4 s within 0.004 % and 0.07 %.
  EXPECT_NEAR(drag, 135.03, 0.01 * 135.03);
  EXPECT_NEAR(lift, 28.15, 0.03 * 28.15);
}

TEST(Ns2dVerification, TurekHronCfd1StretchedCoarseGrid) {
  // The case's own stretched grid at h = 10 mm = D/10 (162 x 37 cells instead of 250 x 41).
  // Expected: the h = 10 mm row of the stretched CFD1 table in BENCHMARKS.md (steady values,
  // t = 26.2 s): drag 15.624, lift 2.1896 N/m; at t = 8 s the run is within 0.001 % (drag) and
  // 0.23 % (lift) of them. Bounds as above, 1 % and 3 %. The uniform grid at the same h gives
  // 15.648 and 2.192: stretching the far field moves the forces by 0.15 %.
  const auto s = run_case("turek_hron_cfd1", "8", "--spacing 0.01", "case_diffuse.toml");
  const double drag = s.number("drag");
  const double lift = s.number("lift");
  std::printf("CFD1 stretched, h = 10 mm: drag %.5f N/m, lift %.5f N/m, %.1f s cpu\n", drag, lift,
              s.number("cpu_seconds"));
  EXPECT_TRUE(s.boolean("stretched"));
  const auto cells = s.numbers("cells");
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0] * cells[1], 162.0 * 37.0);
  EXPECT_NEAR(drag, 15.624, 0.01 * 15.624);
  EXPECT_NEAR(lift, 2.1896, 0.03 * 2.1896);
  EXPECT_LT(s.number("slip"), 1e-5);
}

TEST(Ns2dVerification, TurekHronCfd1GmshBodyMatchesTheAnalyticBody) {
  // cases/turek_hron_cfd1/case_gmsh.toml: the body drawn by gmsh (body.geo, curve group,
  // mesh_size 1 mm) instead of `shape = "cylinder_flag"`, on the stretched grid at h = 10 mm
  // to t = 8 s as above. The two outlines agree to the chord sagitta (1 mm)^2 / (8 r) = 2.5 um
  // = 2.5e-4 h; the resampled Lagrangian points do not coincide, since each outline's loop
  // starts elsewhere (the analytic one at the flag root, gmsh's at some mesh node), so the
  // points sit up to ds/2 = h/2 apart along the surface. Measured on this machine: drag
  // 15.62407 vs 15.62432 N/m (-0.0016 %), lift 2.18447 vs 2.18454 N/m (-0.0033 %). Bounds
  // 0.02 % and 0.05 %, ten times that: the body's sampling, not the mesh reader, sets them.
  const auto a = run_case("turek_hron_cfd1", "8", "--spacing 0.01", "case_diffuse.toml");
  const auto g = run_case("turek_hron_cfd1", "8", "--spacing 0.01", "case_gmsh.toml");
  const double da = a.number("drag"), la = a.number("lift");
  const double dg = g.number("drag"), lg = g.number("lift");
  std::printf(
      "CFD1 stretched h = 10 mm, t = 8 s: analytic body drag %.5f lift %.5f; gmsh body "
      "drag %.5f lift %.5f N/m (%+.3g %%, %+.3g %%)\n",
      da, la, dg, lg, 100.0 * (dg / da - 1.0), 100.0 * (lg / la - 1.0));
  EXPECT_NEAR(dg, da, 2e-4 * da);
  EXPECT_NEAR(lg, la, 5e-4 * la);
  EXPECT_LT(g.number("slip"), 1e-5);
}

// The shipped cases (case.toml: sharp-interface body, grid uniform in y) at D/20 (h = 5 mm,
// 237 x 82 cells), where both already meet the targets against the reference
// (shared/reference/turek_hron.toml; drag within 1 %, lift within 5 %). Measured on this
// machine with the quadratic reconstruction of earlier runs (BENCHMARKS.md, "Sharp bodies:
// quadratic reconstruction"): CFD1 at t = 8 s drag 14.33538 (+0.30 %), lift 1.11850 N/m
// (-0.05 %; steady at t = 9.91 s: 14.33537, 1.11896); CFD2 at t = 4 s drag 136.2358 (-0.34 %),
// lift 10.3385 N/m (-1.86 %; steady at t = 5.61 s: 136.2337, 10.3341). (The linear
// reconstruction, `interpolation = "linear"`, gives the earlier 14.40108, 1.12195, 136.9593,
// 10.1642.) Regression bounds 0.2 % (drag) and 1 % (lift): platform round-off moves them by
// far less, a change in the numerics by more.
TEST(Ns2dVerification, TurekHronCfd1SharpD20MeetsTheTargets) {
  const auto s = run_case("turek_hron_cfd1", "8", "--spacing 0.005");
  const double drag = s.number("drag"), lift = s.number("lift");
  std::printf("CFD1 sharp, h = 5 mm: drag %.5f N/m, lift %.5f N/m, %.1f s cpu\n", drag, lift,
              s.number("cpu_seconds"));
  EXPECT_NEAR(drag, 14.33538, 0.002 * 14.33538);
  EXPECT_NEAR(lift, 1.11850, 0.01 * 1.11850);
  EXPECT_NEAR(drag, 14.2929, 0.01 * 14.2929);   // reference, issue target 1 %
  EXPECT_NEAR(lift, 1.11905, 0.05 * 1.11905);   // reference, issue target 5 %
  EXPECT_LT(s.number("slip"), 1e-6);  // m/s at the steady state, peak inflow 0.3 m/s
  // Every cell outside the body keeps a face the projection corrects (a released face where
  // all four would be forced: 2 at the flag's root here, 8-12 more on the cylinder from D/40).
  EXPECT_EQ(s.number("decoupled_fluid_cells"), 0.0);
  EXPECT_GT(s.number("released_faces"), 0.0);
}

TEST(Ns2dVerification, TurekHronCfd2SharpD20MeetsTheTargets) {
  const auto s = run_case("turek_hron_cfd2", "4", "--spacing 0.005");
  const double drag = s.number("drag"), lift = s.number("lift");
  std::printf("CFD2 sharp, h = 5 mm: drag %.4f N/m, lift %.4f N/m, %.1f s cpu\n", drag, lift,
              s.number("cpu_seconds"));
  EXPECT_NEAR(drag, 136.2358, 0.002 * 136.2358);
  EXPECT_NEAR(lift, 10.3385, 0.01 * 10.3385);
  EXPECT_NEAR(drag, 136.700, 0.01 * 136.700);    // reference, issue target 1 %
  EXPECT_NEAR(lift, 10.5343, 0.05 * 10.5343);    // reference, issue target 5 %
}

// cases/schaefer_turek_2d1: the cylinder alone (Schaefer & Turek 1996, 2D-1, Re 20, rho = 1)
// at D/20 to its steady state (t = 7.59 s, about 10-14 s of CPU), against the FeatFlow
// reference c_D = 5.57953523384, c_L = 0.010618948146 (the case's [reference], F = 0.002 c N/m).
// Measured on this machine with the quadratic reconstruction (BENCHMARKS.md, "Sharp bodies:
// quadratic reconstruction"): drag 0.011158076 N/m (c_D 5.579038, -0.009 %; D/40:
// +0.079 %), lift 2.29237e-5 N/m (+7.9 %; D/40 +0.066 %). The linear reconstruction gave
// 0.01118792 (+0.26 %) and 2.8349e-5 (+33 %; D/40 +6.7 %).
// Bounds: the measured values to 0.2 % (drag) and 1 % (lift; the steady test measures the
// lift's change against the drag, so the lift still moves: with the linear reconstruction, run
// on to t = 10.7 s it changed by -0.11 %); the drag within 0.3 % of the reference (the
// placement of the body on the grid alone scatters the D/20 drag by 0.47 %, max - min over 16
// placements, about +-0.24 % about its mean: the bound is that scatter and a margin,
// so it holds for any placement of a body of the right size and fails for an effective size
// 0.3 % off); and the lift within 10 % of the reference (+7.9 % and a margin; the linear
// reconstruction's +33 % fails it). The drag moves 1.07 times the relative radius (D/40): the test pins the body's
// effective size to about 0.3 %.
TEST(Ns2dVerification, SchaeferTurek2D1SharpD20) {
  const auto s = run_case("schaefer_turek_2d1", "30", "--spacing 0.005");
  const double drag = s.number("drag"), lift = s.number("lift");
  std::printf("2D-1 sharp, h = 5 mm: drag %.8g N/m (c_D %.6f), lift %.5g N/m, t = %.3f s, "
              "%.1f s cpu\n", drag, drag / 0.002, lift, s.number("time"), s.number("cpu_seconds"));
  EXPECT_TRUE(s.boolean("steady"));
  EXPECT_NEAR(drag, 0.011158076, 0.002 * 0.011158076);
  EXPECT_NEAR(lift, 2.292369e-05, 0.01 * 2.292369e-05);
  EXPECT_NEAR(drag, 0.011159070468, 0.003 * 0.011159070468);  // FeatFlow reference
  EXPECT_NEAR(lift, 2.1237896292e-05, 0.10 * 2.1237896292e-05);  // FeatFlow reference
  EXPECT_LT(s.number("slip"), 1e-7);  // m/s at the steady state (measured 1.3e-8), peak inflow 0.3 m/s
  EXPECT_EQ(s.number("decoupled_fluid_cells"), 0.0);
}

// CFD3's coarse row (BENCHMARKS.md, "CFD3: grid convergence with the sharp body"): at D/20
// the kicked wake does not shed. The kick at t = 1 s moves the lift (linear reconstruction: up to 73.8 N/m
// at t = 1.0-1.25 s) and it decays (2.8-16.9 N/m at 1.5-1.75 s, toward the steady -4.1 N/m of
// t = 6 s), where D/40 sheds at +-356 N/m (+-261 with the linear reconstruction). Bounds: the drag 418.50 N/m at
// t = 1.6 s (the earlier quadratic reconstruction; the linear one, gave 427.38,
// and 427.95 in the earlier version) to 0.1 %, the kick's response above 40 N/m (measured 72.2),
// and a lift span over the last 0.2 s below 40 N/m (measured 15.7). About 30-50 s of CPU: the
// one CFD3 grid CI can afford.
TEST(Ns2dVerification, TurekHronCfd3SharpD20IsTheStableCoarseRow) {
  const auto s = run_case("turek_hron_cfd3", "1.6", "--spacing 0.005");
  ASSERT_TRUE(s.has("drag"));
  const std::string grid = "--spacing 0.005";
  const auto out = std::filesystem::path(PARTITA_BINARY_DIR) / "test-output" /
                   ("turek_hron_cfd3_" + grid.substr(2, 5));  // run_case's folder
  ASSERT_TRUE(std::filesystem::exists(out / "forces.csv")) << out;
  const Forces f = read_forces(out / "forces.csv");
  double kick = 0.0, lo = 1e300, hi = -1e300;
  for (std::size_t k = 0; k < f.t.size(); ++k) {
    const double t = f.t[k], lift = f.lift[k];
    if (t >= 1.0 && t < 1.25) kick = std::max(kick, lift);
    if (t >= 1.4) {
      lo = std::min(lo, lift);
      hi = std::max(hi, lift);
    }
  }
  std::printf("CFD3 sharp, h = 5 mm: drag %.4f N/m, kick response %.1f N/m, lift span %.2f N/m "
              "over t >= 1.4 s, %.1f s cpu\n",
              s.number("drag"), kick, hi - lo, s.number("cpu_seconds"));
  EXPECT_NEAR(s.number("drag"), 418.50, 0.001 * 418.50);
  EXPECT_GT(kick, 40.0);
  EXPECT_LT(hi - lo, 40.0);
}

// The shedding itself at CFD3's coarsest shedding grid, D/40 (the D/20 row above is steady):
// from a saturated D/40 state saved just before an upward lift crossing (tests/fluid/data/
// README.md says how it was made) for one whole period. Expected: the D/40 row of the CFD3
// table in BENCHMARKS.md ("Sharp bodies: quadratic reconstruction": lift amplitude
// 356.02 N/m, frequency 4.4205 Hz, drag mean 436.44 N/m over the last period of the run to
// t = 12.5 s; stats.py; its last ten periods equal to 0.01 % in amplitude and 0.002 % in
// frequency). Measured here: 356.04, 4.4205, 436.437 (the float32 state moves them by less than
// 0.01 %). Bounds 0.5 % (amplitude), 0.05 % (frequency), 0.1 % (drag mean), and tight enough to
// see a small change of the numerics (the quadratic reconstruction moved the row by +36 %,
// -0.16 % and +1.96 % from the linear one's 260.9 N/m, 4.4274 Hz and 428.05 N/m; the cut-face
// continuity of earlier runs by -4.9 %, -0.04 % and -0.14 %; D/40 to D/60 moves the amplitude by
// tens of percent). 45-65 s of CPU.
TEST(Ns2dVerification, TurekHronCfd3SharpD40ShedsAsItsTableRow) {
  const auto out = std::filesystem::path(PARTITA_BINARY_DIR) / "test-output" / "cfd3_d40_period";
  std::filesystem::remove_all(out);
  const std::string cmd = std::string(PARTITA_BINARY_DIR) + "/bin/partita-fluid2d " +
                          PARTITA_SOURCE_DIR + "/cases/turek_hron_cfd3/case.toml --initial " +
                          PARTITA_SOURCE_DIR + "/tests/fluid/data/cfd3_d40_t12.56.h5 " +
                          "--end 12.82 --quiet --output " + out.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto [t, drag, lift] = read_forces(out / "forces.csv");
  ASSERT_GT(t.size(), 100u);
  const auto [lo, hi] = std::minmax_element(lift.begin(), lift.end());
  const double mid = 0.5 * (*lo + *hi);
  std::vector<double> up;  // upward crossings of the mid-value, linearly interpolated
  for (std::size_t k = 0; k + 1 < t.size(); ++k)
    if (lift[k] < mid && lift[k + 1] >= mid)
      up.push_back(t[k] + (mid - lift[k]) * (t[k + 1] - t[k]) / (lift[k + 1] - lift[k]));
  ASSERT_GE(up.size(), 2u) << "no whole lift period between t = " << t.front() << " and "
                           << t.back() << " s: the wake does not shed";
  double lmin = 1e300, lmax = -1e300, dmin = 1e300, dmax = -1e300;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < up[0] || t[k] >= up[1]) continue;
    lmin = std::min(lmin, lift[k]);
    lmax = std::max(lmax, lift[k]);
    dmin = std::min(dmin, drag[k]);
    dmax = std::max(dmax, drag[k]);
  }
  const double frequency = 1.0 / (up[1] - up[0]);
  const double amplitude = 0.5 * (lmax - lmin);
  const double drag_mean = 0.5 * (dmax + dmin);
  std::printf("CFD3 sharp, D/40, one period from t = %.4f s: lift amplitude %.2f N/m, frequency "
              "%.4f Hz, drag mean %.3f N/m\n", up[0], amplitude, frequency, drag_mean);
  EXPECT_NEAR(amplitude, 356.02, 0.005 * 356.02);
  EXPECT_NEAR(frequency, 4.4205, 0.0005 * 4.4205);
  EXPECT_NEAR(drag_mean, 436.44, 0.001 * 436.44);
}

// --initial: a run continued from its last snapshot goes on from the snapshot's time to the
// forces of the uninterrupted run; the driver refuses to write over the run it continues, and
// an end before the snapshot.
TEST(Ns2dVerification, RunContinuesFromASnapshotAndNeverOverwritesIt) {
  const auto a = run_case("turek_hron_cfd1", "0.8", "--cells 125x21", "case_diffuse.toml");
  const auto base = std::filesystem::path(PARTITA_BINARY_DIR) / "test-output";
  const auto first = base / "turek_hron_cfd1_case_diffuse_cells";
  char name[32];
  std::snprintf(name, sizeof name, "fields_%06ld.h5", static_cast<long>(a.number("steps")));
  const auto snap = first / name;
  ASSERT_TRUE(std::filesystem::exists(snap)) << snap;
  auto read = [](const std::filesystem::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  const std::string forces_before = read(first / "forces.csv");
  const std::string prog = std::string(PARTITA_BINARY_DIR) + "/bin/partita-fluid2d " +
                           PARTITA_SOURCE_DIR + "/cases/turek_hron_cfd1/case_diffuse.toml " +
                           "--cells 125x21 --quiet --end 1.5 ";
  const auto whole = base / "turek_hron_cfd1_whole";
  const auto second = base / "turek_hron_cfd1_continued";
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(second);
  ASSERT_EQ(std::system((prog + "--output " + whole.string()).c_str()), 0);
  ASSERT_EQ(std::system((prog + "--initial " + snap.string() + " --output " + second.string()).c_str()), 0);
  const auto c = partita::Config::load(whole / "summary.toml");
  const auto b = partita::Config::load(second / "summary.toml");
  EXPECT_LT(b.number("steps"), c.number("steps") - a.number("steps") + 2);  // it went on from 0.8 s
  // The summary names the build it came from (the program and this test link the same one).
  EXPECT_EQ(c.string("partita_version"), partita::version());
  EXPECT_EQ(c.string("partita_revision"), partita::revision());
  // Both end at 1.5 s (the last steps share what remains, dt about 0.02 s); the flow still
  // accelerates from the start there (drag about 1.5 % of its value per 0.1 s), and the restart
  // changes only one AB2 step and the step sequence: measured 0.09 % apart (18.3907 and
  // 18.4066 N/m; 0.06 % when the runs ended at the first step past 1.5 s); bound 0.5 %.
  EXPECT_NEAR(b.number("time"), c.number("time"), 0.03);
  EXPECT_NEAR(b.number("drag"), c.number("drag"), 0.005 * c.number("drag"));
  // Over the snapshot's own folder, or ending before it: errors, and nothing written there.
  const std::string from = prog + "--initial " + snap.string();
  EXPECT_NE(std::system((from + " --output " + first.string() + " 2>/dev/null").c_str()), 0);
  EXPECT_NE(std::system((from + " --end 0.5 --output " + (base / "tmp_end").string() +
                         " 2>/dev/null").c_str()), 0);
  EXPECT_EQ(read(first / "forces.csv"), forces_before);
  EXPECT_TRUE(std::filesystem::exists(snap));
}

// SIGTERM ends a run cleanly: the step in progress finishes, summary.toml says `stopped`, the
// last snapshot is written (the run continues from it with --initial), exit status 128 + SIGTERM
// (143, the shared table of partita/common/exit_status.hpp; it was 3, a numerical failure's).
TEST(Ns2dVerification, SigtermStopsWithTheStateWrittenAndStatus143) {
  const auto out = std::filesystem::path(PARTITA_BINARY_DIR) / "test-output" / "ns2d_sigterm";
  std::filesystem::remove_all(out);
  const std::string prog = std::string(PARTITA_BINARY_DIR) + "/bin/partita-fluid2d " +
                           PARTITA_SOURCE_DIR + "/cases/turek_hron_cfd1/case.toml --end 30 " +
                           "--output " + out.string() + " > " + out.string() + ".log 2> " +
                           out.string() + ".err";
  // The D/20 run to steady takes about 14 s of CPU. It is stopped once it has taken a step (the
  // progress line of step 1 is flushed), not after a fixed time: under load the set-up alone
  // took longer than the 2 s this test once slept. The wait gives up after 120 s, or at once if
  // the program has ended.
  const std::string log = out.string() + ".log";
  std::filesystem::remove(log);  // a stale one from an earlier run would end the wait at once
  const std::string cmd = "sh -c '" + prog + " & p=$!; i=0; while [ ! -s " + log +
                          " ] && [ $i -lt 1200 ] && kill -0 $p 2>/dev/null; do sleep 0.1; " +
                          "i=$((i+1)); done; kill -TERM $p; wait $p; exit $?'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << cmd;
  EXPECT_EQ(WEXITSTATUS(status), partita::exit_status::kSignalBase + SIGTERM) << cmd;
  const auto s = partita::Config::load(out / "summary.toml");
  EXPECT_TRUE(s.boolean("stopped"));
  EXPECT_GT(s.number("time"), 0.0);
  EXPECT_LT(s.number("time"), 30.0);
  char name[32];
  std::snprintf(name, sizeof name, "fields_%06ld.h5", static_cast<long>(s.number("steps")));
  EXPECT_TRUE(std::filesystem::exists(out / name)) << name;
  std::ifstream err(out.string() + ".err");
  std::stringstream text;
  text << err.rdbuf();
  EXPECT_NE(text.str().find("--initial " + (out / name).string()), std::string::npos) << text.str();
}
