// Coupling schemes against closed forms, in-process (FunctionLink), no ZeroMQ.
//
// Model problem: two "participants" with linear responses per window n,
//   first:  p = K a + f_n          second: a = M p + g
// with K, M diagonal (n_pts entries), so the serial Gauss-Seidel map a -> M(K a + f) + g has
// eigenvalues lambda_i = M_i K_i and the exact interface solution a* = (M f + g) / (1 - M K).
// Each participant also integrates a state s += dt * input, saved and restored on the
// checkpoint flags: its final value checks that the scheme's flags are right.
#include <gtest/gtest.h>

#include <cmath>

#include "coupler/scheme/scheme.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"

using namespace partita;
using namespace partita::coupler;

namespace {

constexpr int kPoints = 4;

std::string case_text(const std::string& scheme, const std::string& extra = "") {
  return "[run]\nname = \"linear\"\nwindow_size = 0.1\nend_time = 0.5\n"
         "[participants.fluid]\nprogram = \"x\"\nmesh = \"m\"\n"
         "[participants.solid]\nprogram = \"x\"\nmesh = \"m\"\n"
         "[coupling]\nscheme = \"" +
         scheme + "\"\nfirst = \"fluid\"\nsecond = \"solid\"\n" +
         (scheme.find("implicit") != std::string::npos &&
                  extra.find("max_iterations") == std::string::npos
              ? "max_iterations = 200\n"
              : "") +
         extra +
         "\n[[coupling.exchange]]\nfield = \"p\"\nfrom = \"fluid\"\nto = \"solid\"\n"
         "[[coupling.exchange]]\nfield = \"a\"\nfrom = \"solid\"\nto = \"fluid\"\n" +
         (scheme.find("implicit") != std::string::npos
              ? "[[coupling.convergence]]\nfield = \"a\"\nlimit = 1e-12\n"
                "[[coupling.convergence]]\nfield = \"p\"\nlimit = 1e-12\n"
              : "");
}

struct LinearParticipant {
  Eigen::VectorXd gain, offset;  // out = gain .* in + offset(window)
  double offset_rate = 1.0;      // offset grows with the window index
  std::string out_field, in_field;
  double state = 0, saved = 0;
  int solves = 0;
  bool poison = false;  // return NaN

  wire::Advance operator()(const wire::Step& s) {
    if (s.flags & wire::kReadCheckpoint) state = saved;
    if (s.flags & wire::kWriteCheckpoint) saved = state;
    Eigen::Map<const Eigen::VectorXd> in(s.fields.at(0).values.data(), kPoints);
    Eigen::VectorXd out = gain.cwiseProduct(in) + offset * (1.0 + offset_rate * s.window);
    if (poison && s.window == 2) out[1] = std::nan("");
    state += 0.1 * in.sum();
    ++solves;
    wire::Advance a;
    a.dt = 0.1;
    a.fields.push_back({out_field, 1, std::vector<double>(out.data(), out.data() + kPoints)});
    return a;
  }
};

class Recorder : public SchemeObserver {
 public:
  void on_window(const WindowRecord& r, const FieldMap& f) override {
    records.push_back(r);
    a.push_back(f.at("a"));
    p.push_back(f.at("p"));
  }
  void log(const std::string& line) override { logs.push_back(line); }
  std::vector<WindowRecord> records;
  std::vector<Eigen::VectorXd> a, p;
  std::vector<std::string> logs;
};

struct Fixture {
  explicit Fixture(const std::string& scheme, double k, double m, const std::string& extra = "")
      : spec(parse_case(Config::parse(case_text(scheme, extra), "case.toml"))) {
    fluid.gain = Eigen::VectorXd::Constant(kPoints, k);
    fluid.offset = Eigen::VectorXd::LinSpaced(kPoints, 1.0, 2.0);
    fluid.out_field = "p";
    solid.gain = Eigen::VectorXd::Constant(kPoints, m);
    solid.offset = Eigen::VectorXd::Constant(kPoints, 0.5);
    solid.offset_rate = 0.0;
    solid.out_field = "a";
  }
  void run(std::unique_ptr<Acceleration> acc = nullptr) {
    FunctionLink lf([this](const wire::Step& s) { return fluid(s); });
    FunctionLink ls([this](const wire::Step& s) { return solid(s); });
    CouplingScheme scheme(spec, {{"fluid", &lf}, {"solid", &ls}}, {{"a", kPoints}, {"p", kPoints}},
                          std::move(acc), recorder);
    scheme.run({{"a", Eigen::VectorXd::Ones(kPoints)}, {"p", Eigen::VectorXd::Zero(kPoints)}});
    totals = scheme.totals();
  }
  Eigen::VectorXd exact_a(std::uint64_t n) const {
    const Eigen::VectorXd f = fluid.offset * (1.0 + fluid.offset_rate * n);
    return (solid.gain.cwiseProduct(f) + solid.offset)
        .cwiseQuotient(Eigen::VectorXd::Ones(kPoints) - solid.gain.cwiseProduct(fluid.gain));
  }
  CaseSpec spec;
  LinearParticipant fluid, solid;
  Recorder recorder;
  SchemeTotals totals;
};

}  // namespace

