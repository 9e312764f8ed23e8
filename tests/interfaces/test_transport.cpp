// Participant <-> Hub in one process (participants on threads) over ipc:// in a private folder:
// handshake, iterations with checkpoint flags, finalize, and the errors a user meets on the way.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <exception>
#include <thread>

#include "coupler/transport/hub.hpp"
#include "partita/interfaces/participant.hpp"
#include "test_support.hpp"

namespace w = partita::wire;
using partita::Participant;
using partita::coupler::Hub;
using partita::test::LogSink;
using partita::test::TempDir;

namespace {

constexpr double kWindow = 0.1;                          // s
const std::vector<double> kTube = {0.0, 1.0, 2.0, 3.0};  // 4 points on a line, m

// Runs f on a thread and hands back whatever it threw.
class Worker {
 public:
  template <class F>
  explicit Worker(F f)
      : t_([this, f] {
          try {
            f();
          } catch (...) {
            error_ = std::current_exception();
          }
        }) {}
  ~Worker() {
    if (t_.joinable()) t_.join();
  }
  void join() {
    t_.join();
    if (error_) std::rethrow_exception(error_);
  }
  std::string error_text() {
    t_.join();
    if (!error_) return "";
    try {
      std::rethrow_exception(error_);
    } catch (const std::exception& e) {
      return e.what();
    }
  }

 private:
  std::exception_ptr error_;
  std::thread t_;
};

Hub::Options hub_options(const TempDir& dir, LogSink& log) {
  Hub::Options o;
  o.endpoint = dir.ipc();
  o.token = "secret-token";
  o.join_timeout_seconds = 5;
  o.response_timeout_seconds = 5;
  o.log = log.fn();
  return o;
}

Participant::Options participant_options(const Hub& hub, const std::string& name) {
  Participant::Options o;
  o.name = name;
  o.endpoint = hub.endpoint();
  o.token = "secret-token";
  o.timeout_seconds = 5;
  return o;
}

w::Welcome welcome_for(const std::string& reads, const std::string& writes, std::uint64_t windows,
                       bool implicit) {
  return w::Welcome{kWindow,
                    kWindow * static_cast<double>(windows),
                    windows,
                    implicit ? 1u : 0u,
                    {{reads, "tube", 1}},
                    {{writes, "tube", 1}}};
}

struct Counts {
  int saves = 0, restores = 0, commits = 0, advances = 0;
};

// A participant whose "solver" maps what it reads to gain * read + offset, so the hub side can
// check the values crossed the wire intact. Records the checkpoint calls it was asked for.
Counts run_participant(Participant::Options o, const std::string& reads, const std::string& writes,
                       double gain, double offset) {
  Participant p(std::move(o));
  p.add_mesh("tube", 1, kTube);
  p.write(writes, std::vector<double>(4, offset));
  p.initialize();
  Counts c;
  std::vector<double> in(4), out(4);
  while (p.ongoing()) {
    if (p.requires_writing_checkpoint()) ++c.saves;
    p.read(reads, in);
    for (std::size_t i = 0; i < 4; ++i) out[i] = gain * in[i] + offset + static_cast<double>(i);
    p.write(writes, out);
    p.advance(p.window_size());
    ++c.advances;
    if (p.requires_reading_checkpoint())
      ++c.restores;
    else if (p.window_complete())
      ++c.commits;
  }
  p.finalize();
  return c;
}

// A Jacobi-style implicit scheme in miniature: window k runs iterations[k] coupling iterations;
// each Step carries the partner's last written field.
void run_scheme(Hub& hub, const std::vector<int>& iterations) {
  const auto hellos = hub.join();
  EXPECT_EQ(hellos.at("fluid").meshes.at(0).coords, kTube);
  const auto windows = iterations.size();
  hub.welcome("fluid", welcome_for("displacement", "force", windows, true));
  hub.welcome("solid", welcome_for("force", "displacement", windows, true));
  auto force = hub.collect_initial("fluid").fields.at(0);
  auto disp = hub.collect_initial("solid").fields.at(0);
  EXPECT_EQ(force.values, std::vector<double>(4, 1.0));
  std::uint32_t flags = w::kOngoing | w::kWriteCheckpoint;
  for (std::size_t k = 0; k < windows; ++k) {
    for (int it = 0; it < iterations[k]; ++it) {
      const double t = kWindow * static_cast<double>(k);
      const auto u32it = static_cast<std::uint32_t>(it);
      hub.post("fluid", w::Step{flags, k, u32it, t, {{"displacement", 1, disp.values}}});
      hub.post("solid", w::Step{flags, k, u32it, t, {{"force", 1, force.values}}});
      const auto prev_disp = disp.values;
      force = hub.collect("fluid").fields.at(0);
      disp = hub.collect("solid").fields.at(0);
      // fluid: force = 1 * displacement + 1 + i, on the displacement it was sent.
      EXPECT_DOUBLE_EQ(force.values[3], prev_disp[3] + 1.0 + 3.0);
      const bool last_iteration = it + 1 == iterations[k];
      if (!last_iteration)
        flags = w::kOngoing | w::kReadCheckpoint;
      else
        flags = w::kWindowComplete | (k + 1 < windows ? w::kOngoing | w::kWriteCheckpoint : 0u);
    }
  }
  hub.post("fluid", w::Step{flags, windows, 0, kWindow * static_cast<double>(windows), {}});
  hub.post("solid", w::Step{flags, windows, 0, kWindow * static_cast<double>(windows), {}});
  hub.finish();
}

}  // namespace

