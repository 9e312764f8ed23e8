// Every tube participant PROGRAM, as a real process against a Hub in this test, restarts bitwise:
// an implicit run of 6 windows (2 iterations each: checkpoint, rejected iteration, restore,
// accepted iteration) asks for the state at the start of window 3; a second process started
// with a restarted Welcome carrying that blob, and given the same Steps from window 3 on, must
// answer every iteration with exactly the same bits. A blob for another window is refused with
// the reason reaching the coupler.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "coupler/transport/hub.hpp"
#include "test_support.hpp"

namespace w = partita::wire;
using partita::coupler::Hub;
using partita::test::LogSink;
using partita::test::TempDir;

namespace {

constexpr int kCells = 16;
constexpr double kDt = 0.01;
constexpr std::uint64_t kWindows = 6;
constexpr std::uint64_t kSaveAt = 3;

struct Program {
  std::string label;
  std::string participant;  // name in the Hello
  std::string command;      // how to start it
  std::string settings;     // TOML
  std::string reads, writes;
  double base, amplitude;   // of the input field
};

std::string bin(const std::string& name) { return std::string(PARTITA_BINARY_DIR) + "/bin/" + name; }

const std::string kWall = "length = 10.0\ncells = 16\nr0 = 0.5641895835477563\nyoung_modulus = 1e4\n";

std::vector<Program> programs() {
  const std::string src = PARTITA_SOURCE_DIR;
  return {
      {"partita-tube-fluid", "fluid", bin("partita-tube-fluid"),
       "length = 10.0\ncells = 16\noutlet = \"non-reflecting\"\noutlet_wave_speed = 94.0\n", "area",
       "pressure", 1.0, 0.02},
      {"partita-tube-solid tube-law", "solid", bin("partita-tube-solid"),
       "model = \"tube-law\"\n" + kWall, "pressure", "area", 0.0, 300.0},
      {"partita-tube-solid ring", "solid", bin("partita-tube-solid"),
       "model = \"ring\"\nwall_density = 1000.0\n" + kWall, "pressure", "area", 0.0, 300.0},
      {"partita-test-fault-solid", "solid", bin("partita-test-fault-solid"),
       "model = \"ring\"\nwall_density = 1000.0\nfault = \"none\"\nrestartable = true\n" + kWall, "pressure", "area",
       0.0, 300.0},
      {"tube_law_solid.py", "solid",
       "/usr/bin/python3 '" + src + "/solid/tube/python/tube_law_solid.py'",
       "model = \"tube-law\"\n" + kWall, "pressure", "area", 0.0, 300.0},
  };
}

bool python_has_zmq() { return std::system("/usr/bin/python3 -c 'import zmq' >/dev/null 2>&1") == 0; }

class Process {
 public:
  Process(const Program& p, const Hub& hub, const TempDir& dir) : log_(dir.path() + "/log.txt") {
    const std::string settings = dir.path() + "/settings.toml";
    std::ofstream(settings) << p.settings;
    const std::string cmd = "PARTITA_ENDPOINT='" + hub.endpoint() +
                            "' PARTITA_TOKEN='secret-token' PARTITA_TIMEOUT=20 PARTITA_NAME='" +
                            p.participant + "' PARTITA_SETTINGS='" + settings + "' " + p.command +
                            " >'" + log_ + "' 2>&1";
    t_ = std::thread([this, cmd] { status_ = std::system(cmd.c_str()); });
  }
  ~Process() {
    if (t_.joinable()) t_.join();
  }
  int exit_code() {
    if (t_.joinable()) t_.join();
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }
  std::string log() {
    if (t_.joinable()) t_.join();
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  std::string log_;
  int status_ = -1;
  std::thread t_;
};

std::vector<double> input(const Program& p, std::uint64_t k, std::uint32_t it) {
  std::vector<double> v(kCells);
  for (int i = 0; i < kCells; ++i)
    v[static_cast<std::size_t>(i)] =
        p.base + p.amplitude * std::sin(0.4 * i + 0.7 * double(k) + 0.3 * double(it));
  return v;
}

struct RunResult {
  std::map<std::pair<std::uint64_t, std::uint32_t>, std::vector<double>> outputs;
  std::vector<std::uint8_t> state;  // answered to SaveState
  std::string failure;              // the hub's CommunicationError, if any
  int exit_code = -1;
  std::string log;
};

// Drives one process through windows [start, kWindows) as an implicit scheme does.
RunResult drive(const Program& p, std::optional<std::pair<std::uint64_t, std::vector<std::uint8_t>>> restart) {
  TempDir dir;
  LogSink hub_log;
  Hub::Options o;
  o.endpoint = dir.ipc();
  o.token = "secret-token";
  o.join_timeout_seconds = 20;
  o.response_timeout_seconds = 20;
  o.log = hub_log.fn();
  Hub hub(o, {p.participant});
  Process proc(p, hub, dir);
  RunResult run;
  try {
    const auto hello = hub.join().at(p.participant);
    EXPECT_EQ(hello.capabilities, w::kCanSaveState) << p.label << " must declare itself restartable";
    w::Welcome wl{kDt, kDt * double(kWindows), kWindows, 1, {{p.reads, "tube", 1}},
                  {{p.writes, "tube", 1}}};
    const std::uint64_t start = restart ? restart->first : 0;
    if (restart) {
      wl.restarted = 1;
      wl.state = restart->second;
    }
    hub.welcome(p.participant, wl);
    hub.collect_initial(p.participant);
    for (std::uint64_t k = start; k < kWindows; ++k) {
      for (std::uint32_t it = 0; it < 2; ++it) {
        std::uint32_t flags = w::kOngoing;
        if (it == 0) {
          flags |= w::kWriteCheckpoint | (k > 0 ? w::kWindowComplete : 0u);
          if (!restart && k == kSaveAt) flags |= w::kSaveState;
        } else {
          flags |= w::kReadCheckpoint;
        }
        hub.post(p.participant,
                 w::Step{flags, k, it, kDt * double(k), {{p.reads, 1, input(p, k, it)}}});
        auto a = hub.collect(p.participant);
        EXPECT_EQ(a.has_state, (flags & w::kSaveState) ? 1u : 0u) << p.label;
        if (a.has_state) run.state = a.state;
        run.outputs[{k, it}] = a.fields.at(0).values;
      }
    }
    hub.post(p.participant, w::Step{w::kWindowComplete, kWindows, 0, kDt * double(kWindows), {}});
    hub.finish();
  } catch (const partita::CommunicationError& e) {
    run.failure = e.what();
  }
  run.exit_code = proc.exit_code();
  run.log = proc.log();
  return run;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), 8 * a.size()) == 0;
}

}  // namespace

