// partita-fluid2d as a participant (fluid/ns2d/include/partita/ns2d/participant.hpp).
//
// Real `fsi run` processes with rigid_body.py as the partner (case_cylinder.toml: a cylinder of
// R = 0.1 m in a closed 1.6 m box; case_force.toml: a point cloud in a periodic box):
//  - a prescribed rigid motion gives the forces of the same motion driven in process through the
//    Solver (independent code: Solver + DirectForcing, not CoupledFluid);
//  - the spring-mounted cylinder's frequency against sqrt(k / (m + m_a)) with the confined,
//    viscous added mass (4 %), closer on the finer of two grids;
//  - the added-mass instability: explicit coupling diverges below the derived mass ratio with the
//    derived amplification, is stable above it, and IQN-ILS / Aitken converge at the unstable ratio;
//  - restart after SIGKILL repeats the uninterrupted history bit for bit;
//  - force mode: the fluid's momentum grows by the impulse;
//  - (IFEM and semi-implicit IFEM with partita-solid: test_fluid_participant_ifem.cpp);
//  - errors: a conflicting time key, a wrong component count, a NaN from the partner, an unknown
//    `coupling`.
// In process (CoupledFluid): a window iterated again is bit for bit the first pass, the returned
// velocity is J u and the points move as partita-solid's fem::ImmersedSolid moves its nodes, inertia shares are exact for affine
// velocities, restart blobs of another window or grid are refused.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <algorithm>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <thread>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/participant.hpp"
#include "partita/ns2d/case.hpp"
#include "partita/ns2d/participant.hpp"
#include "fluid_participant_support.hpp"