TEST(SerialImplicit, ConvergesToExactInterfaceSolutionEachWindow) {
  // lambda = -0.4: plain Gauss-Seidel contracts. Constant predictor: every window starts from
  // the last one's solution, so the iteration count is that of the map alone.
  Fixture fx("serial-implicit", 0.5, -0.8, "predictor = \"constant\"");
  fx.run();
  ASSERT_EQ(fx.recorder.a.size(), 5u);
  for (std::uint64_t n = 0; n < 5; ++n) {
    EXPECT_LT((fx.recorder.a[n] - fx.exact_a(n)).norm(), 1e-10) << "window " << n;
    // Iterations: the error falls by |lambda| = 0.4 per pass from a relative start e0 between
    // 0.1 (later windows) and 4 (window 0, a = 1 against a* ~ -0.5): log(1e-12/e0)/log(0.4)
    // is 28 to 33 passes, plus one for the field `p`, whose measure lags a pass behind.
    EXPECT_GE(fx.recorder.records[n].iterations, 27) << "window " << n;
    EXPECT_LE(fx.recorder.records[n].iterations, 34) << "window " << n;
    EXPECT_TRUE(fx.recorder.records[n].converged);
    // Amplification estimate: power-iteration ratio of a diagonal map with equal eigenvalues
    // is exactly |lambda|.
    EXPECT_NEAR(fx.recorder.records[n].amplification, 0.4, 1e-6) << "window " << n;
  }
  // Checkpoint flags: the state integrates only the converged inputs of each window.
  double expected_fluid = 0;
  for (std::uint64_t n = 0; n < 5; ++n) expected_fluid += 0.1 * fx.exact_a(n).sum();
  EXPECT_NEAR(fx.fluid.state, expected_fluid, 1e-9);
}

TEST(ParallelImplicit, ConvergesToSameSolution) {
  // Jacobi on the stacked (a, p): eigenvalues +-sqrt(M K); |.| = sqrt(0.4) = 0.63.
  Fixture fx("parallel-implicit", 0.5, -0.8, "predictor = \"constant\"");
  fx.run();
  for (std::uint64_t n = 0; n < 5; ++n) {
    EXPECT_LT((fx.recorder.a[n] - fx.exact_a(n)).norm(), 1e-10) << "window " << n;
    // log(1e-12)/log(0.632) = 60 iterations (both participants solve in each).
    EXPECT_GE(fx.recorder.records[n].iterations, 45);
    EXPECT_LE(fx.recorder.records[n].iterations, 66);
  }
}

TEST(SerialImplicit, LinearPredictorIsExactForSolutionsLinearInTime) {
  // The forcing grows linearly with the window index, so from window 2 on the linear predictor
  // 2 a^n - a^{n-1} is the exact solution: the first pass already has a round-off residual and
  // the second confirms the first participant's field.
  Fixture fx("serial-implicit", 0.5, -0.8);
  fx.run();
  for (std::uint64_t n = 2; n < 5; ++n) EXPECT_EQ(fx.recorder.records[n].iterations, 2);
  Fixture slow("serial-implicit", 0.5, -0.8, "predictor = \"constant\"");
  slow.run();
  EXPECT_GT(slow.totals.iterations, fx.totals.iterations + 60);
}

