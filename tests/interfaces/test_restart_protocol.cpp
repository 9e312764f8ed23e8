// Protocol 2's restart support, participant side, against a Hub in this process: the Hello's
// capability, the state blob travelling with the Advance that answers a SaveState Step, a
// restarted Welcome handing it back, and every misuse refused with a message naming it.
#include <gtest/gtest.h>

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

constexpr double kWindow = 0.1;
const std::vector<double> kTube = {0.0, 1.0, 2.0, 3.0};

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

Participant::Options options(const Hub& hub) {
  Participant::Options o;
  o.name = "solid";
  o.endpoint = hub.endpoint();
  o.token = "secret-token";
  o.timeout_seconds = 5;
  return o;
}

w::Welcome welcome(std::uint64_t windows, std::uint32_t restarted = 0,
                   std::vector<std::uint8_t> state = {}) {
  return w::Welcome{kWindow, kWindow * static_cast<double>(windows), windows, 0,
                    {{"force", "tube", 1}}, {{"displacement", "tube", 1}}, restarted,
                    std::move(state)};
}

w::Step step(std::uint32_t flags, std::uint64_t window, std::uint32_t iteration = 0) {
  return w::Step{flags, window, iteration, kWindow * static_cast<double>(window),
                 {{"force", 1, {1, 2, 3, 4}}}};
}

// An explicit participant whose whole "state" is a counter of solved windows; it saves the
// counter's value at the start of a window as one byte, and restores it when restarted.
struct CounterRun {
  bool restarted = false;
  std::vector<std::uint8_t> restored;
  int saves = 0;
};
CounterRun run_counter(Participant::Options o, std::uint8_t start) {
  Participant p(std::move(o));
  p.declare_restartable();
  p.add_mesh("tube", 1, kTube);
  p.write("displacement", std::vector<double>(4, 0.0));
  EXPECT_FALSE(p.restarted()) << "before initialize()";
  p.initialize();
  CounterRun r;
  std::uint8_t solved = start;
  if (p.restarted()) {
    r.restarted = true;
    const auto s = p.restored_state();
    r.restored.assign(s.begin(), s.end());
    if (!s.empty()) solved = s[0];
  }
  while (p.ongoing()) {
    if (p.requires_saving_state()) {
      const std::uint8_t blob[] = {solved, static_cast<std::uint8_t>(p.window())};
      p.save_state(blob);
      ++r.saves;
    }
    p.write("displacement", std::vector<double>(4, double(solved)));
    p.advance(p.window_size());
    ++solved;
  }
  p.finalize();
  return r;
}

std::string hub_failure(Hub& hub) {
  try {
    hub.collect("solid");
  } catch (const partita::CommunicationError& e) {
    return e.what();
  }
  return "(collect succeeded)";
}

}  // namespace

TEST(RestartProtocol, StateTravelsWithTheAdvanceThatAnswersSaveState) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"solid"});
  CounterRun run;
  Worker s([&] { run = run_counter(options(hub), 0); });
  const auto hellos = hub.join();
  EXPECT_EQ(hellos.at("solid").capabilities, w::kCanSaveState);
  hub.welcome("solid", welcome(3));
  hub.collect_initial("solid");
  hub.post("solid", step(w::kOngoing, 0));
  auto a = hub.collect("solid");
  EXPECT_EQ(a.has_state, 0u);
  EXPECT_TRUE(a.state.empty());
  hub.post("solid", step(w::kOngoing | w::kWindowComplete | w::kSaveState, 1));
  a = hub.collect("solid");
  EXPECT_EQ(a.has_state, 1u);
  EXPECT_EQ(a.state, (std::vector<std::uint8_t>{1, 1}));  // one window solved, saved in window 1
  EXPECT_EQ(a.fields.at(0).values, std::vector<double>(4, 1.0));
  hub.post("solid", step(w::kOngoing | w::kWindowComplete, 2));
  a = hub.collect("solid");
  EXPECT_EQ(a.has_state, 0u) << "a state is sent once, with the Advance of the Step asking";
  hub.post("solid", w::Step{w::kWindowComplete, 3, 0, 0.3, {}});
  hub.finish();
  s.join();
  EXPECT_FALSE(run.restarted);
  EXPECT_EQ(run.saves, 1);
}

TEST(RestartProtocol, RestartedWelcomeHandsTheStateBack) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"solid"});
  CounterRun run;
  Worker s([&] { run = run_counter(options(hub), 0); });
  hub.join();
  hub.welcome("solid", welcome(3, 1, {1, 1}));
  hub.collect_initial("solid");
  // Continue at window 1 with the state saved there: the participant writes its restored counter.
  hub.post("solid", step(w::kOngoing | w::kWindowComplete, 1));
  EXPECT_EQ(hub.collect("solid").fields.at(0).values, std::vector<double>(4, 1.0));
  hub.post("solid", step(w::kOngoing | w::kWindowComplete, 2));
  EXPECT_EQ(hub.collect("solid").fields.at(0).values, std::vector<double>(4, 2.0));
  hub.post("solid", w::Step{w::kWindowComplete, 3, 0, 0.3, {}});
  hub.finish();
  s.join();
  EXPECT_TRUE(run.restarted);
  EXPECT_EQ(run.restored, (std::vector<std::uint8_t>{1, 1}));
}