namespace partita::ns2d {
namespace {
using namespace fluid_participant_test;


// ---------------------------------------------------------------------------------------------
// 1. A prescribed motion through fsi equals the same motion driven in process.

TEST(FluidParticipant, PrescribedMotionMatchesInProcessSolver) {
  constexpr int kWindows = 20;
  constexpr double kW = 0.01;
  const double ax = 0.01, ay = 0.005, f = 2.0;
  const auto r = fsi("run", kCase,
                     {"run.end_time=0.2", "participants.fluid.settings.grid.cells=[64,64]",
                      "participants.fluid.settings.participant.substeps=2"},
                     "fluidpart-prescribed");
  ASSERT_EQ(r.code, 0) << r.output;
  const Eigen::MatrixXd F = interface_field(r.dir, "force");
  ASSERT_EQ(F.rows(), kWindows);

  // In process: Solver + DirectForcing, the points re-placed at every substep at the linearly
  // interpolated displacement with the interpolated velocity as target; the per-point force
  // -rho F_k dV_k + rho (A/n) dU/dt (a circle's points are evenly spaced: each carries A/n).
  CaseSpec spec = read_case(
      fluid_settings(kCase, ""), true);
  spec.nx = spec.ny = 64;
  auto s = make_solver(spec);
  const LagrangianPoints ref = s->bodies()[0]->points();
  const std::size_t n = ref.size();
  ASSERT_EQ(static_cast<Eigen::Index>(2 * n), F.cols());
  const double area = kPi * kR * kR;
  double u0[2] = {0, 0}, d0[2] = {0, 0};
  Eigen::MatrixXd G(kWindows, 2 * n);
  const double om = 2.0 * kPi * f;
  for (int w = 0; w < kWindows; ++w) {
    const double t1 = w * kW + kW;
    const double d1[2] = {ax * (1 - std::cos(om * t1)), ay * (1 - std::cos(om * t1))};
    const double u1[2] = {ax * om * std::sin(om * t1), ay * om * std::sin(om * t1)};
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(2 * n);
    double up[2] = {u0[0], u0[1]};
    for (int j = 1; j <= 2; ++j) {
      const double a = j / 2.0, dt = kW / 2;
      double uj[2], dj[2];
      for (int c = 0; c < 2; ++c) {
        uj[c] = j == 2 ? u1[c] : u0[c] + a * (u1[c] - u0[c]);
        dj[c] = j == 2 ? d1[c] : d0[c] + a * (d1[c] - d0[c]);
      }
      LagrangianPoints p = ref;
      for (std::size_t k = 0; k < n; ++k) {
        p.x[k] += dj[0];
        p.y[k] += dj[1];
      }
      s->bodies()[0] = std::make_unique<DirectForcing>(s->layout(), p, DeltaKernel::roma3, 3, area);
      s->bodies()[0]->set_target_velocity(Eigen::VectorXd::Constant(n, uj[0]),
                                          Eigen::VectorXd::Constant(n, uj[1]));
      s->step(dt);
      const auto& b = *s->bodies()[0];
      for (std::size_t k = 0; k < n; ++k) {
        sum[2 * k] += kRho * (-b.force_x()[k] * ref.dv[k] + area / n * (uj[0] - up[0]) / dt);
        sum[2 * k + 1] += kRho * (-b.force_y()[k] * ref.dv[k] + area / n * (uj[1] - up[1]) / dt);
      }
      up[0] = uj[0];
      up[1] = uj[1];
    }
    G.row(w) = sum.transpose() / 2.0;
    for (int c = 0; c < 2; ++c) {
      u0[c] = u1[c];
      d0[c] = d1[c];
    }
  }
  const double scale = G.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-4);  // a real force: rho pi R^2 a ~ 0.05 N/m in total, ~1e-3 per point
  const double err = (F - G).cwiseAbs().maxCoeff() / scale;
  std::cout << "prescribed motion, fsi vs in process: max |F - F_ref| / max |F_ref| = " << err
            << "\n";
  // The same operations on the same doubles except the motion's cos/sin (Python's math vs
  // std::, both libm) and the summation order of A/n against inertia_shares (relative 1e-16):
  // 1e-12 leaves room for such ulp differences amplified by 1/dt in the forcing (measured 5e-16).
  EXPECT_LT(err, 1e-12);
  // And the total force is the added-mass reaction, F_x = -C m_a0 a in the last window (mid-window
  // t = 0.195 s, omega t = 2.45: a = a_x omega^2 cos = -0.77 a_x omega^2, v = a_x omega sin > 0).
  // Estimate of C, as for the spring (docs/fluid_ns2d.md, "Verification of the coupled modes"):
  // the confined potential value 1.03, Stokes' (1851) in-phase part 2 delta/R = 0.25 at
  // omega = 4 pi (delta = sqrt(2 nu/omega) = 0.0126 m), and his out-of-phase (damping) part
  // (2 delta/R + (delta/R)^2) omega v / a = 0.27 tan(omega t) = -0.22 here: 1.06 for the
  // periodic motion; plus the diffuse interface's excess, 0.31 at h = R/8 (frequency test), about
  // 0.31 2^0.8 = 0.54 at this grid's h = R/4 (its measured order 0.8): C ~ 1.6. Not included:
  // the motion starts from rest 0.4 periods earlier (the Stokes layer's history term has not
  // settled) and the excess's extrapolation from R/8 to R/4; [1.2, 2.2] allows +-25 % / +35 %
  // for them. A factor 2 lost or doubled on the rho A dU/dt share (0.89 or 3.6) fails, as does a
  // sign. Measured 1.78.
  const double fx = F.row(kWindows - 1)(Eigen::seq(0, Eigen::last, 2)).sum();
  const double acc = ax * om * om * std::cos(om * 0.195);  // window average, mid-window
  const double c = fx / (kMa0 * -acc);
  std::cout << "prescribed motion: F_x / (m_a0 (-a)) = " << c << " (estimated 1.6)\n";
  EXPECT_GT(c, 1.2);
  EXPECT_LT(c, 2.2);
}

// ---------------------------------------------------------------------------------------------
// 2. Spring-mounted cylinder in fluid at rest, frequency, and the added-mass instability.

struct Oscillation {
  double omega = 0.0;    // rad/s, from the zero crossings of the displacement
  double zeta = 0.0;     // damping ratio from the decay of successive extrema
  int crossings = 0;
};

Oscillation analyse(const fs::path& run) {
  // rows = windows; the position from the spring's equilibrium: x0 + the displacement written
  const Eigen::MatrixXd t = (interface_field(run, "displacement").array() + kX0).matrix();
  H5::H5File h5((run / "interface.h5").string(), H5F_ACC_RDONLY);
  H5::DataSet ds = h5.openDataSet("/time");
  hsize_t dims[2] = {0, 1};
  ds.getSpace().getSimpleExtentDims(dims);
  std::vector<double> time(dims[0]);
  ds.read(time.data(), H5::PredType::NATIVE_DOUBLE);
  std::vector<double> z, ext;
  for (Eigen::Index i = 1; i < t.rows(); ++i) {
    const double a = t(i - 1, 0), b = t(i, 0);
    if ((a > 0 && b <= 0) || (a < 0 && b >= 0))
      z.push_back(time[i - 1] + (time[i] - time[i - 1]) * a / (a - b));
  }
  double peak = 0;
  for (Eigen::Index i = 0; i < t.rows(); ++i) {
    peak = std::max(peak, std::abs(t(i, 0)));
    if (i > 0 && i + 1 < t.rows() && std::abs(t(i, 0)) >= std::abs(t(i - 1, 0)) &&
        std::abs(t(i, 0)) >= std::abs(t(i + 1, 0)))
      ext.push_back(std::abs(t(i, 0)));
  }
  Oscillation o;
  o.crossings = static_cast<int>(z.size());
  // Full periods z[i+2] - z[i]: a small offset of the mean position (which makes successive
  // half periods alternate) cancels.
  if (z.size() >= 3) {
    double sum = 0;
    for (std::size_t i = 0; i + 2 < z.size(); ++i) sum += z[i + 2] - z[i];
    o.omega = 2 * kPi * (z.size() - 2) / sum;
  }
  if (ext.size() >= 2) {
    const double dec = std::log(ext.front() / ext.back()) / (ext.size() - 1);  // per half period
    o.zeta = dec / std::sqrt(kPi * kPi + dec * dec);
  }
  return o;
}

// The prediction (derivation in docs/fluid_ns2d.md, "Verification of the coupled modes"):
//   omega^2 = k / (m + C_a m_a0),  m_a0 = rho pi R^2,
//   C_a = (R_o^2 + R^2)/(R_o^2 - R^2)  (potential flow between concentric cylinders; the square box
//         of side L as R_o in [L/2, L/sqrt(pi)], the inscribed and the equal-area circle)
//       + 2 delta / R  (Stokes 1851: the in-phase part of 4 K1(lam)/(lam K0(lam)),
//         lam = (1+i) R/delta, delta = sqrt(2 nu / omega); the (delta/R)^2 term is imaginary),
//   damped: omega_d = omega sqrt(1 - zeta^2), zeta = m_a0 (delta/R) / (m + C_a m_a0).
struct Prediction {
  double omega, ca, ca_lo, ca_hi, zeta;
};
Prediction predict(double m, double k) {
  Prediction p{std::sqrt(k / (m + 1.4 * kMa0)), 0, 0, 0, 0};
  auto conf = [](double ro) { return (ro * ro + kR * kR) / (ro * ro - kR * kR); };
  for (int it = 0; it < 50; ++it) {
    const double delta = std::sqrt(2 * kNu / p.omega);
    p.ca_lo = conf(kL / std::sqrt(kPi)) + 2 * delta / kR;
    p.ca_hi = conf(kL / 2) + 2 * delta / kR;
    p.ca = 0.5 * (p.ca_lo + p.ca_hi);
    p.zeta = kMa0 * delta / kR / (m + p.ca * kMa0);
    p.omega = std::sqrt(k / (m + p.ca * kMa0)) * std::sqrt(1 - p.zeta * p.zeta);
  }
  return p;
}

TEST(FluidParticipant, SpringMountedCylinderFrequencyIsWithinFourPercentOfTheAddedMassPrediction) {
  const double m = 2 * kMa0, k = 3.0;
  const Prediction p = predict(m, k);
  std::vector<double> ca, om;
  for (int cells : {128, 192}) {
    const auto r = fsi("run", kCase,
                       {"run.end_time=2.3", "participants.body.settings.mode=\"spring\"",
                        "participants.body.settings.mass=" + std::to_string(m),
                        spring_body(),
                        "participants.fluid.settings.grid.cells=[" + std::to_string(cells) + "," +
                            std::to_string(cells) + "]"},
                       "fluidpart-spring");
    ASSERT_EQ(r.code, 0) << r.output;
    const Oscillation o = analyse(r.dir);
    ASSERT_GE(o.crossings, 4);
    const double omega0 = o.omega / std::sqrt(1 - o.zeta * o.zeta);  // undamped
    ca.push_back((k / (omega0 * omega0) - m) / kMa0);
    om.push_back(o.omega);
    std::cout << cells << "^2: omega = " << o.omega << " rad/s (predicted " << p.omega
              << "), zeta = " << o.zeta << " (predicted " << p.zeta << "), C_a = " << ca.back()
              << " (predicted " << p.ca_lo << " .. " << p.ca_hi << ")\n";
  }
  // The diffuse interface makes the body hydrodynamically larger by O(h) (direct forcing is
  // first order, Ns2dDirectForcing.FirstOrderOrBetterNearTheBoundary), so C_a(h) > C_a and the
  // excess shrinks with h. Measured: 1.727 (h = R/8), 1.645 (R/12) against 1.42, excess ratio
  // 1.36 (order 0.8). It stops shrinking beyond (BENCHMARKS.md: 1.67 at R/16, 1.74 at R/32), where
  // dt = the window makes nu dt / h^2 large and the slip grows: not shown to be the cause.
  const double e1 = ca[0] - p.ca, e2 = ca[1] - p.ca;
  EXPECT_GT(e1, 0.0);
  EXPECT_GT(e2, 0.0);
  EXPECT_GT(e1 / e2, 1.2);  // converging
  // The frequency on the finer grid within 4 % of the prediction (measured -3.3 %). The
  // prediction's own uncertainty is small: box shape 0.3 % of C_a, the Stokes-layer series below
  // 0.1 % (scipy's K0, K1 give C = 1.4008 against 1 + 2 delta/R = 1.400 at omega = 5); the 4 %
  // allows the diffuse interface's excess, e2 m_a0 / (2 (m + C_a m_a0)) = 3.3 %.
  EXPECT_NEAR(om[1] / p.omega, 1.0, 0.04);
  EXPECT_LT(om[0], om[1]);  // the coarse grid is further off (heavier)
}

// The explicit scheme (body first, serial-explicit) uses the fluid's force of the previous window:
//   m (v_{n+1} - v_n)/W = F_{n-1} - k x,  F_{n-1} = -m_a (v_n - v_{n-1})/W + ...,
// so the accelerations a_n = (v_{n+1} - v_n)/W obey a_n = -(m_a/m) a_{n-1} + O(k W^2 / m): the
// amplification is -m_a/m, unstable for m < m_a whatever the window (Causin, Gerbeau & Nobile
// 2005). m_a here is the fluid's response to a window-to-window alternating acceleration
// (omega = pi/W): the confined potential value 1.03 m_a0, the Stokes layer at that frequency
// 2 delta/R = 0.05 (delta = sqrt(2 nu W/pi)), and the diffuse interface's excess, measured by
// the frequency test on this grid (C_a - 1.42 = 0.31): C_a ~ 1.40, amplification -1.40 at
// m = m_a0. Of this, -m_a/m and the 1.03 + 0.05 are theory; the 0.31 is measured by this code
// (the spring's frequency at 128^2), so -1.40 is an estimate partly from the code itself, not an
// independent prediction. The theory part alone gives -1.08: the bracket below excludes it, i.e.
// the test asserts the theory's form (|lambda| > 1, sign) and the measured size of the excess.
// Measured (BENCHMARKS.md): -1.48; the threshold lies between m = 1.6 m_a0 (diverges within 3 s)
// and 1.8 m_a0 (decays), so m = 2 m_a0 is the stable side with a margin.
double amplification(const Eigen::MatrixXd& v, int from, int to) {  // median ratio, 2nd differences
  std::vector<double> r;
  for (int i = from; i < to; ++i) {
    const double b0 = v(i + 1, 0) - 2 * v(i, 0) + v(i - 1, 0);
    const double b1 = v(i + 2, 0) - 2 * v(i + 1, 0) + v(i, 0);
    r.push_back(b1 / b0);
  }
  std::sort(r.begin(), r.end());
  return r[r.size() / 2];
}

TEST(FluidParticipant, ExplicitCouplingIsUnstableBelowTheAddedMassAndIteratedCouplingConverges) {
  const std::vector<std::string> common = {"participants.body.settings.mode=\"spring\"",
                                           "participants.fluid.settings.grid.cells=[128,128]",
                                           spring_body()};
  auto with = [&](std::vector<std::string> more) {
    more.insert(more.end(), common.begin(), common.end());
    return more;
  };
  // Unstable: m = m_a0 (solid density = fluid density), amplification ~ -1.4.
  {
    const auto r = fsi("run", kCase,
                       with({"run.end_time=0.38",
                             "participants.body.settings.mass=" + std::to_string(kMa0),
                             // the coupler would stop it in window 16 (added-mass divergence):
                             // this test measures the growth over 38 windows
                             "coupling.explicit_divergence=\"warn\""}),
                       "fluidpart-unstable");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("explicit coupling diverged in window"), std::string::npos) << r.output;
    const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
    ASSERT_EQ(v.rows(), 38);
    const double lambda = amplification(v, 28, 35);
    std::cout << "explicit, m = m_a0: amplification " << lambda
              << " (estimated -1.40: theory -1.08 + the measured grid excess)\n";
    EXPECT_LT(lambda, -1.25);  // |lambda| > 1: diverges
    EXPECT_GT(lambda, -1.65);  // within 12 % of the estimate -1.40 and of the measured -1.48
    // The alternating part grew by |lambda|^n: it dominates the motion at the end.
    const double b_end = std::abs(v(37, 0) - 2 * v(36, 0) + v(35, 0));
    const double b_mid = std::abs(v(12, 0) - 2 * v(11, 0) + v(10, 0));
    EXPECT_GT(b_end, 10 * b_mid);
  }
  // Stable: m = 2 m_a0: the alternating part decays, the motion stays below x0.
  {
    const auto r = fsi("run", kCase,
                       with({"run.end_time=1.0",
                             "participants.body.settings.mass=" + std::to_string(2 * kMa0)}),
                       "fluidpart-stable");
    ASSERT_EQ(r.code, 0) << r.output;
    const Eigen::MatrixXd d = interface_field(r.dir, "displacement");
    const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
    ASSERT_EQ(d.rows(), 100);
    EXPECT_LT((d.col(0).array() + kX0).abs().maxCoeff(), kX0 + 1e-12);  // |x| never above x0
    auto alternating = [&](int from) {
      double b = 0;
      for (int i = from; i < from + 10; ++i)
        b = std::max(b, std::abs(v(i + 1, 0) - 2 * v(i, 0) + v(i - 1, 0)));
      return b;
    };
    std::cout << "explicit, m = 2 m_a0: alternating part " << alternating(20) << " -> "
              << alternating(88) << " m/s\n";
    EXPECT_LT(alternating(88), 0.5 * alternating(20));
  }
  // Iterated at the unstable ratio m = m_a0: IQN-ILS and Aitken converge in every window
  // (on_max_iterations = "stop" would fail the run), and the motion stays bounded by x0.
  for (const std::string acc : {"{kind=\"iqn-ils\",initial_relaxation=0.1}",
                                "{kind=\"aitken\",initial_relaxation=0.1}"}) {
    const auto r = fsi(
        "run", kCase,
        with({"run.end_time=0.4", "participants.body.settings.mass=" + std::to_string(kMa0),
              "coupling.scheme=\"serial-implicit\"", "coupling.max_iterations=60",
              "coupling.convergence=[{field=\"force\",kind=\"relative\",limit=1e-6},"
              "{field=\"velocity\",kind=\"relative\",limit=1e-6}]",
              "coupling.acceleration=" + acc}),
        "fluidpart-implicit");
    ASSERT_EQ(r.code, 0) << acc << "\n" << r.output;
    const Eigen::MatrixXd d = interface_field(r.dir, "displacement");
    ASSERT_EQ(d.rows(), 40);
    EXPECT_LT((d.col(0).array() + kX0).abs().maxCoeff(), kX0 + 1e-9) << acc;
    const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
    const double b_end = std::abs(v(39, 0) - 2 * v(38, 0) + v(37, 0));
    EXPECT_LT(b_end, 1e-3) << acc;  // no alternating mode: |a| changes smoothly
    std::ifstream in(r.dir / "coupling.csv");
    std::string line;
    std::getline(in, line);
    int rows = 0;
    double its = 0;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string cell;
      for (int c = 0; c < 3 && std::getline(ss, cell, ','); ++c) {
      }
      its += std::stod(cell);
      ++rows;
    }
    ASSERT_EQ(rows, 40);
    std::cout << acc << ": " << its / rows << " iterations per window at m = m_a0\n";
    EXPECT_LT(its / rows, 15.0) << acc;
  }
}

