// Restart of the accelerations: the memory saved between two windows, loaded into a fresh
// object of the same kind and options, continues bit for bit as the original would have. Each
// test runs windows of a mildly nonlinear fixed-point problem H(x) = A x + b_n + 0.05 sin(x) (b changes per window, as
// a time-dependent load does), saves after window `cut`, and compares every later iterate of
// the original and the restored object with ==, not with a tolerance: restart must not change
// the result at all. The refusals name the entry that is missing or has the wrong size.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>

#include "coupler/acceleration/acceleration.hpp"
#include "coupler/acceleration/aitken.hpp"
#include "coupler/acceleration/constant.hpp"
#include "coupler/acceleration/iqn_ils.hpp"
#include "coupler/acceleration/iqn_imvj.hpp"
#include "partita/common/error.hpp"

namespace partita::coupler {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kSize = 6;

// A non-symmetric contraction-free map (spectral radius > 1 for plain iteration): acceleration
// is what makes it converge, so the memory matters.
MatrixXd matrix() {
  MatrixXd a(kSize, kSize);
  for (int i = 0; i < kSize; ++i)
    for (int j = 0; j < kSize; ++j) a(i, j) = 0.3 * std::sin(1.0 + i + 2.0 * j) - (i == j ? 1.5 : 0);
  return a;
}

std::vector<FieldBlock> blocks() { return {{"p", 0, 2}, {"q", 2, kSize - 2}}; }

// One window: up to `calls` accelerate() calls from x; returns every iterate, appends the
// relaxation and column count reported after the window.
std::vector<VectorXd> window(Acceleration& acc, int n, VectorXd& x, std::vector<double>& report) {
  static const MatrixXd a = matrix();
  VectorXd b(kSize);
  for (int i = 0; i < kSize; ++i) b[i] = 1.0 + 0.1 * n + 0.05 * i;
  std::vector<VectorXd> iterates;
  acc.start_window();
  for (int k = 0; k < 12; ++k) {
    const VectorXd h = a * x + b + 0.05 * x.array().sin().matrix();  // mildly nonlinear
    if ((h - x).norm() < 1e-10 * h.norm()) break;
    x = acc.accelerate(x, h);
    iterates.push_back(x);
  }
  acc.end_window();
  report.push_back(acc.relaxation());
  report.push_back(acc.columns());
  return iterates;
}

void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i])) {
      EXPECT_TRUE(std::isnan(b[i])) << i;
    } else {
      EXPECT_EQ(a[i], b[i]) << i;
    }
  }
}

// Runs `total` windows with `original`; after `cut` of them saves, loads into `restored`, and
// runs the rest with both; everything after the cut must agree exactly.
void check_round_trip(Acceleration& original, Acceleration& restored, int cut, int total) {
  original.initialize(blocks());
  restored.initialize(blocks());
  VectorXd x = VectorXd::Zero(kSize);
  std::vector<double> report_a, report_b;
  for (int n = 0; n < cut; ++n) window(original, n, x, report_a);
  const SavedState saved = original.save();
  restored.load(saved);
  // A load does not depend on the object it came from: saving the restored one gives the same.
  ASSERT_EQ(restored.save().size(), saved.size());
  for (const auto& [key, v] : saved) expect_same_bits(v, restored.save().at(key));
  report_a.clear();
  VectorXd xa = x, xb = x;
  int iterates = 0;
  for (int n = cut; n < total; ++n) {
    const auto ia = window(original, n, xa, report_a);
    const auto ib = window(restored, n, xb, report_b);
    ASSERT_EQ(ia.size(), ib.size()) << "window " << n;
    for (std::size_t k = 0; k < ia.size(); ++k) {
      for (int i = 0; i < kSize; ++i) ASSERT_EQ(ia[k][i], ib[k][i]) << "window " << n << " it " << k;
    }
    iterates += static_cast<int>(ia.size());
  }
  expect_same_bits(report_a, report_b);
  EXPECT_GT(iterates, total - cut);  // the windows after the cut did iterate
}

TEST(AccelerationState, IqnIlsContinuesBitForBitWithReusedColumns) {
  IqnIlsOptions o;
  o.reused_windows = 3;
  o.max_columns = 20;
  o.initial_relaxation = 0.1;
  IqnIls a(o), b(o);
  check_round_trip(a, b, 4, 9);
  // The memory was not empty: columns of earlier windows were reused after the cut.
  const SavedState s = a.save();
  EXPECT_GE(s.at("reused_windows")[0], 1.0);
}

TEST(AccelerationState, IqnIlsResidualScalingAndQr1) {
  IqnIlsOptions o;
  o.reused_windows = 2;
  o.scaling = BlockScaling::residual;
  o.filter = QrFilter::qr1;
  o.initial_relaxation = 0.2;
  IqnIls a(o), b(o);
  check_round_trip(a, b, 3, 7);
}

TEST(AccelerationState, IqnIlsBeforeAnyWindow) {
  IqnIls a({}), b({});
  check_round_trip(a, b, 0, 3);
}

