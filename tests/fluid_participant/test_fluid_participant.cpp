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
//  - IFEM with partita-solid (case_ifem_disk.toml, disk.geo): the fluid's momentum plus the
//    solid's excess momentum is the impulse of the excess weight; another mesh is refused; the
//    explicit coupling's amplification is linear in rho_s / rho_f - 1 and q = 3 diverges; a
//    neutrally buoyant disk translates with a uniform flow (`[initial] velocity`);
//  - semi-implicit IFEM (case_ifem_disk_semi.toml, partita-solid `ifem-semi-implicit` +
//    `solid_density`): stable at q = 3, the spread total is the excess weight, the mixture
//    momentum meets the impulse to O(W), q = 1.5 agrees with plain IFEM within its window error;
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

namespace partita::ns2d {
namespace {

namespace fs = std::filesystem;
using partita::testing::binary;
using partita::testing::fresh_dir;
using partita::testing::fsi;
using partita::testing::interface_field;
using partita::testing::run_and_kill;
using partita::testing::slurp;
using partita::testing::source;

const fs::path kDir = source("tests/fluid_participant");
const fs::path kCase = kDir / "case_cylinder.toml";
const fs::path kForceCase = kDir / "case_force.toml";
constexpr double kPi = std::numbers::pi;
constexpr double kR = 0.1;              // m, case_cylinder.toml
constexpr double kRho = 1.0;            // kg/m^3
constexpr double kNu = 1.0e-3;          // m^2/s
constexpr double kL = 1.6;              // m, box side
const double kMa0 = kRho * kPi * kR * kR;  // rho pi R^2, kg/m

Config fluid_settings(const fs::path& file, const std::string& extra = "") {
  std::string text = Config::load(file).table("participants").table("fluid").table("settings").to_toml();
  return Config::parse(text + "\n" + extra, file.string());
}

std::string body(const std::string& more, const std::string& center = "[0.0,0.0]") {
  return "participants.fluid.settings.body=[{shape=\"circle\",center=" + center + ",radius=0.1,"
         "coupling=\"velocity\"" + more + "}]";
}
// The spring: rigid_body.py starts at x0 = (0.01, 0) (case_cylinder.toml) and writes the
// displacement x - x0 from there, so the fluid body is centred at x0.
constexpr double kX0 = 0.01;  // m
std::string spring_body() { return body(",forcing_iterations=0", "[0.01,0.0]"); }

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
// 4b. IFEM with partita-solid (case_ifem_disk.toml): a heavy disk (disk.geo, tri3,
// rho_s = 1.5 rho_f) under gravity g in a periodic box of fluid at rest, serial-explicit (fluid
// first). Both programs mesh disk.geo; the fluid's force-coupled gmsh surface body declares the
// mesh nodes with their HRZ areas, which must be the solid's points (else the coupler refuses).
//
// Closed form (momentum of the whole, both codes): the solid returns after window k, with the
// velocity v^k the fluid returned (v^{-1} = 0), F_k = (rho_s - rho_f) (A g - sum_b m_b
// (v^k_b - v^{k-1}_b) / W) in total (f_int sums to zero; the consistent mass rows sum to the
// lumped m_b = int N_b dA, which for tri3 is the HRZ weight w_b); the fluid spreads F_k over
// window k+1 and its periodic box conserves momentum, M_r - M_{r-1} = W F_{r-1} (M_r the fluid's
// momentum after window r). Summed:
//     M_R + (rho_s - rho_f) sum_b w_b v^{R-1}_b = M_0 + (rho_s - rho_f) A g R W,
// the fluid's momentum plus the solid's excess momentum is the impulse of the excess weight. A
// sign error on either side (the fluid spreading -F, the solid returning its residual instead of
// the force on the fluid) breaks it at the size of the impulse.
TEST(FluidParticipant, IfemDiskWithPartitaSolidConservesMomentumAndFalls) {
  const fs::path home = fresh_dir("fluidpart-ifem-home");
  setenv("HOME", home.c_str(), 1);  // gmsh writes ~/.fltk
  const auto r = fsi("run", kDir / "case_ifem_disk.toml", {}, "fluidpart-ifem-disk");
  ASSERT_EQ(r.code, 0) << r.output;
  // The two programs declared the same points and weights (the coupler checked the coordinates).
  const std::string fluid_pts = slurp(r.dir / "fluid.interface.csv");
  const std::string solid_pts = slurp(r.dir / "solid.interface.csv");
  EXPECT_EQ(fluid_pts, solid_pts);
  std::vector<double> w;
  {
    std::stringstream ss(solid_pts);
    std::string line;
    std::getline(ss, line);
    while (std::getline(ss, line)) w.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  }
  const std::size_t n = w.size();
  ASSERT_GT(n, 20u);
  double area = 0.0;
  for (double x : w) area += x;
  EXPECT_NEAR(area, kPi * 0.05 * 0.05, 0.02 * kPi * 0.05 * 0.05);  // the meshed disk, r = 0.05 m

  std::ifstream in(r.dir / "fluid.forces.csv");
  std::string line;
  std::getline(in, line);
  std::vector<double> my, fy;
  while (std::getline(in, line)) {
    double vals[11];
    std::stringstream ss(line);
    std::string cell;
    for (double& x : vals) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    fy.push_back(-vals[3]);  // body1_fy: the fluid's force on the points, minus theirs on it
    my.push_back(vals[7]);
  }
  const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
  const Eigen::MatrixXd F = interface_field(r.dir, "force");
  const int windows = 20;
  ASSERT_EQ(static_cast<int>(my.size()), windows);
  ASSERT_EQ(v.rows(), windows);
  ASSERT_EQ(v.cols(), static_cast<Eigen::Index>(2 * n));
  const double W = 0.005, g = -1.0, drho = 0.5;  // case_ifem_disk.toml
  const double impulse_scale = drho * area * std::abs(g) * windows * W;
  double worst = 0.0;
  for (int R = 1; R < windows; ++R) {
    // The fluid used in window R the total the solid sent after window R-1.
    EXPECT_NEAR(fy[static_cast<std::size_t>(R)], F.row(R - 1)(Eigen::seq(1, Eigen::last, 2)).sum(),
                1e-12 * impulse_scale / W);
    double excess = 0.0;
    for (std::size_t b = 0; b < n; ++b) excess += drho * w[b] * v(R - 1, static_cast<Eigen::Index>(2 * b + 1));
    const double lhs = my[static_cast<std::size_t>(R)] + excess;
    const double rhs = my[0] + drho * area * g * R * W;
    worst = std::max(worst, std::abs(lhs - rhs));
    EXPECT_NEAR(lhs, rhs, 1e-10 * impulse_scale) << "window " << R;
  }
  std::cout << "IFEM disk: n = " << n << " points, area = " << area
            << " m^2, max |momentum balance error| = " << worst << " N s/m of impulse "
            << impulse_scale << "\n";
  // It falls, and pushes the fluid down.
  double vy = 0.0;
  for (std::size_t b = 0; b < n; ++b) vy += w[b] * v(windows - 1, static_cast<Eigen::Index>(2 * b + 1));
  vy /= area;
  const double t = windows * W;
  std::cout << "IFEM disk: mean v_y(t = " << t << " s) = " << vy << " m/s; inviscid start with "
            << "added mass rho_f A: (rho_s - rho_f) g t / (rho_s + rho_f) = " << drho * g * t / 2.5
            << " m/s; fluid momentum " << my.back() << " N s/m\n";
  EXPECT_LT(vy, 0.0);
  EXPECT_LT(my.back(), 0.0);
  EXPECT_TRUE(std::isfinite(vy));
}

// The same pairing with the fluid meshing disk.geo coarser (mesh_size 0.02 m: 74 nodes against
// the solid's 123): other nodes, which the coupler refuses without a `mapping` on the exchange
// instead of exchanging per-node values between different points, naming the fix.
TEST(FluidParticipant, IfemDiskOfAnotherMeshSizeIsRefusedByTheCoupler) {
  const fs::path home = fresh_dir("fluidpart-ifem-home2");
  setenv("HOME", home.c_str(), 1);
  const auto r = fsi("run", kDir / "case_ifem_disk.toml",
                     {"participants.fluid.settings.body=[{shape=\"gmsh\",geometry=\"disk.geo\","
                      "group=\"disk\",mesh_size=0.02,coupling=\"force\"}]"},
                     "fluidpart-ifem-disk-coarse");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("the interface points differ (`"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("declares 74 points in 2D"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("add `mapping = ` one of"), std::string::npos) << r.output;
}

// Explicit IFEM passes the excess inertia lagged by one window: a perturbation of the disk's
// velocity comes back multiplied by kappa = (q - 1) sigma / (1 + C) (q = rho_s / rho_f, C the
// added-mass coefficient of the mode, sigma <= 1 the fraction interpolation and spreading pass;
// docs/fluid_ns2d.md, "Why the method exists"), independent of the window: linear in q - 1, and
// the run diverges for kappa > 1. The coupler's stability probe measures the amplification of
// one coupling pass; at q = 1.5 and 2 it must be in the ratio 1 : 2, and q = 3 (kappa = 1.12 if
// sigma / (1 + C) is that of q = 1.5 and 2) must fail.
TEST(FluidParticipant, IfemDiskExplicitCouplingAmplificationIsLinearInTheExcessDensity) {
  const fs::path home = fresh_dir("fluidpart-ifem-home3");
  setenv("HOME", home.c_str(), 1);
  auto material = [](double rho) {
    return "participants.solid.settings.materials=[{group=\"disk\",model=\"saint-venant-"
           "kirchhoff\",density=" + std::to_string(rho) + ",youngs_modulus=1.0,poisson_ratio=0.45}]";
  };
  double slope[2];
  for (int i = 0; i < 2; ++i) {
    const double q = i == 0 ? 1.5 : 2.0;
    const auto r = fsi("run", kDir / "case_ifem_disk.toml", {material(q)}, "fluidpart-ifem-q");
    ASSERT_EQ(r.code, 0) << r.output;
    slope[i] = partita::testing::summary_number(r.dir, "probe_amplification") / (q - 1.0);
    ASSERT_TRUE(std::isfinite(slope[i])) << r.output;
  }
  std::cout << "IFEM disk: probe amplification / (q - 1) = " << slope[0] << " (q = 1.5), "
            << slope[1] << " (q = 2)\n";
  EXPECT_NEAR(slope[1], slope[0], 0.02 * slope[0]);
  EXPECT_GT(slope[0], 0.0);
  EXPECT_LT(slope[0], 1.0);  // sigma <= 1, C >= 0
  const double q_c = 1.0 + 1.0 / slope[0];
  EXPECT_GT(q_c, 2.0);  // the derived bracket [2, 3]
  EXPECT_LT(q_c, 3.0);
  const auto r = fsi("run", kDir / "case_ifem_disk.toml", {material(3.0), "run.end_time=0.5"},
                     "fluidpart-ifem-q3");
  EXPECT_NE(r.code, 0) << "q = 3 > q_c = " << q_c << " ran to the end:\n" << r.output;
}

// A neutrally buoyant disk (rho_s = rho_f, no gravity) in a uniform flow U of the periodic box
// (`[initial] velocity`): the uniform field is an exact solution (no gradients, no pressure), J u
// = U (the kernel's weights sum to one), a rigid translation has no strain, and the excess
// inertia is zero, so the force is zero to round-off and the disk translates with the flow. The
// solid starts at rest, so its first trapezoid window moves it by U W / 2:
// u(t_n) = U (t_n - W/2) at every node (probe E, the node (0.25, 0.2)).
TEST(FluidParticipant, IfemDiskNeutrallyBuoyantTranslatesWithAUniformFlow) {
  const fs::path home = fresh_dir("fluidpart-ifem-home4");
  setenv("HOME", home.c_str(), 1);
  const double U = 0.5, V = 0.25, W = 0.005;
  const auto r = fsi(
      "run", kDir / "case_ifem_disk.toml",
      {"participants.solid.settings.materials=[{group=\"disk\",model=\"saint-venant-kirchhoff\","
       "density=1.0,youngs_modulus=1.0,poisson_ratio=0.45}]",
       "participants.solid.settings.body_force.gravity=[0.0,0.0]",
       "participants.fluid.settings.initial.velocity=[0.5,0.25]",
       "participants.solid.settings.output.points=[{name=\"E\",position=[0.25,0.2]}]"},
      "fluidpart-ifem-uniform");
  ASSERT_EQ(r.code, 0) << r.output;
  const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
  const Eigen::MatrixXd F = interface_field(r.dir, "force");
  ASSERT_EQ(v.rows(), 20);
  for (Eigen::Index w = 0; w < v.rows(); ++w) {
    for (Eigen::Index i = 0; i < v.cols(); ++i) {
      ASSERT_NEAR(v(w, i), i % 2 == 0 ? U : V, 1e-14) << "window " << w << " value " << i;
      // Against the excess inertia of the start, rho_f A U / W = 0.78 N/m in total.
      ASSERT_LT(std::abs(F(w, i)), 1e-12) << "window " << w << " value " << i;
    }
  }
  std::ifstream in(r.dir / "solid.points.csv");
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.substr(0, 11), "window,time");
  int rows = 0;
  while (std::getline(in, line)) {
    double vals[4];
    std::stringstream ss(line);
    std::string cell;
    for (double& x : vals) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    EXPECT_NEAR(vals[2], U * (vals[1] - W / 2), 1e-14) << line;
    EXPECT_NEAR(vals[3], V * (vals[1] - W / 2), 1e-14) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 20);
}

// ---------------------------------------------------------------------------------------------
// Semi-implicit IFEM (case_ifem_disk_semi.toml): partita-solid `ifem-semi-implicit` returns
// F = -f_int only; the fluid solves with the mixture density of the disk's nodes
// (`solid_density`) and spreads the excess weight (rho_s - rho_f) dV_k g with it.

const fs::path kSemiCase = kDir / "case_ifem_disk_semi.toml";

struct DiskRun {
  std::vector<double> fy, my, t;  // fluid.forces.csv
  Eigen::MatrixXd v, F;           // interface.h5
  std::vector<double> w;          // HRZ areas
  double area = 0.0;
  double mean_vy() const {  // area-weighted mean of the last window's velocity, m/s
    double s = 0.0;
    for (std::size_t b = 0; b < w.size(); ++b) s += w[b] * v(v.rows() - 1, static_cast<Eigen::Index>(2 * b + 1));
    return s / area;
  }
};

DiskRun read_disk_run(const fs::path& dir) {
  DiskRun d;
  std::stringstream ss(slurp(dir / "solid.interface.csv"));
  std::string line;
  std::getline(ss, line);
  while (std::getline(ss, line)) d.w.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  for (double x : d.w) d.area += x;
  std::ifstream in(dir / "fluid.forces.csv");
  std::getline(in, line);
  while (std::getline(in, line)) {
    double vals[11];
    std::stringstream row(line);
    std::string cell;
    for (double& x : vals) {
      std::getline(row, cell, ',');
      x = std::stod(cell);
    }
    d.t.push_back(vals[1]);
    d.fy.push_back(-vals[3]);  // body1_fy is the fluid's force on the points: minus the spread
    d.my.push_back(vals[7]);
  }
  d.v = interface_field(dir, "velocity");
  d.F = interface_field(dir, "force");
  return d;
}

// At q = rho_s / rho_f = 3, where plain explicit IFEM diverges
// (IfemDiskExplicitCouplingAmplificationIsLinearInTheExcessDensity), the semi-implicit pairing
// runs to the same end time and:
//  - the solid's force is internal: sum_a F_a = -sum_a f_int,a = 0 (to round-off of the
//    element forces); the fluid spreads it plus the excess weight, so fluid.forces.csv's total
//    is exactly (rho_s - rho_f) A g (A = sum of the HRZ areas): this fails with a wrong sign of g
//    or the weight left out;
//  - the mixture momentum P = rho_f sum_f r_f u_f V_f (CoupledFluid::momentum) against the
//    impulse (rho_s - rho_f) A g t. Not exact, derived: per step, sum_f V_f of the Helmholtz rows
//    gives dP = dt sum_k F_k - dt rho_f sum_f V_f r_f N_f (sum V L u = sum V G p = 0 in the
//    periodic box, the spread force sums to sum_k F_k); the Dodd-Ferrante projection adds
//    (dt rho_f / r0) sum_f V_f (r_f - r0) G(p^ - p^{n+1/2}) (the splitting; p^ = p on the first
//    step, so the start of gravity gives an O(W) defect), and the window-start set_solid jumps P
//    by rho_f sum V (r_new - r_old) u. So |P - impulse| is O(W): measured at W and W/2 it halves
//    (max over windows 2.16e-5, 1.09e-5 N s/m; ratio 1.99), about 0.28 of one window's impulse.
//    Asserted: ratio in [1.8, 2.2] and below half a window's impulse.
//  - the disk falls: mean v_y < 0; and it runs on to 0.5 s (plain IFEM's q = 3 run fails at 0.19 s).
TEST(FluidParticipant, IfemSemiImplicitDiskIsStableAtThreeTimesTheFluidDensity) {
  const fs::path home = fresh_dir("fluidpart-semi-home");
  setenv("HOME", home.c_str(), 1);
  const double g = -1.0, drho = 2.0;  // case_ifem_disk_semi.toml
  double e_max[2] = {0.0, 0.0};
  for (int pass = 0; pass < 2; ++pass) {
    const double W = pass == 0 ? 0.005 : 0.0025;
    const auto r = fsi("run", kSemiCase, {"run.window_size=" + std::to_string(W)},
                       "fluidpart-semi-q3");
    ASSERT_EQ(r.code, 0) << r.output;
    const DiskRun d = read_disk_run(r.dir);
    const int windows = pass == 0 ? 20 : 40;
    ASSERT_EQ(static_cast<int>(d.fy.size()), windows);
    ASSERT_EQ(d.v.rows(), windows);
    EXPECT_NEAR(d.t.back(), 0.1, 1e-12);
    const double weight = drho * d.area * g;  // N/m
    for (int R = 0; R < windows; ++R) {
      const double solid = d.F.row(R)(Eigen::seq(1, Eigen::last, 2)).sum();
      EXPECT_LT(std::abs(solid), 1e-12 * std::abs(weight)) << "window " << R;
      EXPECT_NEAR(d.fy[static_cast<std::size_t>(R)], weight, 1e-13 * std::abs(weight)) << "window " << R;
      const double e = std::abs(d.my[static_cast<std::size_t>(R)] - weight * d.t[static_cast<std::size_t>(R)]);
      e_max[pass] = std::max(e_max[pass], e);
    }
    EXPECT_LT(e_max[pass], 0.5 * std::abs(weight) * W) << "W = " << W;
    const double vy = d.mean_vy();
    std::cout << "semi-implicit IFEM, q = 3, W = " << W << ": mean v_y(0.1 s) = " << vy
              << " m/s, max |P - impulse| = " << e_max[pass] << " N s/m (one window's impulse "
              << std::abs(weight) * W << "), probe amplification "
              << partita::testing::summary_number(r.dir, "probe_amplification") << "\n";
    EXPECT_LT(vy, 0.0);
    EXPECT_TRUE(std::isfinite(vy));
  }
  const double ratio = e_max[0] / e_max[1];
  EXPECT_GT(ratio, 1.8);
  EXPECT_LT(ratio, 2.2);
  // To 0.5 s, where plain explicit IFEM at q = 3 fails at 0.19 s (element inverted).
  const auto r = fsi("run", kSemiCase, {"run.end_time=0.5"}, "fluidpart-semi-q3-long");
  ASSERT_EQ(r.code, 0) << r.output;
  const DiskRun d = read_disk_run(r.dir);
  ASSERT_EQ(d.v.rows(), 100);
  EXPECT_TRUE(d.v.allFinite());
  std::cout << "semi-implicit IFEM, q = 3: mean v_y(0.5 s) = " << d.mean_vy() << " m/s\n";
  EXPECT_LT(d.mean_vy(), 0.0);
}

// At q = 1.5 both pairings are stable and model the same disk; the semi-implicit one carries the
// excess inertia on the grid (rho_bar, spread from the HRZ areas), the plain one on the nodes
// (consistent mass M, lagged by the window). Their mean disk velocities after 0.1 s must agree
// within the plain IFEM's own window error, estimated by halving W (first order:
// |v(W) - v(W/2)| ~ the error of v(W)). Measured: plain -0.0118714 (W), -0.0118481 (W/2),
// semi -0.0118567 (W): difference 1.46e-5 m/s against the bound 2.33e-5 (the difference
// also has a W-independent part from the two spatial representations: 9.5e-6 at W/4).
// Without the mixture density (the solid's excess inertia left out) the semi-implicit disk
// reaches -0.013348 m/s: 1.5e-3 off, so this fails.
TEST(FluidParticipant, IfemSemiImplicitAgreesWithPlainIfemAtOneAndAHalf) {
  const fs::path home = fresh_dir("fluidpart-semi-home2");
  setenv("HOME", home.c_str(), 1);
  const auto plain = fsi("run", kDir / "case_ifem_disk.toml", {}, "fluidpart-semi-plain");
  ASSERT_EQ(plain.code, 0) << plain.output;
  const auto half = fsi("run", kDir / "case_ifem_disk.toml", {"run.window_size=0.0025"},
                        "fluidpart-semi-plain-half");
  ASSERT_EQ(half.code, 0) << half.output;
  const auto semi = fsi(
      "run", kSemiCase,
      {"participants.solid.settings.materials=[{group=\"disk\",model=\"saint-venant-kirchhoff\","
       "density=1.5,youngs_modulus=1.0,poisson_ratio=0.45}]",
       "participants.fluid.settings.body=[{shape=\"gmsh\",geometry=\"disk.geo\",group=\"disk\","
       "mesh_size=0.01,coupling=\"force\",solid_density=1.5}]"},
      "fluidpart-semi-q15");
  ASSERT_EQ(semi.code, 0) << semi.output;
  const double vp = read_disk_run(plain.dir).mean_vy();
  const double vh = read_disk_run(half.dir).mean_vy();
  const double vs = read_disk_run(semi.dir).mean_vy();
  const double bound = std::abs(vp - vh);
  std::cout << "q = 1.5, mean v_y(0.1 s): plain IFEM " << vp << " (W = 0.005), " << vh
            << " (W = 0.0025); semi-implicit " << vs << " (W = 0.005): |difference| "
            << std::abs(vs - vp) << " m/s, bound |v(W) - v(W/2)| = " << bound << "\n";
  EXPECT_LT(vp, 0.0);
  EXPECT_LT(std::abs(vs - vp), bound);
  EXPECT_GT(bound, 0.0);
  EXPECT_LT(bound, 0.01 * std::abs(vp));  // the window error itself is small
}

TEST(FluidParticipant, SolidDensityAndGravityAreChecked) {
  const fs::path home = fresh_dir("fluidpart-semi-home3");
  setenv("HOME", home.c_str(), 1);
  const std::string base = R"(
[fluid]
density = 1.0
kinematic_viscosity = 1.0e-2
gravity = [0.0, -1.0]
[grid]
origin = [0.0, 0.0]
size = [0.4, 0.4]
cells = [32, 32]
[boundary]
west = "periodic"
east = "periodic"
south = "periodic"
north = "periodic"
)";
  const std::string file = (kDir / "semi_errors.toml").string();
  auto expect_error = [&](const std::string& body, const std::string& key, const std::string& what) {
    try {
      read_case(Config::parse(base + body, file), true);
      ADD_FAILURE() << "accepted:\n" << body;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string gmsh = "[[body]]\nshape = \"gmsh\"\ngeometry = \"" + (kDir / "disk.geo").string() +
                           "\"\ngroup = \"disk\"\nmesh_size = 0.01\n";
  expect_error("[[body]]\nshape = \"circle\"\ncenter = [0.2, 0.2]\nradius = 0.05\n"
               "coupling = \"force\"\nsolid_density = 3.0\n",
               "solid_density", "gmsh surface group only");
  expect_error(gmsh + "coupling = \"velocity\"\nsolid_density = 3.0\n", "solid_density",
               "force-coupled body");
  expect_error(gmsh + "coupling = \"force\"\nsolid_density = 0.0\n", "solid_density", "0");
  expect_error(gmsh + "coupling = \"force\"\nsolid_density = -2.0\n", "solid_density", "-2");
  expect_error(gmsh + "coupling = \"force\"\n", "gravity", "solid_density");
  // Accepted: gravity with a solid_density body.
  const CaseSpec ok = read_case(Config::parse(base + gmsh + "coupling = \"force\"\nsolid_density = 3.0\n", file), true);
  ASSERT_EQ(ok.bodies.size(), 1u);
  EXPECT_EQ(ok.bodies[0].solid_density.value_or(0.0), 3.0);
  EXPECT_EQ(ok.gravity[1], -1.0);
}

// `[initial] velocity` is a solution only in a periodic box.
TEST(FluidParticipant, InitialVelocityNeedsAPeriodicBox) {
  const std::string extra = "\n[initial]\nvelocity = [1.0, -2.0]\n";
  const CaseSpec periodic = read_case(fluid_settings(kForceCase, extra), true);
  EXPECT_EQ(periodic.initial_velocity[0], 1.0);
  EXPECT_EQ(periodic.initial_velocity[1], -2.0);
  const auto solver = make_solver(periodic);
  EXPECT_EQ(solver->u().maxCoeff(), 1.0);
  EXPECT_EQ(solver->u().minCoeff(), 1.0);
  EXPECT_EQ(solver->v().minCoeff(), -2.0);
  try {
    read_case(fluid_settings(kCase, extra), true);  // a closed box
    ADD_FAILURE() << "[initial] velocity accepted in a box with walls";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("boundary.west"), std::string::npos) << e.what();
  }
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