// ---------------------------------------------------------------------------------------------
// 3. Checkpoints and restart.

std::vector<double> motion(int window, double scale) {  // a rigid displacement / velocity pair
  const double t = 0.01 * (window + 1);
  return {scale * 0.01 * std::sin(10 * t), scale * 0.004 * t, scale * 0.1 * std::cos(10 * t),
          scale * 0.004};
}
std::vector<double> per_point(std::size_t n, double a, double b) {
  std::vector<double> v;
  for (std::size_t k = 0; k < n; ++k) v.insert(v.end(), {a, b});
  return v;
}

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
  EXPECT_EQ(differ, 0) << what;
}
void expect_same_bits(const Vec& a, const Vec& b, const char* what) {
  expect_same_bits(std::vector<double>(a.begin(), a.end()), std::vector<double>(b.begin(), b.end()),
                   what);
}

TEST(FluidParticipant, IteratingAWindowReproducesTheFirstPassBitForBit) {
  for (const bool force_mode : {false, true}) {
    const Config s = fluid_settings(
        kCase, "");
    CaseSpec spec = read_case(s, true);
    spec.nx = spec.ny = 48;
    if (force_mode) spec.bodies[0].coupling = BodyCoupling::force;
    ParticipantSettings ps;
    ps.substeps = 2;
    CoupledFluid a(spec, ps), b(spec, ps);
    const std::size_t n = a.points();
    auto window = [&](CoupledFluid& f, int w, double scale) {
      const auto m = motion(w, scale);
      const auto d = per_point(n, m[0], m[1]);
      const auto u = per_point(n, m[2], m[3]);
      const auto F = per_point(n, 1e-3 * m[2], -1e-3 * m[3]);
      if (force_mode) {
        f.solve_window(0.01, {}, {}, F);
      } else {
        f.solve_window(0.01, u, d, {});
      }
    };
    for (int w = 0; w < 3; ++w) {
      window(a, w, 1.0);
      window(b, w, 1.0);
    }
    b.save_checkpoint();
    window(b, 3, 3.0);  // a rejected iteration with other values
    b.restore_checkpoint();
    window(b, 3, 1.0);
    window(a, 3, 1.0);
    expect_same_bits(a.force(), b.force(), "force");
    expect_same_bits(a.velocity(), b.velocity(), "velocity");
    expect_same_bits(a.positions(), b.positions(), "positions");
    expect_same_bits(a.solver().u(), b.solver().u(), "u");
    expect_same_bits(a.solver().p(), b.solver().p(), "p");
    // Once more after the iterated window: the history (AB2 terms, window-start values) too.
    window(a, 4, 1.0);
    window(b, 4, 1.0);
    expect_same_bits(a.force(), b.force(), "force, next window");
    expect_same_bits(a.solver().v(), b.solver().v(), "v, next window");
    EXPECT_GT(a.solver().u().cwiseAbs().maxCoeff(), 1e-4);  // something moved

    // A restart blob: back into a fresh fluid it continues identically; another window or grid
    // is refused, naming the mismatch.
    const auto blob = a.save_state(5);
    CoupledFluid c(spec, ps);
    c.restore_state(blob, 5);
    window(a, 5, 1.0);
    window(c, 5, 1.0);
    expect_same_bits(a.force(), c.force(), "force after restore_state");
    expect_same_bits(a.solver().u(), c.solver().u(), "u after restore_state");
    try {
      c.restore_state(blob, 6);
      ADD_FAILURE() << "a blob of window 5 restored at window 6";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("saved at the start of window 5, the coupler restarts "
                                           "at window 6"),
                std::string::npos)
          << e.what();
    }
    CaseSpec other = spec;
    other.nx = other.ny = 40;
    CoupledFluid d(other, ps);
    try {
      d.restore_state(blob, 5);
      ADD_FAILURE() << "a blob of a 48 x 48 grid restored on 40 x 40";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("grid of 48 x 48 cells, this grid has 40 x 40"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(FluidParticipant, RestartAfterSigkillGivesABitwiseIdenticalHistory) {
  const std::vector<std::string> sets = {
      "run.end_time=0.3", "run.checkpoint_interval=5", "participants.body.settings.mode=\"spring\"",
      "participants.body.settings.mass=" + std::to_string(2 * kMa0),
      "participants.fluid.settings.grid.cells=[64,64]", spring_body(), "participants.fluid.settings.participant.fields_every=10",
      "coupling.scheme=\"serial-implicit\"", "coupling.max_iterations=60",
      "coupling.convergence=[{field=\"force\",kind=\"relative\",limit=1e-6}]",
      "coupling.acceleration={kind=\"iqn-ils\",initial_relaxation=0.1}"};
  const auto full = fsi("run", kCase, sets, "fluidpart-restart-full");
  ASSERT_EQ(full.code, 0) << full.output;
  const fs::path base = fresh_dir("fluidpart-restart-killed");
  const fs::path run = base / "run";
  std::string cmd = "'" + binary("fsi").string() + "' run '" + kCase.string() + "' --quiet --run-dir '" +
                    run.string() + "'";
  for (const auto& s : sets) cmd += " --set '" + s + "'";
  std::mt19937 rng(std::random_device{}());
  const int kill_after = 12 + static_cast<int>(rng() % 12);
  const int seen = run_and_kill(run, cmd, kill_after);
  ASSERT_GE(seen, kill_after) << "the run ended or stalled before the kill";
  std::cout << "killed after " << seen << " windows\n";
  const int status = std::system(("'" + binary("fsi").string() + "' run --restart '" + run.string() +
                                  "' --quiet > '" + (base / "restart.out").string() + "' 2>&1")
                                     .c_str());
  ASSERT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0) << slurp(base / "restart.out");
  for (const char* field : {"force", "velocity", "displacement"}) {
    const Eigen::MatrixXd a = interface_field(full.dir, field), b = interface_field(run, field);
    ASSERT_EQ(a.rows(), 30) << field;
    ASSERT_EQ(a.rows(), b.rows()) << field;
    EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0) << field;
    EXPECT_TRUE((a.array() == b.array()).all()) << field;
  }
  EXPECT_EQ(slurp(full.dir / "fluid.forces.csv"), slurp(run / "fluid.forces.csv"));
  EXPECT_EQ(slurp(full.dir / "iterations.csv"), slurp(run / "iterations.csv"));
}

// ---------------------------------------------------------------------------------------------
// 4. Force mode (IFEM).

// A periodic box, points of a circle, each pushed by a constant force f (N/m): spreading
// conserves the total force and the periodic box has no walls, pressure and viscous terms sum to
// zero, so the fluid's momentum is exactly P(t) = N f t.
TEST(FluidParticipant, ForceModeMomentumGrowsByTheImpulse) {
  const auto r = fsi("run", kForceCase, {}, "fluidpart-force");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(r.dir / "fluid.forces.csv");
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "window,time,body1_fx,body1_fy,fx,fy,momentum_x,momentum_y,courant,slip,"
                  "substeps");
  const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
  const std::size_t n = static_cast<std::size_t>(v.cols() / 2);
  const double fx = 2e-3, fy = -1e-3;  // case_force.toml
  int w = 0;
  while (std::getline(in, line)) {
    double vals[11];
    std::stringstream ss(line);
    std::string cell;
    for (double& x : vals) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    const double t = vals[1];
    EXPECT_NEAR(vals[6], n * fx * t, 1e-13 * n * fx + 1e-15) << line;
    EXPECT_NEAR(vals[7], n * fy * t, 1e-13 * n * std::abs(fy) + 1e-15) << line;
    // (body1_fx = vals[2] is not checked: in force mode it is minus the sum of the forces the
    // partner sent, an echo; the momentum above is the independent check of what the fluid felt.)
    ++w;
  }
  EXPECT_EQ(w, 10);
  // The returned velocity is of the forcing's sign and near the points above the mean flow
  // P/(rho L^2): the fluid there is pushed, the far field only by the mean.
  const double mean = n * fx * 0.1 / (1.0 * 1.0);
  EXPECT_GT(v.row(9)(Eigen::seq(0, Eigen::last, 2)).mean(), mean);
}

