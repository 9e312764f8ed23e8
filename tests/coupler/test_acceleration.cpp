// Acceleration of the interface fixed-point iteration, tested on linear maps H(x) = A x + b whose
// fixed point x* = (I - A)^{-1} b is known. Every test asserts the root and brackets the number
// of accelerate() calls from both sides, so neither divergence nor false convergence passes.
// Observed counts are recorded as test properties (--gtest_output=xml shows them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>

#include "coupler/acceleration/acceleration.hpp"
#include "coupler/acceleration/aitken.hpp"
#include "coupler/acceleration/constant.hpp"
#include "coupler/acceleration/iqn_ils.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "test_linear_maps.hpp"

namespace partita::coupler {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace test;

IqnIlsOptions iqn_exact() {
  IqnIlsOptions o;
  o.filter = QrFilter::none;
  o.reused_windows = 0;
  return o;
}

// ---------------------------------------------------------------------------------------------
// none / constant

TEST(ConstantRelaxation, NoneOnContractionFollowsTheSpectralRadius) {
  // Symmetric A with eigenvalues in [-0.5, 0.5]: plain iteration, e^{k+1} = A e^k, rate 0.5.
  // |r^k| <= 0.5^k |r^0| (A normal), and with r^0 having the fraction f of the dominant modes
  // |r^k| >= f 0.5^k |r^0|. So the calls lie in [log(tol/f)/log 0.5, log(tol)/log 0.5].
  const int n = 8;
  VectorXd lambda(n);
  lambda << 0.5, -0.5, 0.3, -0.2, 0.1, 0.0, -0.4, 0.45;
  MatrixXd q;
  LinearMap h{symmetric_with_eigenvalues(lambda, 3, &q), VectorXd::LinSpaced(n, 1.0, 2.0)};
  const VectorXd xs = h.fixed_point();
  // Every mode excited; r^0 = (A - I) e^0 has modal weights lambda_i - 1, and the two modes with
  // |lambda| = 0.5 hold the fraction f = |(-0.5, 1.5)| / |lambda - 1| of |r^0|.
  const VectorXd e0 = q * VectorXd::Ones(n);
  ConstantRelaxation acc(1.0, "none");
  const double tol = 1e-8;
  const WindowRun run = iterate(acc, h, xs + e0, tol, 200);
  RecordProperty("calls", run.calls);
  ASSERT_TRUE(run.converged);
  EXPECT_LE((run.x - xs).norm(), h.inverse_norm() * run.residual * (1 + 1e-8));
  EXPECT_LE((run.x - xs).norm(), 1e-6 * xs.norm());
  const double f = std::sqrt(0.25 + 2.25) / (lambda.array() - 1.0).matrix().norm();
  EXPECT_GE(run.calls, std::floor(std::log(tol / f) / std::log(0.5)));
  EXPECT_LE(run.calls, std::ceil(std::log(tol) / std::log(0.5)));
  EXPECT_DOUBLE_EQ(acc.relaxation(), 1.0);
  EXPECT_EQ(acc.name(), "none");
}

TEST(ConstantRelaxation, StabilizesADivergentMapAtThePredictedRate) {
  // Eigenvalues of A in [-1.4, 0.2]: the plain iteration diverges (|-1.4| > 1). With omega = 0.5
  // the error factor per mode is 1 - omega (1 - lambda) in [-0.2, 0.6], rate rho = 0.6, so the
  // count is log(tol)/log(rho), less the head start of the modes that decay faster.
  const int n = 6;
  VectorXd lambda(n);
  lambda << -1.4, -1.0, -0.5, 0.0, 0.1, 0.2;
  MatrixXd q;
  LinearMap h{symmetric_with_eigenvalues(lambda, 5, &q), VectorXd::Constant(n, 1.0)};
  const VectorXd xs = h.fixed_point();
  const VectorXd e0 = q * VectorXd::Ones(n);
  const double tol = 1e-10;

  ConstantRelaxation plain(1.0, "none");
  EXPECT_FALSE(iterate(plain, h, xs + e0, tol, 60).converged);

  ConstantRelaxation acc(0.5, "constant");
  const WindowRun run = iterate(acc, h, xs + e0, tol, 200);
  RecordProperty("calls", run.calls);
  ASSERT_TRUE(run.converged);
  EXPECT_LE((run.x - xs).norm(), h.inverse_norm() * run.residual * (1 + 1e-8));
  // r^0 = (A - I) e^0 has modal weights (lambda_i - 1); the rate-0.6 mode (lambda = 0.2) holds
  // the fraction f = 0.8 / |lambda - 1| of |r^0|: calls in [log(tol/f), log(tol)] / log(0.6),
  // i.e. log(tol)/log(0.6) = 45.1 minus at most log(f)/log(0.6) = 3.1.
  const double f = 0.8 / (lambda.array() - 1.0).matrix().norm();
  EXPECT_GE(run.calls, std::floor(std::log(tol / f) / std::log(0.6)));
  EXPECT_LE(run.calls, std::ceil(std::log(tol) / std::log(0.6)));
  EXPECT_DOUBLE_EQ(acc.relaxation(), 0.5);
}

// ---------------------------------------------------------------------------------------------
// Aitken

TEST(Aitken, ScalarLinearMapIsExactAfterTwoCalls) {
  // In 1D omega_1 = 1/(1 - a) exactly (secant; see aitken.hpp), so x^2 = x*. With a = -3,
  // omega_1 = 0.25, inside the safeguard bounds. Two calls: exactly 2 (x^1 is not x* since
  // omega_0 = 0.5 != 0.25).
  LinearMap h{MatrixXd::Constant(1, 1, -3.0), VectorXd::Constant(1, 2.0)};
  const VectorXd xs = h.fixed_point();  // 0.5
  AitkenRelaxation acc(AitkenOptions{});
  const WindowRun run = iterate(acc, h, VectorXd::Constant(1, 10.0), 1e-12, 20);
  RecordProperty("calls", run.calls);
  ASSERT_TRUE(run.converged);
  EXPECT_EQ(run.calls, 2);
  EXPECT_NEAR(run.x[0], xs[0], 1e-12);
  EXPECT_NEAR(acc.relaxation(), 0.25, 1e-12);
  EXPECT_EQ(acc.safeguard_activations(), 0);
}

TEST(Aitken, ConvergesOnADivergentSymmetricMapFasterThanBestConstant) {
  // B = I - A symmetric positive definite with eigenvalues in [0.8, 2.4] (A in [-1.4, 0.2]):
  // omega_k = r^T B r / |B r|^2 stays in [1/2.4, 1/0.8], the safeguard never acts. Best constant
  // omega = 2/(0.8 + 2.4) gives rate 0.5 (log(1e-10)/log(0.5) = 33 calls); Aitken adapts the
  // step per iteration and must at least do as well.
  const int n = 6;
  VectorXd lambda(n);
  lambda << -1.4, -1.0, -0.5, 0.0, 0.1, 0.2;
  MatrixXd q;
  LinearMap h{symmetric_with_eigenvalues(lambda, 5, &q), VectorXd::Constant(n, 1.0)};
  const VectorXd xs = h.fixed_point();
  AitkenRelaxation acc(AitkenOptions{});
  const WindowRun run = iterate(acc, h, xs + q * VectorXd::Ones(n), 1e-10, 200);
  RecordProperty("calls", run.calls);
  ASSERT_TRUE(run.converged);
  EXPECT_LE((run.x - xs).norm(), h.inverse_norm() * run.residual * (1 + 1e-8));
  EXPECT_GE(run.calls, n);  // a scalar step cannot resolve n distinct modes in fewer calls
  EXPECT_LE(run.calls, 34);
  EXPECT_EQ(acc.safeguard_activations(), 0);
}

TEST(Aitken, SafeguardKeepsTheIterationProgressing) {
  // Two fields: x_1 follows the scalar map a x_1 + c with a = -99 (strong added mass: omega* =
  // 1/(1 - a) = 0.01), and the second output carries an alternating perturbation s_k = (-1)^k eta
  // that does not respond to x (a sloshing mode of a sub-iterated solver, noise above the
  // tolerance). With eta >> omega (1 - a) |r_1| the difference r^k - r^{k-1} is dominated by
  // the +-2 eta jump, and r^{k-1}.(r^k - r^{k-1}) ~ -2 eta^2, |r^k - r^{k-1}|^2 ~ 4 eta^2, so
  //   omega_k ~ -omega_{k-1} (-2 eta^2) / (4 eta^2) = omega_{k-1} / 2.
  // Plain Aitken halves omega every call: the steps form a convergent series, x_1 freezes short
  // of x_1* (here at ~0.3 of the initial error). With |omega| >= 1e-3 the x_1 error keeps
  // shrinking by 1 - 1e-3 (1 - a) = 0.9 per call: 199 calls leave 0.5 * 0.9^199 ~ 4e-10.
  const double a = -99.0;
  const double c = 100.0;  // x_1* = c / (1 - a) = 1
  const double eta = 1e4;
  auto run = [&](double min_relaxation, double max_relaxation, double* omega_min_seen) {
    AitkenOptions o;
    o.initial_relaxation = 0.005;  // stable first step: 1 - 0.005 * 100 = 0.5
    o.min_relaxation = min_relaxation;
    o.max_relaxation = max_relaxation;
    AitkenRelaxation acc(o);
    acc.start_window();
    VectorXd x = VectorXd::Zero(2);
    *omega_min_seen = 1.0;
    for (int k = 0; k < 200; ++k) {
      VectorXd y(2);
      y << a * x[0] + c, (k % 2 ? -eta : eta);
      x = acc.accelerate(x, y);
      *omega_min_seen = std::min(*omega_min_seen, std::abs(acc.relaxation()));
    }
    return std::abs(x[0] - 1.0);
  };
  double plain_omega = 0.0;
  const double plain_error = run(0.0, std::numeric_limits<double>::infinity(), &plain_omega);
  EXPECT_GT(plain_error, 0.1);    // stalled: 0.5 * prod(1 - 100 omega_k) ~ 0.3
  EXPECT_LT(plain_omega, 1e-30);  // 0.005 / 2^199

  double safe_omega = 0.0;
  const double safe_error = run(1e-3, 2.0, &safe_omega);
  RecordProperty("plain_error", std::to_string(plain_error));
  RecordProperty("safe_error", std::to_string(safe_error));
  EXPECT_GE(safe_omega, 1e-3);
  EXPECT_LT(safe_error, 1e-8);
  EXPECT_GT(safe_error, 1e-14);  // progress at the bounded rate 0.9, not a secant jump to x_1*
}

TEST(Aitken, ReuseLastStartsTheNextWindowWithTheLastOmega) {
  // Scalar a = -3: window 1 ends with omega = 0.25 = 1/(1 - a). Starting window 2 with it makes
  // x^1 exact: one call instead of two.
  LinearMap h{MatrixXd::Constant(1, 1, -3.0), VectorXd::Constant(1, 2.0)};
  for (bool reuse : {false, true}) {
    AitkenOptions o;
    o.reuse_last = reuse;
    AitkenRelaxation acc(o);
    EXPECT_EQ(iterate(acc, h, VectorXd::Constant(1, 10.0), 1e-12, 20).calls, 2);
    h.b[0] = 3.0;
    const WindowRun second = iterate(acc, h, VectorXd::Constant(1, 10.0), 1e-12, 20);
    ASSERT_TRUE(second.converged);
    EXPECT_EQ(second.calls, reuse ? 1 : 2);
    h.b[0] = 2.0;
  }
}

// ---------------------------------------------------------------------------------------------
// IQN-ILS

TEST(IqnIls, DivergentLinearMapIsSolvedInNPlusOneCalls) {
  // Exact after n + 1 calls on an n-dimensional linear map (iqn_ils.hpp); the n eigenvalues are
  // distinct and r^0 excites them all, so the residual polynomial of degree j < n cannot vanish
  // on all of them: fewer than n - 1 calls cannot reach 1e-10 (observed: n or n + 1).
  const int n = 10;
  const LinearMap h = divergent_map(n);
  const VectorXd xs = h.fixed_point();
  const VectorXd x0 = VectorXd::Zero(n);

  ConstantRelaxation plain(1.0, "none");
  EXPECT_FALSE(iterate(plain, h, x0, 1e-10, 50).converged);

  IqnIls acc(iqn_exact());
  const WindowRun run = iterate(acc, h, x0, 1e-10, 50);
  RecordProperty("calls", run.calls);
  ASSERT_TRUE(run.converged);
  EXPECT_LE((run.x - xs).norm(), h.inverse_norm() * run.residual * (1 + 1e-8));
  EXPECT_LE((run.x - xs).norm(), 1e-8 * xs.norm());
  EXPECT_GE(run.calls, n - 1);
  EXPECT_LE(run.calls, n + 1);
  EXPECT_TRUE(std::isnan(acc.relaxation()));
  EXPECT_GE(acc.columns(), n - 2);
  EXPECT_LE(acc.columns(), n);
}

TEST(IqnIls, DefaultOptionsSolveTheDivergentMap) {
  // The default filter (qr2, 1e-2) may drop nearly dependent Krylov columns, which costs calls
  // but not the root: bracket [n - 1, 3 n].
  const int n = 10;
  const LinearMap h = divergent_map(n);
  const VectorXd xs = h.fixed_point();
  IqnIls acc(IqnIlsOptions{});
  const WindowRun run = iterate(acc, h, VectorXd::Zero(n), 1e-10, 100);
  RecordProperty("calls", run.calls);
  ASSERT_TRUE(run.converged);
  EXPECT_LE((run.x - xs).norm(), h.inverse_norm() * run.residual * (1 + 1e-8));
  EXPECT_GE(run.calls, n - 1);
  EXPECT_LE(run.calls, 3 * n);
}

TEST(IqnIls, FirstCallIsConstantRelaxation) {
  const LinearMap h = divergent_map(4);
  IqnIlsOptions o;
  o.initial_relaxation = 0.3;
  IqnIls acc(o);
  acc.start_window();
  const VectorXd x0 = VectorXd::Zero(4);
  const VectorXd y0 = h(x0);
  const VectorXd x1 = acc.accelerate(x0, y0);
  EXPECT_LE((x1 - (x0 + 0.3 * (y0 - x0))).norm(), 1e-15 * y0.norm());
  EXPECT_DOUBLE_EQ(acc.relaxation(), 0.3);
  EXPECT_EQ(acc.columns(), 0);
  acc.accelerate(x1, h(x1));
  EXPECT_TRUE(std::isnan(acc.relaxation()));
  EXPECT_EQ(acc.columns(), 1);
}

TEST(IqnIls, ReusedWindowsCutTheIterationsOfLaterWindows) {
  // Same A, a different b per window (a slowly changing load). The columns (V, W) = ((A - I) D,
  // A D) do not depend on b, so after window 1 has collected n independent columns the first
  // least-squares step of each later window is exact: 1 call (2 allowed for rounding and the
  // filter). Without reuse every window starts from scratch: >= n - 1 calls as above.
  const int n = 10;
  LinearMap h = divergent_map(n);
  const VectorXd b0 = h.b;
  for (int reuse : {0, 3}) {
    IqnIlsOptions o;
    o.reused_windows = reuse;
    o.filter = QrFilter::qr2;
    o.filter_limit = 1e-8;
    IqnIls acc(o);
    VectorXd x = VectorXd::Zero(n);
    int later_calls = 0;
    for (int w = 0; w < 5; ++w) {
      h.b = b0 + 0.1 * w * VectorXd::Ones(n);
      const WindowRun run = iterate(acc, h, x, 1e-10, 60);
      RecordProperty("calls_reuse" + std::to_string(reuse) + "_window" + std::to_string(w),
                     run.calls);
      ASSERT_TRUE(run.converged) << "reuse " << reuse << ", window " << w;
      EXPECT_LE((run.x - h.fixed_point()).norm(), h.inverse_norm() * run.residual * (1 + 1e-8));
      if (w == 0) {
        EXPECT_GE(run.calls, n - 1);
        EXPECT_LE(run.calls, n + 1);
      } else if (reuse == 0) {
        EXPECT_GE(run.calls, n - 1) << "window " << w;
        later_calls += run.calls;
      } else {
        EXPECT_GE(run.calls, 1) << "window " << w;
        EXPECT_LE(run.calls, 2) << "window " << w;
        later_calls += run.calls;
      }
      x = run.x;
    }
    if (reuse == 0) {
      EXPECT_GE(later_calls, 4 * (n - 1));
    } else {
      EXPECT_LE(later_calls, 8);
    }
  }
}

TEST(IqnIls, MaxColumnsCapsTheHistory) {
  const int n = 10;
  const LinearMap h = divergent_map(n);
  IqnIlsOptions o = iqn_exact();
  o.max_columns = 3;
  IqnIls acc(o);
  acc.start_window();
  VectorXd x = VectorXd::Zero(n);
  for (int k = 0; k < 8; ++k) {
    x = acc.accelerate(x, h(x));
    EXPECT_LE(acc.columns(), 3);
  }
  EXPECT_EQ(acc.columns(), 3);
}

TEST(IqnIls, FilterDropsNearlyDependentColumns) {
  // A crafted sequence with x^k = 0, so r^k = H(x^k) = y^k. At the third call the columns are
  // y2 - y1 = (1, 1e-9, 0) and y2 - y0 = (2, 1e-9, 0): the second one's new direction has
  // |R_22| = 1e-9 / sqrt(5), a fraction 2e-10 of |v_2| and of |V|_F. Both filters at 1e-6 drop it;
  // without a filter it stays (2e-10 is above the rank guard 100 eps = 2.2e-14).
  const int n = 3;
  for (QrFilter filter : {QrFilter::qr1, QrFilter::qr2, QrFilter::none}) {
    IqnIlsOptions o;
    o.filter = filter;
    o.filter_limit = 1e-6;
    o.reused_windows = 0;
    IqnIls acc(o);
    acc.start_window();
    VectorXd y0(n), y1(n), y2(n);
    y0 << 0, 0, 0;
    y1 << 1, 0, 0;
    y2 << 2, 1e-9, 0;
    const VectorXd x = VectorXd::Zero(n);
    acc.accelerate(x, y0);
    acc.accelerate(x, y1);
    const VectorXd x3 = acc.accelerate(x, y2);
    EXPECT_TRUE(x3.allFinite());
    if (filter == QrFilter::none) {
      EXPECT_EQ(acc.columns(), 2);
      EXPECT_EQ(acc.filtered_columns(), 0);
    } else {
      EXPECT_EQ(acc.columns(), 1);
      EXPECT_EQ(acc.filtered_columns(), 1);
    }
  }
}

TEST(IqnIls, FilteredClusteredSpectrumStaysFiniteAndConverges) {
  // Eigenvalues in two clusters of width ~1e-8 around 0.5 and -2: the Krylov space is
  // 2-dimensional to that level, so after two columns every further column adds a direction
  // that is a small fraction of its length, and the tolerance 1e-10 is below the cluster width,
  // so such columns are needed and offered. qr2 (default limit 1e-2) must drop some (observed:
  // one), keep the basis small and still converge: bracket [4, n + 1] calls, from "two clusters
  // of nonzero width need more than the 3 calls of two exact eigenvalues" and the exactness
  // bound; observed 6.
  const int n = 12;
  VectorXd lambda(n);
  for (int i = 0; i < n; ++i) lambda[i] = (i % 2 ? -2.0 : 0.5) + 1e-9 * i;
  MatrixXd q;
  LinearMap h{symmetric_with_eigenvalues(lambda, 17, &q), VectorXd::LinSpaced(n, 0.0, 1.0)};
  const VectorXd xs = h.fixed_point();
  IqnIls acc(IqnIlsOptions{});
  acc.start_window();
  VectorXd x = VectorXd::Zero(n);
  int calls = 0;
  int max_columns_used = 0;
  for (; calls < 30; ++calls) {
    const VectorXd y = h(x);
    if ((y - x).norm() <= 1e-10 * xs.norm()) break;
    x = acc.accelerate(x, y);
    ASSERT_TRUE(x.allFinite());
    max_columns_used = std::max(max_columns_used, acc.columns());
  }
  EXPECT_LE((x - xs).norm(), 1e-8 * xs.norm());
  RecordProperty("calls", calls);
  EXPECT_GE(calls, 4);
  EXPECT_LE(calls, n + 1);
  EXPECT_GE(acc.filtered_columns(), 1);
  EXPECT_LE(max_columns_used, n / 2);
}

// Two fields of magnitude 1e5 (a force, block 0) and 1e-3 (a displacement, block 1):
// H(x) = D A_hat D^{-1} x + D b_hat with D = diag(1e5 I, 1e-3 I) and A_hat = [[A_1, 0],
// [C, A_2]], each A_i a divergent map of order-1 entries; the force does not see the
// displacement, so a displacement error is invisible in the force rows. In the variables x / D
// the map is A_hat. Convergence is measured per block relative to the block's magnitude,
// as a coupling scheme does.
struct Stacked {
  LinearMap h;
  std::vector<FieldBlock> blocks;
  VectorXd xs;
};

Stacked stacked_problem(int m) {
  const int n = 2 * m;
  LinearMap hat{MatrixXd::Zero(n, n), VectorXd::LinSpaced(n, 1.0, 3.0)};
  hat.a.topLeftCorner(m, m) = divergent_map(m).a;
  hat.a.bottomRightCorner(m, m) = divergent_map(m).a.transpose();
  std::srand(23);
  hat.a.bottomLeftCorner(m, m) = 0.5 * MatrixXd::Random(m, m);
  VectorXd d(n);
  d << VectorXd::Constant(m, 1e5), VectorXd::Constant(m, 1e-3);
  LinearMap h{d.asDiagonal() * hat.a * d.cwiseInverse().asDiagonal(), d.asDiagonal() * hat.b};
  // x* = D x_hat*: solving with the unscaled I - A (entries up to 1e16 apart) would lose digits.
  return {h, {{"force", 0, m}, {"displacement", m, m}}, d.asDiagonal() * hat.fixed_point()};
}

int stacked_calls(const Stacked& p, const IqnIlsOptions& o, VectorXd* x_out) {
  IqnIls acc(o);
  acc.initialize(p.blocks);
  acc.start_window();
  const auto m = p.blocks[0].size;
  VectorXd x = VectorXd::Zero(2 * m);
  int calls = 0;
  for (; calls < 60; ++calls) {
    const VectorXd y = p.h(x);
    const VectorXd r = y - x;
    bool done = true;
    for (const auto& b : p.blocks) {
      done = done &&
             r.segment(b.offset, b.size).norm() <= 1e-8 * p.xs.segment(b.offset, b.size).norm();
    }
    if (done) break;
    x = acc.accelerate(x, y);
    if (!x.allFinite()) break;
  }
  *x_out = x;
  return calls;
}

TEST(IqnIls, BlockScalingMakesStackedFieldsOfDifferentMagnitudeConverge) {
  // Scaled, the problem is the order-1 map A_hat: <= n + 1 calls (exactness; the filters see
  // comparable entries). Unscaled, a column whose new direction lies in the displacement block
  // has |R_ii| ~ 1e-3 while |V|_F ~ 1e5: qr1 (1e-6 |V|_F) drops every such column and the
  // displacement is never solved (no convergence in 60 calls). qr2 compares with the column's
  // own length, and the newest columns, taken once the force has converged, are displacement
  // dominated, so it survives without scaling, at no better count (observed 12 against 11).
  const int m = 5;
  const Stacked p = stacked_problem(m);
  for (QrFilter filter : {QrFilter::qr2, QrFilter::qr1}) {
    IqnIlsOptions o;
    o.filter = filter;
    o.filter_limit = filter == QrFilter::qr2 ? 1e-2 : 1e-6;
    o.reused_windows = 0;
    const std::string f = filter == QrFilter::qr2 ? "qr2" : "qr1";
    int scaled_calls = 0;
    for (BlockScaling scaling : {BlockScaling::value, BlockScaling::residual}) {
      o.scaling = scaling;
      VectorXd x;
      const int calls = stacked_calls(p, o, &x);
      scaled_calls = std::max(scaled_calls, calls);
      RecordProperty("calls_" + f + (scaling == BlockScaling::value ? "_value" : "_residual"),
                     calls);
      EXPECT_GE(calls, 2 * m - 1) << f;
      EXPECT_LE(calls, 2 * m + 1) << f;
      for (const auto& b : p.blocks) {
        EXPECT_LE((x - p.xs).segment(b.offset, b.size).norm(),
                  1e-6 * p.xs.segment(b.offset, b.size).norm())
            << f << " " << b.name;
      }
    }
    o.scaling = BlockScaling::none;
    VectorXd x;
    const int unscaled = stacked_calls(p, o, &x);
    RecordProperty("calls_" + f + "_unscaled", unscaled);
    if (filter == QrFilter::qr1) {
      EXPECT_EQ(unscaled, 60) << "qr1 without scaling should not converge";
    } else {
      EXPECT_GE(unscaled, scaled_calls);
    }
  }
}

TEST(IqnIls, NonFiniteInputIsAnErrorWithDiagnostics) {
  IqnIls acc(IqnIlsOptions{});
  acc.initialize({{"force", 0, 2}, {"displacement", 2, 2}});
  acc.start_window();
  VectorXd y = VectorXd::Ones(4);
  y[3] = std::numeric_limits<double>::quiet_NaN();
  try {
    acc.accelerate(VectorXd::Zero(4), y);
    FAIL() << "no exception";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("`displacement` at entry 1"), std::string::npos) << what;
    // The first window is window 0, as in coupling.csv and the scheme's messages.
    EXPECT_NE(what.find("window 0, iteration 0"), std::string::npos) << what;
  }
}