TEST(Transport, HandshakeIterationsCheckpointsFinalize) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"fluid", "solid"});
  struct stat st {};
  ASSERT_EQ(::stat((dir.path() + "/coupler.sock").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u) << "the socket must be private to its owner";

  Counts fluid, solid;
  Worker f([&] {
    fluid = run_participant(participant_options(hub, "fluid"), "displacement", "force", 1.0, 1.0);
  });
  Worker s([&] {
    solid = run_participant(participant_options(hub, "solid"), "force", "displacement", 0.5, 0.0);
  });
  const std::vector<int> iterations = {2, 1, 3};
  run_scheme(hub, iterations);
  f.join();
  s.join();
  for (const Counts& c : {fluid, solid}) {
    EXPECT_EQ(c.saves, 3);     // one per window
    EXPECT_EQ(c.restores, 3);  // (2-1) + (1-1) + (3-1)
    EXPECT_EQ(c.commits, 3);
    EXPECT_EQ(c.advances, 6);
  }
  const auto& st2 = hub.stats();
  // Per participant: Hello, Initial, 6 Advance, Finalize in; Welcome, 7 Step, Bye out.
  EXPECT_EQ(st2.messages_received, 2u * 9u);
  EXPECT_EQ(st2.messages_sent, 2u * 9u);
  EXPECT_GT(st2.bytes_received, st2.messages_received * w::kHeaderBytes);
  EXPECT_GE(st2.wait_seconds, 0.0);
  EXPECT_EQ(log.count_containing("refused"), 0u);
}

TEST(Transport, ExplicitRunOverTcpLoopback) {
  LogSink log;
  TempDir dir;
  auto o = hub_options(dir, log);
  o.endpoint = "tcp://127.0.0.1:0";  // the OS picks the port; endpoint() reports it
  Hub hub(o, {"fluid", "solid"});
  EXPECT_EQ(hub.endpoint().rfind("tcp://127.0.0.1:", 0), 0u) << hub.endpoint();
  Worker f(
      [&] { run_participant(participant_options(hub, "fluid"), "displacement", "force", 1, 1); });
  Worker s(
      [&] { run_participant(participant_options(hub, "solid"), "force", "displacement", 0.5, 0); });
  hub.join();
  hub.welcome("fluid", welcome_for("displacement", "force", 2, false));
  hub.welcome("solid", welcome_for("force", "displacement", 2, false));
  auto force = hub.collect_initial("fluid").fields.at(0);
  auto disp = hub.collect_initial("solid").fields.at(0);
  for (std::uint64_t k = 0; k < 2; ++k) {
    const std::uint32_t flags = w::kOngoing | (k ? w::kWindowComplete : 0u);
    hub.post("fluid", w::Step{flags, k, 0, 0.1 * double(k), {{"displacement", 1, disp.values}}});
    hub.post("solid", w::Step{flags, k, 0, 0.1 * double(k), {{"force", 1, force.values}}});
    force = hub.collect("fluid").fields.at(0);
    disp = hub.collect("solid").fields.at(0);
  }
  hub.post("fluid", w::Step{w::kWindowComplete, 2, 0, 0.2, {}});
  hub.post("solid", w::Step{w::kWindowComplete, 2, 0, 0.2, {}});
  hub.finish();
  f.join();
  s.join();
}

