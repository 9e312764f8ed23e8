// Restart of the coupling scheme, in-process (FunctionLink, no processes): a run with
// run.checkpoint_interval = 2 writes checkpoints through the real HDF5 writer; a new scheme and
// new participants restored from one of them (read back from the file) produce exactly, bit for
// bit, the windows the uninterrupted run produced after it: interface values, iteration counts,
// residuals, relaxation factors, quasi-Newton columns. The participants here are stateful (their
// output depends on an integrated state), so a participant restored wrongly, or a coupler that
// lost its predictor or acceleration memory, shows as a difference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "coupler/output/checkpoint.hpp"
#include "coupler/scheme/scheme.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/interfaces/wire.hpp"

using namespace partita;
using namespace partita::coupler;
namespace fs = std::filesystem;

namespace {

constexpr int kPoints = 4;

std::string case_text(const std::string& scheme, const std::string& acceleration) {
  const bool implicit = scheme.find("implicit") != std::string::npos;
  return "[run]\nname = \"linear\"\nwindow_size = 0.1\nend_time = 0.7\ncheckpoint_interval = 2\n"
         "[participants.fluid]\nprogram = \"x\"\nmesh = \"m\"\n"
         "[participants.solid]\nprogram = \"x\"\nmesh = \"m\"\n"
         "[coupling]\nscheme = \"" + scheme + "\"\nfirst = \"fluid\"\nsecond = \"solid\"\n" +
         (implicit ? "max_iterations = 200\n" : "stability_probe = 0\n") +
         "[[coupling.exchange]]\nfield = \"p\"\nfrom = \"fluid\"\nto = \"solid\"\n"
         "[[coupling.exchange]]\nfield = \"a\"\nfrom = \"solid\"\nto = \"fluid\"\n" +
         (implicit ? "[[coupling.convergence]]\nfield = \"a\"\nlimit = 1e-10\n"
                     "[[coupling.convergence]]\nfield = \"p\"\nlimit = 1e-10\n"
                   : "") +
         (acceleration.empty() ? "" : "[coupling.acceleration]\n" + acceleration + "\n");
}

// out = gain * in + offset * (1 + window) + 0.05 sin(in) + 0.01 state; the state integrates the
// input of accepted windows (restored on the checkpoint flags) and is the restart blob.
struct Stateful {
  double gain, offset;
  std::string out_field;
  double state = 0, saved = 0;