// ---------------------------------------------------------------------------------------------
// Factory

std::string config_error(const std::string& text) {
  try {
    const Config root = Config::parse(text, "case.toml");
    make_acceleration(root.table("coupling").table("acceleration"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Factory, BuildsEachKind) {
  const auto make = [](const std::string& body) {
    const Config root = Config::parse("[coupling.acceleration]\n" + body, "case.toml");
    return make_acceleration(root.table("coupling").table("acceleration"));
  };
  EXPECT_EQ(make("kind = \"none\"")->name(), "none");
  EXPECT_DOUBLE_EQ(make("kind = \"constant\"\nrelaxation = 0.4")->relaxation(), 0.4);
  EXPECT_EQ(make("kind = \"aitken\"\ninitial_relaxation = 1\nreuse_last = true")->name(), "aitken");
  EXPECT_EQ(make("kind = \"iqn-ils\"\nmax_columns = 20\nreused_windows = 0\nfilter = \"qr1\"\n"
                 "filter_limit = 1e-8\nscaling = \"residual\"")
                ->name(),
            "iqn-ils");
}

TEST(Factory, MisspelledKindListsTheKindsAndTheNearest) {
  const std::string what = config_error("[coupling.acceleration]\nkind = \"aitkn\"\n");
  EXPECT_NE(what.find("case.toml:2"), std::string::npos) << what;
  EXPECT_NE(what.find("`coupling.acceleration.kind`"), std::string::npos) << what;
  EXPECT_NE(what.find("\"aitkn\""), std::string::npos) << what;
  EXPECT_NE(what.find("`none`, `constant`, `aitken`, `iqn-ils`"), std::string::npos) << what;
  EXPECT_NE(what.find("Did you mean `aitken`?"), std::string::npos) << what;
}

TEST(Factory, RelaxationOutOfRange) {
  const std::string what =
      config_error("[coupling.acceleration]\nkind = \"constant\"\nrelaxation = 2.5\n");
  EXPECT_NE(what.find("`coupling.acceleration.relaxation` = 2.5"), std::string::npos) << what;
  EXPECT_NE(what.find("(0, 2)"), std::string::npos) << what;
  EXPECT_NE(config_error("[coupling.acceleration]\nkind = \"constant\"\n").find("relaxation"),
            std::string::npos);
  EXPECT_NE(config_error("[coupling.acceleration]\nkind = \"aitken\"\ninitial_relaxation = 0\n")
                .find("(0, 1]"),
            std::string::npos);
  EXPECT_NE(config_error("[coupling.acceleration]\nkind = \"iqn-ils\"\nmax_columns = 0\n")
                .find("[1, 10000]"),
            std::string::npos);
  EXPECT_NE(config_error("[coupling.acceleration]\nkind = \"iqn-ils\"\nreused_windows = -1\n")
                .find("[0, 10000]"),
            std::string::npos);
  EXPECT_NE(config_error("[coupling.acceleration]\nkind = \"iqn-ils\"\nfilter = \"qr3\"\n")
                .find("Accepted values: `qr1`, `qr2`, `none`"),
            std::string::npos);
  EXPECT_NE(config_error("[coupling.acceleration]\nkind = \"aitken\"\nmin_relaxation = 0.5\n"
                         "max_relaxation = 0.1\n")
                .find("min_relaxation <= max_relaxation"),
            std::string::npos);
}

TEST(Factory, KeysOfAnotherKindOrMisspelledKeysAreErrors) {
  std::string what = config_error("[coupling.acceleration]\nkind = \"aitken\"\nmax_columns = 10\n");
  EXPECT_NE(what.find("a key of kind = `iqn-ils`"), std::string::npos) << what;
  EXPECT_NE(what.find("`kind`, `initial_relaxation`, `min_relaxation`, `max_relaxation`, "
                      "`reuse_last`"),
            std::string::npos)
      << what;
  what = config_error("[coupling.acceleration]\nkind = \"iqn-ils\"\nreused_window = 2\n");
  EXPECT_NE(what.find("Did you mean `reused_windows`?"), std::string::npos) << what;
  EXPECT_NE(what.find("kind = `iqn-ils`"), std::string::npos) << what;
}

}  // namespace
}  // namespace partita::coupler