// A partita-solid IFEM body (fem::ImmersedSolid, solid/fem/src/participant.cpp) on a tiny mesh
// of 4 x 2 quad4 elements written here as MSH 2.2 (nodes 0..14 in mesh order), mode "ifem".
fem::ImmersedSolid* make_ifem_solid(std::unique_ptr<fem::SolidCase>& sc,
                                    std::unique_ptr<fem::ImmersedSolid>& solid) {
  const fs::path dir = fresh_dir("fluidpart-ifem-solid");
  {
    std::ofstream m(dir / "block.msh");
    m << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 1 \"block\"\n"
         "$EndPhysicalNames\n$Nodes\n15\n";
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 5; ++i) m << j * 5 + i + 1 << " " << 0.05 * i << " " << 0.05 * j << " 0\n";
    m << "$EndNodes\n$Elements\n8\n";
    int e = 0;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 4; ++i) {
        const int a = j * 5 + i + 1;
        m << ++e << " 3 2 1 1 " << a << " " << a + 1 << " " << a + 6 << " " << a + 5 << "\n";
      }
    m << "$EndElements\n";
  }
  std::ofstream(dir / "solid.toml") << R"([participant]
mode = "ifem"
fluid_density = 1.0
[mesh]
file = "block.msh"
[[materials]]
group = "block"
model = "saint-venant-kirchhoff"
density = 2.0
youngs_modulus = 1.0e3
poisson_ratio = 0.49
)";
  const Config s = Config::load(dir / "solid.toml", dir);
  const fem::ParticipantSettings ps = fem::read_participant_settings(s);
  sc = std::make_unique<fem::SolidCase>(fem::setup_participant_case(s, ps));
  solid = std::make_unique<fem::ImmersedSolid>(*sc, ps, s);
  return solid.get();
}