TEST(AccelerationState, IqnImvjDenseJacobianContinuesBitForBit) {
  IqnImvjOptions o;
  o.restart = ImvjRestart::none;
  o.initial_relaxation = 0.1;
  IqnImvj a(o), b(o);
  check_round_trip(a, b, 4, 9);
  EXPECT_EQ(a.save().at("dense")[0], 1.0);
  EXPECT_EQ(a.save().at("jacobian").size(), static_cast<std::size_t>(kSize * kSize));
}

TEST(AccelerationState, IqnImvjRestartModesContinueBitForBit) {
  // chunk = 2: restarts fall before and after the cut, and the cut lands inside a chunk.
  for (ImvjRestart restart : {ImvjRestart::zero, ImvjRestart::svd}) {
    IqnImvjOptions o;
    o.restart = restart;
    o.chunk = 2;
    o.initial_relaxation = 0.1;
    o.scaling = BlockScaling::residual;
    o.filter = QrFilter::qr1;
    IqnImvj a(o), b(o);
    check_round_trip(a, b, 3, 9);
    EXPECT_GE(a.restarts(), 2);
  }
}

TEST(AccelerationState, IqnImvjBeforeAnyWindow) {
  IqnImvj a({}), b({});
  check_round_trip(a, b, 0, 3);
}

TEST(AccelerationState, IqnImvjStateOfAnotherRestartModeIsRefused) {
  IqnImvjOptions o;
  o.restart = ImvjRestart::none;
  IqnImvj a(o);
  a.initialize(blocks());
  VectorXd x = VectorXd::Zero(kSize);
  std::vector<double> report;
  for (int n = 0; n < 2; ++n) window(a, n, x, report);
  o.restart = ImvjRestart::svd;
  IqnImvj b(o);
  b.initialize(blocks());
  try {
    b.load(a.save());
    FAIL() << "loaded a dense Jacobian into restart = svd";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("restart is not \"none\""), std::string::npos) << e.what();
  }
  SavedState s = a.save();
  s.at("jacobian").pop_back();
  IqnImvj c({.restart = ImvjRestart::none});
  c.initialize(blocks());
  try {
    c.load(s);
    FAIL() << "loaded a truncated Jacobian";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("`jacobian` has"), std::string::npos) << e.what();
  }
}

TEST(AccelerationState, AitkenContinuesBitForBitWithReuseLast) {
  AitkenOptions o;
  o.reuse_last = true;
  o.initial_relaxation = 0.1;
  AitkenRelaxation a(o), b(o);
  check_round_trip(a, b, 3, 8);
  EXPECT_TRUE(std::isfinite(a.save().at("omega_last_window")[0]));
}

TEST(AccelerationState, AitkenWithoutReuse) {
  AitkenOptions o;
  o.initial_relaxation = 0.1;
  AitkenRelaxation a(o), b(o);
  check_round_trip(a, b, 2, 5);
}

TEST(AccelerationState, ConstantRelaxation) {
  ConstantRelaxation a(0.3, "constant"), b(0.3, "constant");
  check_round_trip(a, b, 2, 4);
}

TEST(AccelerationState, MissingEntryIsNamed) {
  IqnIlsOptions o;
  o.reused_windows = 3;
  IqnIls a(o);
  a.initialize(blocks());
  VectorXd x = VectorXd::Zero(kSize);
  std::vector<double> report;
  for (int n = 0; n < 3; ++n) window(a, n, x, report);
  SavedState s = a.save();
  s.erase("scale");
  IqnIls b(o);
  b.initialize(blocks());
  try {
    b.load(s);
    FAIL() << "loaded a state without `scale`";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("iqn-ils acceleration state: entry `scale` is missing"),
              std::string::npos)
        << e.what();
  }
}

TEST(AccelerationState, WrongSizeIsNamed) {
  IqnIlsOptions o;
  IqnIls a(o);
  a.initialize(blocks());
  VectorXd x = VectorXd::Zero(kSize);
  std::vector<double> report;
  for (int n = 0; n < 2; ++n) window(a, n, x, report);
  SavedState s = a.save();
  s.at("history.0.v").pop_back();
  IqnIls b(o);
  b.initialize(blocks());
  EXPECT_THROW(
      {
        try {
          b.load(s);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("`history.0.v` has"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
}

TEST(AccelerationState, AitkenStateIntoIqnIlsIsRefused) {
  AitkenRelaxation a({});
  IqnIls b({});
  b.initialize(blocks());
  EXPECT_THROW(b.load(a.save()), Error);
}

TEST(AccelerationState, MoreReusedWindowsThanTheOptionsAllowIsRefused) {
  IqnIlsOptions o;
  o.reused_windows = 4;
  IqnIls a(o);
  a.initialize(blocks());
  VectorXd x = VectorXd::Zero(kSize);
  std::vector<double> report;
  for (int n = 0; n < 5; ++n) window(a, n, x, report);
  ASSERT_GE(a.save().at("reused_windows")[0], 2.0);
  o.reused_windows = 1;
  IqnIls b(o);
  b.initialize(blocks());
  EXPECT_THROW(b.load(a.save()), Error);
}

}  // namespace
}  // namespace partita::coupler