TEST(SerialExplicit, OnePassPerWindowMatchesRecurrence) {
  Fixture fx("serial-explicit", 0.5, -0.8, "stability_probe = 0");
  fx.run();
  // a^{n+1} = M (K a^n + f_n) + g, a^0 = 1.
  Eigen::VectorXd a = Eigen::VectorXd::Ones(kPoints);
  for (std::uint64_t n = 0; n < 5; ++n) {
    a = fx.solid.gain.cwiseProduct(fx.fluid.gain.cwiseProduct(a) +
                                   fx.fluid.offset * (1.0 + fx.fluid.offset_rate * n)) +
        fx.solid.offset;
    EXPECT_LT((fx.recorder.a[n] - a).norm(), 1e-14) << "window " << n;
    EXPECT_EQ(fx.recorder.records[n].iterations, 1);
  }
  EXPECT_EQ(fx.fluid.solves, 5);
}

TEST(SerialExplicit, StabilityProbeWarnsWhenUnstableAndLeavesResultsUnchanged) {
  Fixture probed("serial-explicit", 2.0, -1.5, "stability_probe = 4");  // lambda = -3
  probed.run();
  Fixture plain("serial-explicit", 2.0, -1.5, "stability_probe = 0");
  plain.run();
  EXPECT_NEAR(probed.totals.probe_amplification, 3.0, 1e-6);
  ASSERT_FALSE(probed.recorder.logs.empty());
  EXPECT_NE(probed.recorder.logs[0].find("WARNING: stability probe"), std::string::npos);
  EXPECT_NE(probed.recorder.logs[0].find("unstable"), std::string::npos);
  for (std::size_t n = 0; n < 5; ++n) {
    EXPECT_LT((probed.recorder.a[n] - plain.recorder.a[n]).norm(), 1e-12) << "window " << n;
  }
  // The participants' own state is restored after the probe too.
  EXPECT_NEAR(probed.fluid.state, plain.fluid.state, 1e-12);

  Fixture stable("serial-explicit", 0.5, -0.4, "stability_probe = 4");  // lambda = -0.2
  stable.run();
  EXPECT_NEAR(stable.totals.probe_amplification, 0.2, 1e-6);
  EXPECT_NE(stable.recorder.logs[0].find("stable here"), std::string::npos);

  // Between 1/4 (the tube's explicit bound) and 1 (a one-window lag's) the probe cannot tell:
  // a warning that says "may be", not "is", unstable.
  Fixture between("serial-explicit", 1.0, -0.5, "stability_probe = 4");  // lambda = -0.5
  between.run();
  EXPECT_NEAR(between.totals.probe_amplification, 0.5, 1e-6);
  EXPECT_NE(between.recorder.logs[0].find("WARNING: stability probe"), std::string::npos);
  EXPECT_NE(between.recorder.logs[0].find("may be unstable"), std::string::npos);
  EXPECT_EQ(between.recorder.logs[0].find("is unstable"), std::string::npos);
  EXPECT_NE(probed.recorder.logs[0].find("is unstable"), std::string::npos);  // lambda = -3
}

// The probe must find an unstable mode the start-up response does not excite: here point 0 has
// lambda = -3 but its first pass returns exactly its input (offsets chosen so), so the response
// h0 - x0 has no component there. The power iteration the probe first used, started from that
// response, read the other points' 0.1 and said "stable"; Arnoldi from a start vector with a
// pseudo-random part finds the 3 (the map is diagonal, so its Ritz value is exact).
TEST(SerialExplicit, StabilityProbeFindsAModeTheStartUpResponseMisses) {
  Fixture fx("serial-explicit", 0.5, -0.2, "stability_probe = 3");
  fx.fluid.gain[0] = 2.0;
  fx.solid.gain[0] = -1.5;
  fx.solid.offset[0] = 5.5;  // a' = -1.5 (2 * 1 + 1) + 5.5 = 1 = a at point 0
  fx.run();
  EXPECT_NEAR(fx.totals.probe_amplification, 3.0, 1e-6);
  EXPECT_NE(fx.recorder.logs[0].find("is unstable"), std::string::npos) << fx.recorder.logs[0];
}