TEST(TubeProgramRestart, EveryProgramContinuesBitwiseFromItsSavedState) {
  for (const auto& p : programs()) {
    if (p.label == "tube_law_solid.py" && !python_has_zmq()) continue;
    SCOPED_TRACE(p.label);
    const RunResult straight = drive(p, std::nullopt);
    ASSERT_EQ(straight.failure, "") << straight.log;
    ASSERT_EQ(straight.exit_code, 0) << straight.log;
    ASSERT_FALSE(straight.state.empty());
    const RunResult resumed = drive(p, std::make_pair(kSaveAt, straight.state));
    ASSERT_EQ(resumed.failure, "") << resumed.log;
    EXPECT_EQ(resumed.exit_code, 0) << resumed.log;
    ASSERT_EQ(resumed.outputs.size(), 2 * (kWindows - kSaveAt));
    for (const auto& [key, values] : resumed.outputs)
      EXPECT_TRUE(same_bits(values, straight.outputs.at(key)))
          << "window " << key.first << ", iteration " << key.second;
  }
}

TEST(TubeProgramRestart, ABlobOfAnotherWindowStopsTheRunNamingBoth) {
  for (const auto& p : programs()) {
    if (p.label == "tube_law_solid.py" && !python_has_zmq()) continue;
    if (p.label == "partita-test-fault-solid" || p.label == "partita-tube-solid ring") continue;
    SCOPED_TRACE(p.label);
    const RunResult straight = drive(p, std::nullopt);
    ASSERT_FALSE(straight.state.empty()) << straight.log;
    const RunResult wrong = drive(p, std::make_pair(kSaveAt + 1, straight.state));
    EXPECT_NE(wrong.failure.find("failed (ParticipantFailed)"), std::string::npos)
        << wrong.failure;
    EXPECT_NE(wrong.failure.find("restart state: saved at the start of window 3, but the coupler "
                                 "restarts at window 4"),
              std::string::npos)
        << wrong.failure;
    EXPECT_NE(wrong.exit_code, 0) << wrong.log;
  }
}