// In process: velocity = J u of the end-of-window field at the window-start points; the points
// then move as partita-solid's IFEM body moves its nodes: the same velocities fed to
// fem::ImmersedSolid (its own update, u += dt (v_n + v_{n+1})/2 from v_0 = 0) give the same
// displacements, X_{n+1} - X_ref.
TEST(FluidParticipant, ForceModeReturnsJuAndMovesThePointsAsPartitaSolidsIfemBody) {
  const Config s = Config::load(kForceCase).table("participants").table("fluid").table("settings");
  CaseSpec spec = read_case(s, true);
  CoupledFluid f(spec, read_participant_settings(s));
  const std::size_t n = f.points();
  std::unique_ptr<fem::SolidCase> sc;
  std::unique_ptr<fem::ImmersedSolid> holder;
  fem::ImmersedSolid& solid = *make_ifem_solid(sc, holder);
  const std::size_t ns = solid.points();
  ASSERT_EQ(ns, 15u);
  ASSERT_GE(n, ns);
  for (std::size_t i = 0; i < ns; ++i) {  // node i of the solid is DOFs 2i, 2i+1 (mesh order)
    ASSERT_NEAR(solid.coordinates()[2 * i], 0.05 * static_cast<double>(i % 5), 1e-15);
    ASSERT_NEAR(solid.coordinates()[2 * i + 1], 0.05 * static_cast<double>(i / 5), 1e-15);
  }
  const auto force = per_point(n, 2e-3, -1e-3);
  const std::vector<double>& ref = f.reference_coordinates();
  std::vector<double> x = ref;  // the window-start positions
  double moved = 0, worst = 0;
  for (int w = 0; w < 4; ++w) {
    f.solve_window(0.01, {}, {}, force);
    LagrangianPoints p;
    for (std::size_t k = 0; k < n; ++k) {
      p.x.push_back(x[2 * k]);
      p.y.push_back(x[2 * k + 1]);
      p.dv.push_back(1.0);
    }
    const Transfer t(f.solver().layout(), p, spec.bodies[0].kernel);
    Vec jx, jy;
    t.interpolate(f.solver().u(), f.solver().v(), jx, jy);
    for (std::size_t k = 0; k < n; ++k) {
      EXPECT_EQ(f.velocity()[2 * k], jx[k]) << "window " << w << " point " << k;
      EXPECT_EQ(f.velocity()[2 * k + 1], jy[k]);
    }
    solid.solve_window(std::span<const double>(f.velocity().data(), 2 * ns), 0.01);
    for (std::size_t i = 0; i < 2 * ns; ++i) {
      const double d = f.positions()[i] - ref[i];
      const double u = solid.u()(static_cast<Eigen::Index>(i));
      moved = std::max(moved, std::abs(u));
      worst = std::max(worst, std::abs(d - u));
    }
    x = f.positions();
  }
  std::cout << "force mode: |X - X_ref - u_solid| <= " << worst << " m, |u| up to " << moved
            << " m\n";
  EXPECT_GT(moved, 1e-8);  // they moved
  // Same formula, other rounding: X_ref + d is O(0.5 m), so d carries ~1e-16 m of its rounding.
  EXPECT_LT(worst, 1e-15);
}