TEST(Transport, WriteOfUnknownFieldFailsBothEndsWithItsName) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"fluid"});
  Worker f([&] {
    Participant p(participant_options(hub, "fluid"));
    p.add_mesh("tube", 1, kTube);
    p.write("forse", std::vector<double>(4, 1.0));
    p.initialize();
  });
  hub.join();
  hub.welcome("fluid", welcome_for("displacement", "force", 1, false));
  try {
    hub.collect_initial("fluid");
    FAIL() << "collect_initial accepted a participant that failed";
  } catch (const partita::CommunicationError& e) {
    EXPECT_NE(std::string(e.what()).find("participant `fluid` failed (FieldMismatch)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(f.error_text(),
            "participant `fluid`: write() of field `forse`, which this participant does not "
            "write; it writes `force` (did you mean `force`?)");
}

TEST(Transport, WrongSizeAndUnwrittenFieldsAreNamed) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"fluid"});
  std::string wrong_size, unwritten;
  Worker f([&] {
    {
      Participant p(participant_options(hub, "fluid"));
      p.add_mesh("tube", 1, kTube);
      try {
        p.initialize();  // nothing written
      } catch (const partita::Error& e) {
        unwritten = e.what();
      }
    }
  });
  hub.join();
  hub.welcome("fluid", welcome_for("displacement", "force", 1, false));
  EXPECT_THROW(hub.collect_initial("fluid"), partita::CommunicationError);
  f.join();
  EXPECT_EQ(unwritten,
            "participant `fluid`: field `force` has not been written before initialize(); call "
            "write(\"force\", values) with 4 initial values first (this participant writes "
            "`force`)");

  // After initialize, write() checks at once.
  Hub hub2(
      [&] {
        auto o = hub_options(dir, log);
        o.endpoint = dir.ipc("second.sock");
        return o;
      }(),
      {"fluid"});
  Worker g([&] {
    Participant p(participant_options(hub2, "fluid"));
    p.add_mesh("tube", 1, kTube);
    p.write("force", std::vector<double>(4, 1.0));
    p.initialize();
    try {
      p.write("force", std::vector<double>(3, 1.0));
    } catch (const partita::Error& e) {
      wrong_size = e.what();
    }
    p.write("force", std::vector<double>(4, 2.0));
    p.advance(p.window_size());
    p.finalize();
  });
  hub2.join();
  hub2.welcome("fluid", welcome_for("displacement", "force", 1, false));
  hub2.collect_initial("fluid");
  hub2.post("fluid", w::Step{w::kOngoing, 0, 0, 0, {{"displacement", 1, {0, 0, 0, 0}}}});
  EXPECT_EQ(hub2.collect("fluid").fields.at(0).values, std::vector<double>(4, 2.0));
  hub2.post("fluid", w::Step{w::kWindowComplete, 1, 0, 0.1, {}});
  hub2.finish();
  g.join();
  EXPECT_EQ(wrong_size,
            "participant `fluid`: write() of field `force` with 3 values; expected 4 (4 points of "
            "mesh `tube` x 1 components)");
}

TEST(Transport, ReportErrorStopsTheRunAndAbortTellsTheOthers) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"fluid", "solid"});
  Worker s([&] {
    Participant p(participant_options(hub, "solid"));
    p.add_mesh("tube", 1, kTube);
    p.write("displacement", std::vector<double>(4, 0.0));
    p.initialize();
    p.report_error("element 17 inverted (det F = -0.2) in window 0");
  });
  Worker f(
      [&] { run_participant(participant_options(hub, "fluid"), "displacement", "force", 1, 1); });
  hub.join();
  hub.welcome("fluid", welcome_for("displacement", "force", 3, false));
  hub.welcome("solid", welcome_for("force", "displacement", 3, false));
  hub.collect_initial("fluid");
  hub.collect_initial("solid");
  hub.post("solid", w::Step{w::kOngoing, 0, 0, 0, {{"force", 1, {1, 1, 1, 1}}}});
  hub.post("fluid", w::Step{w::kOngoing, 0, 0, 0, {{"displacement", 1, {0, 0, 0, 0}}}});
  std::string failure;
  try {
    hub.collect("solid");
  } catch (const partita::CommunicationError& e) {
    failure = e.what();
  }
  EXPECT_EQ(failure,
            "coupler: participant `solid` failed (ParticipantFailed): element 17 inverted "
            "(det F = -0.2) in window 0");
  s.join();
  hub.collect("fluid");  // fluid now waits for its next Step
  hub.abort(failure);
  EXPECT_EQ(f.error_text(),
            "participant `fluid`: the coupler stopped the run (CouplingFailed): " + failure);
}

