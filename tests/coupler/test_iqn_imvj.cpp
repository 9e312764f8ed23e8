// IQN-IMVJ on linear maps H(x) = A x + b (test_linear_maps.hpp), whose fixed point and inverse
// Jacobian dx~/dr = A (A - I)^{-1} are known in closed form. Counts are bracketed from both
// sides; observed counts are recorded as test properties (--gtest_output=xml shows them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "coupler/acceleration/iqn_ils.hpp"
#include "coupler/acceleration/iqn_imvj.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "test_linear_maps.hpp"

namespace partita::coupler {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace test;

IqnImvjOptions exact(ImvjRestart restart) {
  IqnImvjOptions o;
  o.filter = QrFilter::none;
  o.restart = restart;
  return o;
}

// The true inverse Jacobian of the x~ form: x~ = A x + b, r = (A - I) x + b, dx~ = A (A - I)^{-1}
// dr.
MatrixXd true_jacobian(const MatrixXd& a) {
  const auto n = a.rows();
  return a * (a - MatrixXd::Identity(n, n)).inverse();
}

const char* label(ImvjRestart r) {
  return r == ImvjRestart::none ? "none" : r == ImvjRestart::zero ? "zero" : "svd";
}

TEST(IqnImvj, FirstWindowIsSolvedInNPlusOneCallsAndLearnsTheJacobian) {
  // J_prev = 0 in the first window: the step is IQN-ILS's, exact after n + 1 calls (iqn_imvj.hpp),
  // and at least n - 1 for n distinct eigenvalues all excited (as for IQN-ILS). At the window's
  // end J V = W with V of rank n fixes J = W V^{-1} = A (A - I)^{-1}. Tolerance: measured
  // 1.1e-14 relative in every mode; 1e-10 leaves four orders for V's conditioning (its last
  // columns are differences at the 1e-10 residual level) on other platforms.
  const int n = 10;
  const LinearMap h = divergent_map(n);
  for (ImvjRestart restart : {ImvjRestart::none, ImvjRestart::zero, ImvjRestart::svd}) {
    IqnImvjOptions o = exact(restart);
    o.chunk = 4;  // no restart within the test
    IqnImvj acc(o);
    const WindowRun run = iterate(acc, h, VectorXd::Zero(n), 1e-10, 50);
    RecordProperty(std::string("calls_") + label(restart), run.calls);
    ASSERT_TRUE(run.converged) << label(restart);
    EXPECT_LE((run.x - h.fixed_point()).norm(), h.inverse_norm() * run.residual * (1 + 1e-8));
    EXPECT_GE(run.calls, n - 1);
    EXPECT_LE(run.calls, n + 1);
    const MatrixXd j = true_jacobian(h.a);
    const double err = (acc.jacobian() - j).norm() / j.norm();
    char text[32];
    std::snprintf(text, sizeof text, "%.2e", err);
    RecordProperty(std::string("jacobian_error_") + label(restart), text);
    EXPECT_LE(err, 1e-10) << label(restart);
    EXPECT_EQ(acc.jacobian_rank(), restart == ImvjRestart::none ? n : run.calls - 1);
  }
}

TEST(IqnImvj, CarriedJacobianMakesLaterWindowsConvergeInOneOrTwoCalls) {
  // Same A, b changing per window (a time-dependent load). After window 0, J is the true inverse
  // Jacobian (previous test), so x^1 = x~^0 - J r^0 is the fixed point: 1 call (2 allowed for
  // rounding). IQN-ILS without reused windows starts from scratch each window: >= n - 1 calls.
  const int n = 10;
  LinearMap h = divergent_map(n);
  const VectorXd b0 = h.b;
  IqnImvj imvj(exact(ImvjRestart::none));
  IqnIlsOptions ils_options;
  ils_options.filter = QrFilter::none;
  ils_options.reused_windows = 0;
  IqnIls ils(ils_options);
  VectorXd xa = VectorXd::Zero(n), xb = VectorXd::Zero(n);
  int later_imvj = 0, later_ils = 0;
  for (int w = 0; w < 5; ++w) {
    h.b = b0 + 0.1 * w * VectorXd::Ones(n);
    const WindowRun a = iterate(imvj, h, xa, 1e-10, 60);
    const WindowRun b = iterate(ils, h, xb, 1e-10, 60);
    RecordProperty("calls_imvj_window" + std::to_string(w), a.calls);
    RecordProperty("calls_ils_window" + std::to_string(w), b.calls);
    ASSERT_TRUE(a.converged && b.converged) << "window " << w;
    EXPECT_LE((a.x - h.fixed_point()).norm(), h.inverse_norm() * a.residual * (1 + 1e-8));
    if (w > 0) {
      EXPECT_GE(a.calls, 1) << w;
      EXPECT_LE(a.calls, 2) << w;
      EXPECT_GE(b.calls, n - 1) << w;
      later_imvj += a.calls;
      later_ils += b.calls;
    }
    xa = a.x;
    xb = b.x;
  }
  EXPECT_LE(later_imvj, 8);
  EXPECT_GE(later_ils, 4 * (n - 1));
}

TEST(IqnImvj, AWrongCarriedJacobianStillGivesNPlusOneCalls) {
  // J_prev learned on one map, then the map changes completely: the secant conditions of the new
  // window override J_prev on span V, so with n columns J is the new map's (iqn_imvj.hpp):
  // at most n + 1 calls. Lower bound 1: J_prev may happen to help, not to harm.
  const int n = 10;
  const LinearMap first = divergent_map(n);
  LinearMap second = first;
  second.a = -0.5 * first.a.transpose();
  second.a(0, 0) -= 1.0;
  IqnImvj acc(exact(ImvjRestart::none));
  ASSERT_TRUE(iterate(acc, first, VectorXd::Zero(n), 1e-10, 50).converged);
  const WindowRun run = iterate(acc, second, VectorXd::Zero(n), 1e-10, 50);
  RecordProperty("calls", run.calls);
  ASSERT_TRUE(run.converged);
  EXPECT_LE((run.x - second.fixed_point()).norm(),
            second.inverse_norm() * run.residual * (1 + 1e-8));
  EXPECT_LE(run.calls, n + 1);
  EXPECT_GE(run.calls, 1);
}

// A map that changes a little every window (A_w = A + 0.03 w E), so every window needs a few
// calls and adds columns, and the restarts are exercised.
struct Drift {
  LinearMap base = divergent_map(10);
  MatrixXd e = MatrixXd::Random(10, 10);
  LinearMap at(int w) const {
    LinearMap h = base;
    h.a += 0.03 * w * e;
    h.b += 0.1 * w * VectorXd::Ones(10);
    return h;
  }
};

struct DriftRun {
  int calls = 0;
  Eigen::Index max_rank = 0;
  Eigen::Index max_rank_after_restart = 0;
  int restarts = 0;
};

DriftRun run_drift(const IqnImvjOptions& o, int windows) {
  std::srand(5);
  const Drift d;
  IqnImvj acc(o);
  VectorXd x = VectorXd::Zero(10);
  DriftRun out;
  for (int w = 0; w < windows; ++w) {
    const LinearMap h = d.at(w);
    const int before = acc.restarts();
    const WindowRun run = iterate(acc, h, x, 1e-10, 60);
    EXPECT_TRUE(run.converged) << "window " << w;
    // Plus the rounding of x* itself (LU of I - A, condition ~1e2: 1e-13 |x*| is ample), which
    // matters when a window converges in one exact step to |r| ~ 1e-15.
    const VectorXd xs = h.fixed_point();
    EXPECT_LE((run.x - xs).norm(),
              h.inverse_norm() * run.residual * (1 + 1e-8) + 1e-13 * xs.norm());
    out.calls += run.calls;
    out.max_rank = std::max(out.max_rank, acc.jacobian_rank());
    if (acc.restarts() > before) {
      out.max_rank_after_restart = std::max(out.max_rank_after_restart, acc.jacobian_rank());
    }
    x = run.x;
  }
  out.restarts = acc.restarts();
  return out;
}

TEST(IqnImvj, RestartsKeepTheMemoryBoundedAndStillConverge) {
  // 12 windows of the drifting map, n = 10, chunk = 3. Memory bounds (iqn_imvj.hpp): zero keeps
  // at most (chunk - 1) windows of columns between windows, each <= n + 1; after an svd restart
  // the rank is at most n (Psi Phi^T is n x n). Iterations: every mode converges every window
  // (run_drift); the dense J (no restart) and svd at full rank keep the most information, so
  // they need the fewest calls; zero, restarting from J = 0, needs more; IQN-ILS without reuse
  // the most. Measured calls over the 12 windows: dense 92, svd 92, svd at rank 3 101, zero
  // 101, IQN-ILS without reuse 132; the brackets are the orderings, not the values.
  const int windows = 12;
  IqnImvjOptions o;
  o.chunk = 3;
  o.filter_limit = 1e-3;
  o.restart = ImvjRestart::none;
  const DriftRun dense = run_drift(o, windows);
  o.restart = ImvjRestart::zero;
  const DriftRun zero = run_drift(o, windows);
  o.restart = ImvjRestart::svd;
  const DriftRun svd = run_drift(o, windows);
  o.svd_max_rank = 3;
  const DriftRun svd3 = run_drift(o, windows);
  for (const auto& [name, r] :
       {std::pair{"dense", dense}, {"zero", zero}, {"svd", svd}, {"svd_rank3", svd3}}) {
    RecordProperty(std::string("calls_") + name, r.calls);
    RecordProperty(std::string("max_rank_") + name, static_cast<int>(r.max_rank));
    RecordProperty(std::string("restarts_") + name, r.restarts);
  }
  EXPECT_EQ(dense.restarts, 0);
  EXPECT_EQ(dense.max_rank, 10);
  EXPECT_GE(zero.restarts, 2);
  EXPECT_LE(zero.max_rank, (o.chunk - 1) * 11);
  EXPECT_EQ(zero.max_rank_after_restart, 0);
  EXPECT_GE(svd.restarts, 2);
  EXPECT_GT(svd.max_rank, 10);                // columns accumulate beyond n between restarts ...
  EXPECT_LE(svd.max_rank_after_restart, 10);  // ... and the SVD folds them back to rank <= n
  EXPECT_LE(svd3.max_rank_after_restart, 3);
  EXPECT_LE(svd3.max_rank, 3 + (o.chunk - 1) * 11);

  std::srand(5);
  const Drift d;
  IqnIlsOptions ils_options;
  ils_options.reused_windows = 0;
  ils_options.filter_limit = 1e-3;
  IqnIls ils(ils_options);
  VectorXd x = VectorXd::Zero(10);
  int ils_calls = 0;
  for (int w = 0; w < windows; ++w) {
    const WindowRun run = iterate(ils, d.at(w), x, 1e-10, 60);
    ASSERT_TRUE(run.converged);
    ils_calls += run.calls;
    x = run.x;
  }
  RecordProperty("calls_ils_no_reuse", ils_calls);
  EXPECT_LT(dense.calls, zero.calls);
  EXPECT_LT(svd.calls, zero.calls);
  EXPECT_LT(zero.calls, ils_calls);
}

TEST(IqnImvj, FullRankSvdRestartReproducesTheDenseJacobian) {
  // One window, then an svd restart (chunk = 1) with a truncation far below the singular values
  // of A (A - I)^{-1} (all >= ~0.1 here): the truncated SVD is J itself, to rounding in the QR
  // and SVD (~1e-15 |J|; 1e-12 allowed).
  const int n = 10;
  const LinearMap h = divergent_map(n);
  IqnImvj dense(exact(ImvjRestart::none));
  IqnImvjOptions o = exact(ImvjRestart::svd);
  o.chunk = 1;
  o.svd_truncation = 1e-12;
  IqnImvj svd(o);
  ASSERT_TRUE(iterate(dense, h, VectorXd::Zero(n), 1e-10, 50).converged);
  ASSERT_TRUE(iterate(svd, h, VectorXd::Zero(n), 1e-10, 50).converged);
  EXPECT_EQ(svd.restarts(), 1);
  EXPECT_EQ(svd.jacobian_rank(), n);
  const MatrixXd jd = dense.jacobian();
  EXPECT_LE((svd.jacobian() - jd).norm(), 1e-12 * jd.norm());
}

TEST(IqnImvj, RelaxationOnlyWithoutJacobianAndColumns) {
  // First call of the first window: constant relaxation. First call of the second window: the
  // carried J (NaN relaxation, 0 columns). After an RS-0 restart (chunk = 1): relaxation again.
  const int n = 4;
  const LinearMap h = divergent_map(n);
  for (ImvjRestart restart : {ImvjRestart::none, ImvjRestart::zero}) {
    IqnImvjOptions o;
    o.initial_relaxation = 0.3;
    o.restart = restart;
    o.chunk = 1;
    IqnImvj acc(o);
    acc.start_window();
    const VectorXd x0 = VectorXd::Zero(n);
    const VectorXd y0 = h(x0);
    const VectorXd x1 = acc.accelerate(x0, y0);
    EXPECT_LE((x1 - (x0 + 0.3 * (y0 - x0))).norm(), 1e-15 * y0.norm());
    EXPECT_DOUBLE_EQ(acc.relaxation(), 0.3);
    acc.accelerate(x1, h(x1));
    EXPECT_TRUE(std::isnan(acc.relaxation()));
    EXPECT_EQ(acc.columns(), 1);
    acc.end_window();
    acc.start_window();
    acc.accelerate(x1, h(x1));
    EXPECT_EQ(acc.columns(), 0);
    if (restart == ImvjRestart::none) {
      EXPECT_TRUE(std::isnan(acc.relaxation())) << "the carried J makes the step";
    } else {
      EXPECT_DOUBLE_EQ(acc.relaxation(), 0.3) << "J was dropped by the restart";
    }
  }
}

TEST(IqnImvj, LateScalingFactorKeepsTheUnscaledJacobian) {
  // Block `q` outputs zeros in window 0 (a field not yet active) while its input moves, so its
  // factor (scaling = "value") is set only in window 1 and the carried J, stored in scaled
  // variables, has to be converted. The unscaled J must not change by that: before and after
  // the conversion equal to rounding (1e-14 relative). Without the conversion the q columns of
  // J would change by the new factor (|H(x)_q| = 50 here).
  IqnImvjOptions o;
  o.restart = ImvjRestart::none;
  IqnImvj acc(o);
  acc.initialize({{"p", 0, 2}, {"q", 2, 2}});
  acc.start_window();
  VectorXd x(4);
  x << 1, 2, 3, 4;
  for (int k = 0; k < 3; ++k) {
    VectorXd y(4);
    y << 0.5 * x[0] - x[3] + 1, 0.2 * x[1] + x[2], 0, 0;
    x = acc.accelerate(x, y);
  }
  acc.end_window();
  ASSERT_EQ(acc.save().at("scale_set")[1], 0.0) << "q must not have its factor yet";
  const MatrixXd before = acc.jacobian();
  ASSERT_GT(before.rightCols(2).norm(), 1e-3 * before.norm()) << "q columns must matter";
  acc.start_window();
  VectorXd y(4);
  y << 1, 2, 30, 40;
  acc.accelerate(x, y);
  const MatrixXd after = acc.jacobian();
  EXPECT_LE((after - before).norm(), 1e-14 * before.norm());
}

TEST(IqnImvj, StackedFieldsOfDifferentMagnitudeCarryTheScaledJacobian) {
  // A force block (~1e5) and a displacement block (~1e-3) stacked, H(x) = D A_hat D^{-1} x + D b
  // with A_hat of order-1 entries (as IQN-ILS's block-scaling test). Scaled, the first window is
  // the order-1 problem: n + 1 calls at most, n - 1 at least. The second window (another b)
  // uses the carried J, stored in the scaled variables and applied unscaled: 1 or 2 calls, which
  // it would not be if the scaling of J were wrong by the 1e8 ratio of the blocks.
  const int m = 5, n = 2 * m;
  MatrixXd a_hat = MatrixXd::Zero(n, n);
  a_hat.topLeftCorner(m, m) = divergent_map(m).a;
  a_hat.bottomRightCorner(m, m) = divergent_map(m).a.transpose();
  std::srand(23);
  a_hat.bottomLeftCorner(m, m) = 0.5 * MatrixXd::Random(m, m);
  VectorXd d(n);
  d << VectorXd::Constant(m, 1e5), VectorXd::Constant(m, 1e-3);
  for (ImvjRestart restart : {ImvjRestart::none, ImvjRestart::svd}) {
    IqnImvjOptions o = exact(restart);
    IqnImvj acc(o);
    acc.initialize({{"force", 0, m}, {"displacement", m, m}});
    VectorXd x = VectorXd::Zero(n);
    for (int w = 0; w < 2; ++w) {
      const VectorXd b_hat = VectorXd::LinSpaced(n, 1.0, 3.0) + 0.2 * w * VectorXd::Ones(n);
      const VectorXd xs_hat = (MatrixXd::Identity(n, n) - a_hat).fullPivLu().solve(b_hat);
      const VectorXd xs = d.asDiagonal() * xs_hat;
      // Converged when each block's residual is below 1e-8 of that block of x*.
      const auto h = [&](const VectorXd& v) -> VectorXd {
        return d.asDiagonal() * (a_hat * d.cwiseInverse().asDiagonal() * v + b_hat);
      };
      acc.start_window();
      int calls = 0;
      for (; calls < 40; ++calls) {
        const VectorXd y = h(x);
        const VectorXd r = y - x;
        if (r.head(m).norm() <= 1e-8 * xs.head(m).norm() &&
            r.tail(m).norm() <= 1e-8 * xs.tail(m).norm()) {
          break;
        }
        x = acc.accelerate(x, y);
      }
      acc.end_window();
      RecordProperty(std::string("calls_") + label(restart) + "_window" + std::to_string(w), calls);
      EXPECT_LE((x - xs).tail(m).norm(), 1e-6 * xs.tail(m).norm()) << label(restart) << w;
      EXPECT_LE((x - xs).head(m).norm(), 1e-6 * xs.head(m).norm()) << label(restart) << w;
      if (w == 0) {
        EXPECT_GE(calls, n - 1) << label(restart);
        EXPECT_LE(calls, n + 1) << label(restart);
      } else {
        EXPECT_GE(calls, 1) << label(restart);
        EXPECT_LE(calls, 2) << label(restart);
      }
    }
  }
}

TEST(IqnImvj, DenseJacobianAboveTheLimitIsRefusedNamingTheKey) {
  IqnImvjOptions o;
  o.restart = ImvjRestart::none;
  IqnImvj acc(o);
  try {
    acc.initialize({{"pressure", 0, IqnImvj::kMaxDenseSize + 1}});
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("`coupling.acceleration.iqn-imvj.restart = \"svd\"`"), std::string::npos)
        << what;
    EXPECT_NE(what.find("the limit is 2500"), std::string::npos) << what;
  }
  o.restart = ImvjRestart::svd;
  IqnImvj low_rank(o);
  EXPECT_NO_THROW(low_rank.initialize({{"pressure", 0, IqnImvj::kMaxDenseSize + 1}}));
}