  wire::Advance operator()(const wire::Step& s) {
    if (s.flags & wire::kReadCheckpoint) state = saved;
    if (s.flags & wire::kWriteCheckpoint) saved = state;
    wire::Advance a;
    if (s.flags & wire::kSaveState) {
      a.has_state = 1;
      a.state.resize(sizeof state);
      std::memcpy(a.state.data(), &state, sizeof state);
    }
    const auto& in = s.fields.at(0).values;
    std::vector<double> out(kPoints);
    double sum = 0;
    for (int i = 0; i < kPoints; ++i) {
      out[i] = gain * in[i] + offset * (1.0 + static_cast<double>(s.window)) * (1 + 0.1 * i) +
               0.05 * std::sin(in[i]) + 0.01 * state;
      sum += in[i];
    }
    state += 0.1 * sum;
    a.dt = 0.1;
    a.fields.push_back({out_field, 1, out});
    return a;
  }
  void restore(const std::vector<std::uint8_t>& blob) {
    ASSERT_EQ(blob.size(), sizeof state);
    std::memcpy(&state, blob.data(), sizeof state);
    saved = state;
  }
};

struct Recorder : SchemeObserver {
  fs::path dir;
  std::string hash;
  std::vector<WindowRecord> records;
  std::vector<FieldMap> fields;
  std::vector<fs::path> checkpoints;
  void on_window(const WindowRecord& r, const FieldMap& f) override {
    records.push_back(r);
    fields.push_back(f);
  }
  void log(const std::string&) override {}
  void on_checkpoint(const Checkpoint& cp) override {
    CheckpointHeader h;
    h.protocol = wire::kVersion;
    h.case_hash = hash;
    h.case_name = "linear";
    h.window = cp.scheme.window;
    h.time = 0.1 * static_cast<double>(h.window);
    checkpoints.push_back(write_checkpoint(dir, h, cp));
  }
};

std::unique_ptr<Acceleration> acceleration_of(const CaseSpec& spec) {
  return spec.acceleration ? make_acceleration(*spec.acceleration) : nullptr;
}

void same(double a, double b, const std::string& what) {
  if (std::isnan(a)) {
    EXPECT_TRUE(std::isnan(b)) << what;
  } else {
    EXPECT_EQ(a, b) << what;
  }
}

void check_restart(const std::string& scheme, const std::string& acceleration) {
  const CaseSpec spec = parse_case(Config::parse(case_text(scheme, acceleration), "case.toml"));
  const std::map<std::string, Eigen::Index> sizes{{"a", kPoints}, {"p", kPoints}};
  const FieldMap initial{{"a", Eigen::VectorXd::Ones(kPoints)}, {"p", Eigen::VectorXd::Zero(kPoints)}};
  const fs::path dir = fs::temp_directory_path() /
                       ("partita-scheme-restart-" + std::to_string(::getpid()) + "-" + scheme);
  fs::remove_all(dir);

  // The uninterrupted run: 7 windows, checkpoints at the start of windows 2, 4 and 6.
  Stateful fluid{-0.9, 1.0, "p"}, solid{0.6, 0.5, "a"};
  Recorder full;
  full.dir = dir;
  full.hash = coupling_hash(spec);
  {
    FunctionLink lf([&](const wire::Step& s) { return fluid(s); });
    FunctionLink ls([&](const wire::Step& s) { return solid(s); });
    CouplingScheme s(spec, {{"fluid", &lf}, {"solid", &ls}}, sizes, acceleration_of(spec), full);
    s.run(initial);
    s.finish();
  }
  ASSERT_EQ(full.records.size(), 7u);
  ASSERT_EQ(full.checkpoints.size(), 3u);
  EXPECT_EQ(full.checkpoints[1].filename(), "w4.h5");
  EXPECT_FALSE(fs::exists(dir / "w4.h5.tmp"));

  // Restart from w4.h5, as read back from the file.
  CheckpointHeader h;
  const Checkpoint cp = read_checkpoint(full.checkpoints[1], h);
  EXPECT_EQ(h.window, 4u);
  EXPECT_EQ(h.case_hash, coupling_hash(spec));
  ASSERT_EQ(cp.participants.size(), 2u);
  Stateful fluid2{-0.9, 1.0, "p"}, solid2{0.6, 0.5, "a"};
  fluid2.restore(cp.participants.at("fluid"));
  solid2.restore(cp.participants.at("solid"));
  Recorder rest;
  rest.dir = dir / "again";
  rest.hash = full.hash;
  {
    FunctionLink lf([&](const wire::Step& s) { return fluid2(s); });
    FunctionLink ls([&](const wire::Step& s) { return solid2(s); });
    CouplingScheme s(spec, {{"fluid", &lf}, {"solid", &ls}}, sizes, acceleration_of(spec), rest);
    s.restore(cp.scheme);
    s.run({});  // `initial` is ignored after restore()
    s.finish();
    EXPECT_EQ(s.totals().windows, 7u);
    EXPECT_EQ(s.totals().iterations, [&] {
      std::uint64_t n = 0;
      for (const auto& r : full.records) n += static_cast<std::uint64_t>(r.iterations);
      return n;
    }());
  }
  // The restarted run writes the later checkpoint (w6) but not the one it started from.
  ASSERT_EQ(rest.checkpoints.size(), 1u);
  EXPECT_EQ(rest.checkpoints[0].filename(), "w6.h5");
  ASSERT_EQ(rest.records.size(), 3u);
  int iterated = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& a = full.records[4 + k];
    const auto& b = rest.records[k];
    const std::string w = "window " + std::to_string(a.window);
    EXPECT_EQ(a.window, b.window) << w;
    EXPECT_EQ(a.iterations, b.iterations) << w;
    iterated += a.iterations;
    same(a.relaxation, b.relaxation, w + " relaxation");
    EXPECT_EQ(a.columns, b.columns) << w;
    same(a.amplification, b.amplification, w + " amplification");
    ASSERT_EQ(a.residual_history.size(), b.residual_history.size()) << w;
    for (std::size_t i = 0; i < a.residual_history.size(); ++i)
      same(a.residual_history[i], b.residual_history[i], w + " residual " + std::to_string(i));
    for (const auto& f : {"a", "p"}) {
      for (int i = 0; i < kPoints; ++i)
        EXPECT_EQ(full.fields[4 + k].at(f)[i], rest.fields[k].at(f)[i]) << w << " " << f << i;
    }
  }
  EXPECT_DOUBLE_EQ(fluid.state, fluid2.state);
  if (scheme.find("implicit") != std::string::npos) {
    EXPECT_GT(iterated, 3);
  }
  fs::remove_all(dir);
}

}  // namespace