// ---------------------------------------------------------------------------------------------
// 5. Inertia shares.

TEST(FluidParticipant, InertiaSharesAreExactForAffineVelocities) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  LagrangianPoints p;  // an irregular star-shaped outline, unevenly sampled, clockwise
  const int n = 37;
  for (int k = 0; k < n; ++k) {
    const double th = -2 * kPi * (k + 0.4 * jitter(rng)) / n;
    const double r = 0.2 * (1 + 0.3 * std::cos(3 * th)) + 0.01 * jitter(rng);
    p.x.push_back(0.3 + r * std::cos(th));
    p.y.push_back(-0.1 + r * std::sin(th));
    p.dv.push_back(1.0);
  }
  // Area and centroid of the point polygon (shoelace), and a body area of 1.1 times it.
  double a2 = 0, cx = 0, cy = 0;
  for (int k = 0; k < n; ++k) {
    const int l = (k + 1) % n;
    const double c = p.x[k] * p.y[l] - p.x[l] * p.y[k];
    a2 += c;
    cx += (p.x[k] + p.x[l]) * c;
    cy += (p.y[k] + p.y[l]) * c;
  }
  cx /= 3 * a2;
  cy /= 3 * a2;
  const double area = 1.1 * std::abs(a2) / 2;
  const auto A = inertia_shares(p, area);
  double sum = 0;
  for (double x : A) sum += x;
  EXPECT_NEAR(sum, area, 1e-15);
  // U = U0 + B X: sum A_k U_k = area U(centroid).
  const double u0 = 0.7, v0 = -0.2, b11 = 1.3, b12 = -0.4, b21 = 2.1, b22 = 0.5;
  double su = 0, sv = 0;
  for (int k = 0; k < n; ++k) {
    su += A[k] * (u0 + b11 * p.x[k] + b12 * p.y[k]);
    sv += A[k] * (v0 + b21 * p.x[k] + b22 * p.y[k]);
  }
  EXPECT_NEAR(su, area * (u0 + b11 * cx + b12 * cy), 1e-15);
  EXPECT_NEAR(sv, area * (v0 + b21 * cx + b22 * cy), 1e-15);
  // Not exact for a quadratic field (the claim is affine only): U = x^2 differs.
  double sq = 0;
  for (int k = 0; k < n; ++k) sq += A[k] * p.x[k] * p.x[k];
  EXPECT_GT(std::abs(sq - area * cx * cx), 1e-6);
}