TEST(RestartProtocol, ParticipantsThatCannotSaveSayNoAndRefuseARestart) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"solid"});
  Worker s([&] {
    Participant p(options(hub));  // no declare_restartable()
    p.add_mesh("tube", 1, kTube);
    p.write("displacement", std::vector<double>(4, 0.0));
    p.initialize();
  });
  EXPECT_EQ(hub.join().at("solid").capabilities, 0u);
  hub.welcome("solid", welcome(3, 1, {1}));
  try {
    hub.collect_initial("solid");
    ADD_FAILURE() << "a participant that cannot restore accepted a restart";
  } catch (const partita::CommunicationError& e) {
    EXPECT_NE(std::string(e.what()).find("failed (FieldMismatch)"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.error_text(),
            "participant `solid`: the coupler's Welcome does not fit this participant: it "
            "restarts this participant from a checkpoint, but the participant did not call "
            "declare_restartable()");
}

TEST(RestartProtocol, SaveStateToAParticipantThatCannotSaveIsAProtocolViolation) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"solid"});
  Worker s([&] {
    Participant p(options(hub));
    p.add_mesh("tube", 1, kTube);
    p.write("displacement", std::vector<double>(4, 0.0));
    p.initialize();
  });
  hub.join();
  hub.welcome("solid", welcome(3));
  hub.collect_initial("solid");
  hub.post("solid", step(w::kOngoing | w::kSaveState, 0));
  EXPECT_NE(hub_failure(hub).find("failed (FieldMismatch)"), std::string::npos);
  EXPECT_EQ(s.error_text(),
            "participant `solid`: protocol violation by the coupler: SaveState flag to a "
            "participant that did not declare itself restartable");
}

TEST(RestartProtocol, SaveStateBelongsOnTheFirstStepOfAWindow) {
  for (const auto& [flags, iteration] :
       std::vector<std::pair<std::uint32_t, std::uint32_t>>{
           {w::kOngoing | w::kSaveState | w::kReadCheckpoint, 1},
           {w::kOngoing | w::kSaveState, 2},
           {w::kSaveState | w::kWindowComplete, 0}}) {
    TempDir dir;
    LogSink log;
    Hub hub(hub_options(dir, log), {"solid"});
    Worker s([&] {
      Participant p(options(hub));
      p.declare_restartable();
      p.add_mesh("tube", 1, kTube);
      p.write("displacement", std::vector<double>(4, 0.0));
      p.initialize();
    });
    hub.join();
    auto wl = welcome(3);
    wl.implicit = 1;
    hub.welcome("solid", wl);
    hub.collect_initial("solid");
    hub.post("solid", step(flags, 0, iteration));
    try {
      if (flags & w::kOngoing)
        hub.collect("solid");
      else
        hub.finish();
      ADD_FAILURE() << "the hub did not hear of the violation (flags " << flags << ")";
    } catch (const partita::CommunicationError&) {
    }
    const std::string e = s.error_text();
    if (flags & w::kOngoing)
      EXPECT_NE(e.find("protocol violation by the coupler: SaveState flag on iteration " +
                       std::to_string(iteration) + " of window 0; it belongs on a window's "
                       "first Step (iteration 0, no ReadCheckpoint)"),
                std::string::npos)
          << e;
    else
      EXPECT_NE(e.find("SaveState flag on a Step without Ongoing"), std::string::npos) << e;
  }
}

TEST(RestartProtocol, AdvanceWithoutTheAskedStateFailsBothEnds) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"solid"});
  std::string unasked;
  Worker s([&] {
    Participant p(options(hub));
    p.declare_restartable();
    p.add_mesh("tube", 1, kTube);
    p.write("displacement", std::vector<double>(4, 0.0));
    p.initialize();
    const std::uint8_t blob[] = {1};
    try {
      p.save_state(blob);  // window 0 did not ask
    } catch (const partita::Error& e) {
      unasked = e.what();
    }
    p.advance(p.window_size());  // still usable: the refusal above is local
    EXPECT_TRUE(p.requires_saving_state());
    p.advance(p.window_size());  // asked, but no save_state(): refused
  });
  hub.join();
  hub.welcome("solid", welcome(3));
  hub.collect_initial("solid");
  hub.post("solid", step(w::kOngoing, 0));
  EXPECT_EQ(hub.collect("solid").has_state, 0u);
  hub.post("solid", step(w::kOngoing | w::kWindowComplete | w::kSaveState, 1));
  const std::string failure = hub_failure(hub);
  const std::string expected =
      "participant `solid`: advance() in window 1 without save_state(): the coupler asked for a "
      "restart checkpoint (requires_saving_state()); call save_state(blob) first";
  EXPECT_EQ(failure, "coupler: participant `solid` failed (ParticipantFailed): " + expected);
  EXPECT_EQ(s.error_text(), expected);
  EXPECT_EQ(unasked,
            "participant `solid`: save_state() in window 0, iteration 0 but the coupler did not "
            "ask for it; call it only when requires_saving_state()");
}

TEST(RestartProtocol, CallsOutOfPlaceAreNamed) {
  TempDir dir;
  LogSink log;
  Hub hub(hub_options(dir, log), {"solid"});
  std::string fresh, late;
  Worker s([&] {
    Participant p(options(hub));
    p.add_mesh("tube", 1, kTube);
    p.write("displacement", std::vector<double>(4, 0.0));
    p.initialize();
    EXPECT_FALSE(p.restarted());
    try {
      p.restored_state();
    } catch (const partita::Error& e) {
      fresh = e.what();
    }
    try {
      p.declare_restartable();
    } catch (const partita::Error& e) {
      late = e.what();
    }
    p.report_error("done");
  });
  hub.join();
  hub.welcome("solid", welcome(1));
  hub.collect_initial("solid");
  hub.post("solid", step(w::kOngoing, 0));
  hub_failure(hub);
  s.join();
  EXPECT_EQ(fresh,
            "participant `solid`: restored_state() in a run that did not restart (restarted() is "
            "false); there is no saved state");
  EXPECT_EQ(late, "participant `solid`: declare_restartable() after initialize(); call it before");
}