// Explicit runs that diverge stop with the added-mass message once the interface changes sign
// from window to window and its change grows (the watch of scheme.cpp), instead of running on
// until a participant fails; stable and smoothly growing runs are left alone.
TEST(SerialExplicit, AnOscillatingGrowingInterfaceStopsTheRunAsAddedMassDivergence) {
  Fixture fx("serial-explicit", 1.0, -1.5, "stability_probe = 0");  // lambda = -1.5
  fx.spec.end_time = 3.0;
  fx.spec.windows = 30;
  try {
    fx.run();
    FAIL() << "expected the explicit run to be stopped";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("explicit coupling diverged in window"), std::string::npos) << msg;
    EXPECT_NE(msg.find("added-mass instability of serial-explicit"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-fold over them (1.5 per window)"), std::string::npos) << msg;  // |lambda|
    EXPECT_NE(msg.find("serial-implicit"), std::string::npos) << msg;
  }
  // Accepted windows before the stop are recorded: 2 to start the differences, 8 to watch.
  EXPECT_GE(fx.recorder.records.size(), 10u);
  EXPECT_LT(fx.recorder.records.size(), 20u);
  // explicit_divergence = "warn": said once, and the run goes on to its end.
  Fixture warned("serial-explicit", 1.0, -1.5,
                 "stability_probe = 0\nexplicit_divergence = \"warn\"");
  warned.spec.end_time = 3.0;
  warned.spec.windows = 30;
  EXPECT_NO_THROW(warned.run());
  EXPECT_EQ(warned.recorder.records.size(), 30u);
  int warnings = 0;
  for (const auto& l : warned.recorder.logs)
    warnings += l.find("WARNING: explicit coupling diverged") != std::string::npos;
  EXPECT_EQ(warnings, 1);
  // lambda = -0.4 oscillates too, but decays: it runs to the end.
  Fixture stable("serial-explicit", 0.5, -0.8, "stability_probe = 0");
  stable.spec.end_time = 3.0;
  stable.spec.windows = 30;
  EXPECT_NO_THROW(stable.run());
  EXPECT_EQ(stable.recorder.records.size(), 30u);
  // lambda = +0.9 with an offset growing 40 % a window: the interface grows 20-fold in 8
  // windows, but smoothly (no sign change): it runs to the end.
  Fixture smooth("serial-explicit", 0.9, 1.0, "stability_probe = 0");
  smooth.fluid.offset_rate = 0.0;
  smooth.spec.end_time = 3.0;
  smooth.spec.windows = 30;
  EXPECT_NO_THROW(smooth.run());
  EXPECT_EQ(smooth.recorder.records.size(), 30u);
}

TEST(SerialImplicit, UnstableMapWithoutAccelerationIsReportedAsDiverged) {
  Fixture fx("serial-implicit", 2.0, -1.5);  // lambda = -3: plain iteration grows 3x per pass
  try {
    fx.run();
    FAIL() << "expected divergence";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("coupling diverged in window 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("grew by a factor"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Residual history"), std::string::npos) << msg;
    EXPECT_NE(msg.find("estimated amplification 3"), std::string::npos) << msg;
  }
}

TEST(SerialImplicit, NonFiniteValueNamesParticipantFieldAndWindow) {
  Fixture fx("serial-implicit", 0.5, -0.8);
  fx.fluid.poison = true;
  try {
    fx.run();
    FAIL() << "expected an error";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("participant `fluid` returned a non-finite value in `p` (window 2"),
              std::string::npos)
        << msg;
  }
}

TEST(SerialImplicit, MaxIterationsStopsOrContinuesAsTheCaseSays) {
  Fixture stop("serial-implicit", 0.5, -0.8, "max_iterations = 3");  // "stop" is the default
  try {
    stop.run();
    FAIL() << "expected an error";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("window 0 did not converge in max_iterations = 3"),
              std::string::npos)
        << e.what();
  }
  Fixture go("serial-implicit", 0.5, -0.8,
             "max_iterations = 3\non_max_iterations = \"continue\"");
  go.run();
  EXPECT_EQ(go.totals.windows_not_converged, 5u);
  EXPECT_EQ(go.totals.windows, 5u);
  EXPECT_FALSE(go.recorder.records[0].converged);
  EXPECT_NE(go.recorder.logs.at(0).find("WARNING: window 0 did not converge"), std::string::npos);
}