// ---------------------------------------------------------------------------------------------
// 6. Errors.

void expect_failure(const std::vector<std::string>& sets, const std::vector<std::string>& needles,
                    const std::string& tag) {
  const auto r = fsi("run", kCase, sets, tag);
  EXPECT_NE(r.code, 0) << r.output;
  for (const auto& s : needles) EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
}

TEST(FluidParticipant, ErrorsNameTheKeyTheFieldOrThePoint) {
  expect_failure({"participants.fluid.settings.time.end=1.0"},
                 {"time.end", "conflicts with the coupler"}, "fluidpart-err-end");
  expect_failure({"participants.fluid.settings.time.dt=0.001"},
                 {"time.dt", "conflicts with the coupler"}, "fluidpart-err-dt");
  expect_failure({"participants.body.settings.components=1",
                  "coupling.exchange=[{field=\"velocity\",from=\"body\",to=\"fluid\",components=1},"
                  "{field=\"force\",from=\"fluid\",to=\"body\",components=2}]",
                  "participants.body.settings.writes=[\"velocity\"]"},
                 {"field `velocity`", "1 component(s)", "components = 2"}, "fluidpart-err-comp");
  // A NaN from the partner: the coupler refuses it first, naming the participant, field, window.
  expect_failure({"participants.body.settings.nan_at=3", "run.end_time=0.05"},
                 {"participant `body` returned a non-finite value in `velocity` (window 1"},
                 "fluidpart-err-nan");
  expect_failure({"participants.fluid.settings.body=[{shape=\"circle\",center=[0.0,0.0],"
                  "radius=0.1,coupling=\"rigid\"}]"},
                 {"coupling", "rigid"}, "fluidpart-err-coupling");
  expect_failure({"participants.fluid.settings.participant.substeps=1",
                  "participants.body.settings.amplitude=[0.2,0.0]", "participants.body.settings.frequency=5.0",
                  "run.end_time=0.05"},
                 {"participant.substeps = 1 is too few", "Courant"}, "fluidpart-err-cfl");
}