TEST(SchemeRestart, SerialExplicit) { check_restart("serial-explicit", ""); }
TEST(SchemeRestart, SerialImplicitAitken) {
  check_restart("serial-implicit", "kind = \"aitken\"\ninitial_relaxation = 0.3\nreuse_last = true");
}
TEST(SchemeRestart, SerialImplicitIqnIls) {
  check_restart("serial-implicit", "kind = \"iqn-ils\"\ninitial_relaxation = 0.3\nreused_windows = 3");
}
TEST(SchemeRestart, ParallelImplicitIqnIls) {
  check_restart("parallel-implicit", "kind = \"iqn-ils\"\ninitial_relaxation = 0.3\nreused_windows = 3");
}

// A participant that does not answer the SaveState flag stops the run with its name.
TEST(SchemeRestart, ParticipantWithoutStateIsNamed) {
  const CaseSpec spec = parse_case(Config::parse(case_text("serial-implicit", ""), "case.toml"));
  Stateful fluid{-0.5, 1.0, "p"}, solid{0.6, 0.5, "a"};
  Recorder rec;
  rec.dir = fs::temp_directory_path() / ("partita-scheme-restart-nostate-" + std::to_string(::getpid()));
  FunctionLink lf([&](const wire::Step& s) {
    auto a = fluid(s);
    a.has_state = 0;
    a.state.clear();
    return a;
  });
  FunctionLink ls([&](const wire::Step& s) { return solid(s); });
  CouplingScheme s(spec, {{"fluid", &lf}, {"solid", &ls}}, {{"a", kPoints}, {"p", kPoints}},
                   nullptr, rec);
  try {
    s.run({{"a", Eigen::VectorXd::Ones(kPoints)}, {"p", Eigen::VectorXd::Zero(kPoints)}});
    FAIL() << "ran without the fluid's state";
  } catch (const CommunicationError& e) {
    EXPECT_NE(std::string(e.what()).find("participant `fluid` sent no state"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("window 2"), std::string::npos) << e.what();
  }
  fs::remove_all(rec.dir);
}

// A checkpoint of another acceleration kind does not load into this scheme.
TEST(SchemeRestart, StateOfAnotherAccelerationIsRefused) {
  const CaseSpec spec = parse_case(
      Config::parse(case_text("serial-implicit", "kind = \"aitken\""), "case.toml"));
  SchemeState st;
  st.window = 2;
  st.values = {{"a", Eigen::VectorXd::Ones(kPoints)}, {"p", Eigen::VectorXd::Zero(kPoints)}};
  st.predictor = {Eigen::VectorXd::Ones(kPoints)};
  st.scale = Eigen::VectorXd::Ones(kPoints);
  st.acceleration_kind = "iqn-ils";
  Recorder rec;
  FunctionLink l([](const wire::Step&) { return wire::Advance{}; });
  CouplingScheme s(spec, {{"fluid", &l}, {"solid", &l}}, {{"a", kPoints}, {"p", kPoints}},
                   make_acceleration(*spec.acceleration), rec);
  try {
    s.restore(st);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("acceleration `iqn-ils`, but this run uses `aitken`"),
              std::string::npos)
        << e.what();
  }
}