TEST(Transport, ReportErrorBeforeInitializeStopsTheJoinWithTheReason) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"fluid", "solid"});
  Worker f([&] {
    Participant p(participant_options(hub, "fluid"));
    p.report_error("fluid settings file `fluid.toml` is missing");  // before any handshake
  });
  std::string failure;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    hub.join();  // "solid" never comes: the Error must end the wait, not the 5 s join timeout
  } catch (const partita::CommunicationError& e) {
    failure = e.what();
  }
  EXPECT_EQ(failure,
            "coupler: participant `fluid` failed (ParticipantFailed): fluid settings file "
            "`fluid.toml` is missing");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  f.join();
}

TEST(Transport, ParticipantDestroyedMidRunTellsTheCoupler) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"solid"});
  Worker s([&] {
    Participant p(participant_options(hub, "solid"));
    p.add_mesh("tube", 1, kTube);
    p.write("displacement", std::vector<double>(4, 0.0));
    p.initialize();
    throw std::runtime_error("solver crashed");  // unwinds through ~Participant
  });
  hub.join();
  hub.welcome("solid", welcome_for("force", "displacement", 3, false));
  hub.collect_initial("solid");
  hub.post("solid", w::Step{w::kOngoing, 0, 0, 0, {{"force", 1, {1, 1, 1, 1}}}});
  try {
    hub.collect("solid");
    FAIL();
  } catch (const partita::CommunicationError& e) {
    EXPECT_NE(std::string(e.what()).find("participant `solid` stopped before finalize() (during "
                                         "window 0, iteration 0)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(s.error_text(), "solver crashed");
}

TEST(Transport, WelcomeNamingAnUndeclaredMeshIsRefused) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"fluid"});
  Worker f([&] {
    Participant p(participant_options(hub, "fluid"));
    p.add_mesh("wall", 1, kTube);
    p.write("force", std::vector<double>(4, 1.0));
    p.initialize();
  });
  hub.join();
  try {
    hub.welcome("fluid", welcome_for("displacement", "force", 1, false));
    FAIL();
  } catch (const partita::CommunicationError& e) {
    EXPECT_STREQ(e.what(),
                 "coupler: field `displacement` of participant `fluid` is configured on mesh "
                 "`tube`, but the participant declared only `wall`");
  }
  EXPECT_NE(f.error_text().find("the coupler stopped the run (FieldMismatch)"), std::string::npos);
}

TEST(Transport, FromEnvironmentNamesTheMissingVariable) {
  ::unsetenv("PARTITA_ENDPOINT");
  ::setenv("PARTITA_TOKEN", "x", 1);
  try {
    Participant::from_environment("fluid");
    FAIL();
  } catch (const partita::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("environment variable PARTITA_ENDPOINT is not set"),
              std::string::npos);
  }
  ::setenv("PARTITA_ENDPOINT", "ipc:///tmp/x.sock", 1);
  ::setenv("PARTITA_TIMEOUT", "ten", 1);
  try {
    Participant::from_environment("fluid");
    FAIL();
  } catch (const partita::ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "environment variable PARTITA_TIMEOUT is `ten`; expected a positive "
                 "number of seconds, e.g. 600");
  }
  ::setenv("PARTITA_TIMEOUT", "2.5", 1);
  const auto o = Participant::from_environment("fluid");
  EXPECT_EQ(o.endpoint, "ipc:///tmp/x.sock");
  EXPECT_EQ(o.token, "x");
  EXPECT_DOUBLE_EQ(o.timeout_seconds, 2.5);
  ::unsetenv("PARTITA_TIMEOUT");
  ::unsetenv("PARTITA_ENDPOINT");
  ::unsetenv("PARTITA_TOKEN");
}