// The fluid's own checks of what it reads (the coupler checks first; these guard a coupler or
// a test driving CoupledFluid directly): a non-finite value names the field and the point, a
// wrong size the field and both counts.
TEST(FluidParticipant, PartnerValuesAreCheckedNamingTheFieldAndThePoint) {
  CaseSpec spec = read_case(fluid_settings(kCase), true);
  spec.nx = spec.ny = 48;
  CoupledFluid f(spec, ParticipantSettings{});
  const std::size_t n = f.points();
  std::vector<double> u(2 * n, 0.01), d(2 * n, 0.0);
  u[2 * 3 + 1] = std::nan("");
  try {
    f.solve_window(0.01, u, d, {});
    ADD_FAILURE() << "a NaN velocity was accepted";
  } catch (const NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("field `velocity` from the partner is not finite at point 3 (component y"),
              std::string::npos)
        << m;
  }
  u[2 * 3 + 1] = 0.0;
  d[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(f.solve_window(0.01, u, d, {}), NumericalError);
  d[0] = 0.0;
  u.pop_back();
  try {
    f.solve_window(0.01, u, d, {});
    ADD_FAILURE() << "a short velocity was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("field `velocity` from the partner has " +
                                         std::to_string(2 * n - 1) + " values"),
              std::string::npos)
        << e.what();
  }
  // Nothing was solved: the fluid is still at rest at t = 0.
  EXPECT_EQ(f.solver().time(), 0.0);
}

// `traction` is the force per arc length: the weights of a circle's points sum to its
// circumference (circle_points: n equal arcs, dV = ds h), and the traction integrated along the
// outline (chord lengths from the coordinates) gives the force.
TEST(FluidParticipant, TractionIsTheForcePerArcLength) {
  CaseSpec spec = read_case(fluid_settings(kCase), true);
  spec.nx = spec.ny = 48;
  CoupledFluid f(spec, ParticipantSettings{});
  const std::size_t n = f.points();
  double perimeter = 0;
  for (double w : f.weights()) perimeter += w;
  EXPECT_NEAR(perimeter, 2 * kPi * kR, 1e-14);
  const auto u = per_point(n, 0.02, -0.01), d = per_point(n, 2e-4, -1e-4);
  f.solve_window(0.01, u, d, {});
  const auto t = f.traction();
  ASSERT_EQ(t.size(), 2 * n);
  double fx = 0, tx = 0;
  // The traction integrated along the outline with the outline's own geometry, not the weights:
  // each point owns half of each adjacent chord |X_{k+1} - X_k|. For n equal arcs of a circle a
  // chord is 2 R sin(pi/n) against the arc 2 pi R/n, so the integral is the total force times
  // sin(pi/n)/(pi/n) (exactly: every point has the same share). A traction per dV or per h
  // instead of per arc length would be off by h or 1/h.
  const auto& X = f.reference_coordinates();
  auto chord = [&](std::size_t a, std::size_t b) {
    return std::hypot(X[2 * a] - X[2 * b], X[2 * a + 1] - X[2 * b + 1]);
  };
  double fy = 0, ty = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double ds = 0.5 * (chord(k, (k + 1) % n) + chord(k, (k + n - 1) % n));
    fx += f.force()[2 * k];
    fy += f.force()[2 * k + 1];
    tx += t[2 * k] * ds;
    ty += t[2 * k + 1] * ds;
  }
  const double ratio = std::sin(kPi / n) / (kPi / n);
  EXPECT_GT(std::abs(fx), 1e-4);  // the body was accelerated: a real force
  EXPECT_NEAR(tx, ratio * fx, 1e-12 * std::abs(fx));
  EXPECT_NEAR(ty, ratio * fy, 1e-12 * std::abs(fx));
  EXPECT_GT(1 - ratio, 1e-4);  // the chord rule is not the weights in disguise
}

// A standalone case refuses `coupling` other than "none", and a participant case the time keys
// the coupler owns; both name the key.
TEST(FluidParticipant, CaseKeysOfCoupledRunsAreCheckedWhereTheyDoNotApply) {
  const std::string base = fluid_settings(kCase).to_toml();
  const std::string standalone = R"(
[fluid]
density = 1.0
kinematic_viscosity = 1.0e-3
[grid]
origin = [0.0, 0.0]
size = [1.0, 1.0]
cells = [32, 32]
[boundary]
west = "wall"
east = "wall"
south = "wall"
north = "wall"
[time]
end = 1.0
[[body]]
shape = "circle"
center = [0.5, 0.5]
radius = 0.1
coupling = "velocity"
)";
  try {
    read_case(Config::parse(standalone, "standalone.toml"), false);
    ADD_FAILURE() << "coupling = \"velocity\" accepted in a standalone case";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("coupling"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("applies to coupled runs"), std::string::npos) << e.what();
  }
  try {
    read_case(Config::parse(base + "\n[output]\nfolder = \"x\"\n", "coupled.toml"), true);
    ADD_FAILURE() << "[output] accepted in a coupled case";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("participant.fields_every"), std::string::npos) << e.what();
  }
  // Two coupled bodies: one mesh per participant.
  CaseSpec spec = read_case(fluid_settings(kCase), true);
  spec.bodies.push_back(spec.bodies[0]);
  spec.bodies[1].cx = 0.4;
  try {
    CoupledFluid f(spec, ParticipantSettings{});
    ADD_FAILURE() << "two coupled bodies accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("exactly one [[body]]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("found 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace partita::ns2d