// ---------------------------------------------------------------------------------------------
// Case keys

std::string config_error(const std::string& body) {
  try {
    const Config root = Config::parse("[coupling.acceleration]\n" + body, "case.toml");
    make_acceleration(root.table("coupling").table("acceleration"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(IqnImvjFactory, BuildsWithEveryRestartMode) {
  for (const std::string body :
       {"kind = \"iqn-imvj\"", "kind = \"iqn-imvj\"\nrestart = \"none\"",
        "kind = \"iqn-imvj\"\nrestart = \"zero\"\nchunk = 4",
        "kind = \"iqn-imvj\"\nrestart = \"svd\"\nchunk = 2\nsvd_truncation = 1e-3\n"
        "svd_max_rank = 20\nmax_columns = 30\nfilter = \"qr1\"\nfilter_limit = 1e-8\n"
        "scaling = \"residual\"\ninitial_relaxation = 0.1"}) {
    const Config root = Config::parse("[coupling.acceleration]\n" + body, "case.toml");
    EXPECT_EQ(make_acceleration(root.table("coupling").table("acceleration"))->name(), "iqn-imvj")
        << body;
  }
  EXPECT_EQ(config_error("kind = \"iqn-ils\"\n[coupling.acceleration.iqn-imvj]\nrestart = \"svd\""),
            "");
}

TEST(IqnImvjFactory, UnknownRestartModeListsTheAcceptedOnes) {
  const std::string what = config_error("kind = \"iqn-imvj\"\nrestart = \"rs-svd\"\n");
  EXPECT_NE(what.find("`coupling.acceleration.restart` = \"rs-svd\""), std::string::npos) << what;
  EXPECT_NE(what.find("Accepted values: `none`, `zero`, `svd`"), std::string::npos) << what;
}

TEST(IqnImvjFactory, BadChunkAndKeysTheRestartModeIgnores) {
  std::string what = config_error("kind = \"iqn-imvj\"\nchunk = 0\n");
  EXPECT_NE(what.find("`coupling.acceleration.chunk` = 0"), std::string::npos) << what;
  EXPECT_NE(what.find("[1, 10000]"), std::string::npos) << what;
  what = config_error("kind = \"iqn-imvj\"\nchunk = 2.5\n");
  EXPECT_NE(what.find("chunk"), std::string::npos) << what;
  what = config_error("kind = \"iqn-imvj\"\nrestart = \"none\"\nchunk = 4\n");
  EXPECT_NE(what.find("`coupling.acceleration.chunk`"), std::string::npos) << what;
  EXPECT_NE(what.find("has no effect with restart = \"none\""), std::string::npos) << what;
  what = config_error("kind = \"iqn-imvj\"\nrestart = \"zero\"\nsvd_truncation = 1e-3\n");
  EXPECT_NE(what.find("applies to restart = \"svd\""), std::string::npos) << what;
  what = config_error("kind = \"iqn-imvj\"\nsvd_truncation = 1\n");
  EXPECT_NE(what.find("(0, 1)"), std::string::npos) << what;
  // A sub-table of the kind not in use is validated too.
  what = config_error("kind = \"aitken\"\n[coupling.acceleration.iqn-imvj]\nchunk = -1\n");
  EXPECT_NE(what.find("`coupling.acceleration.iqn-imvj.chunk` = -1"), std::string::npos) << what;
  // reused_windows is IQN-ILS's; IMVJ carries its Jacobian instead.
  what = config_error("kind = \"iqn-imvj\"\nreused_windows = 2\n");
  EXPECT_NE(what.find("is a key of kind = `iqn-ils`"), std::string::npos) << what;
  // A key of both quasi-Newton kinds under aitken names both.
  what = config_error("kind = \"aitken\"\nfilter = \"qr2\"\n");
  EXPECT_NE(what.find("kind = `iqn-ils` and kind = `iqn-imvj`"), std::string::npos) << what;
}

}  // namespace
}  // namespace partita::coupler
