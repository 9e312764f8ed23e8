// The Python participant module (interfaces/python) as a real process against a Hub in this
// test: the same implicit sequence as the C++ participant, and a user error reported across.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "coupler/transport/hub.hpp"
#include "partita/interfaces/state.hpp"
#include "test_support.hpp"

namespace w = partita::wire;
using partita::coupler::Hub;
using partita::test::LogSink;
using partita::test::TempDir;

namespace {

constexpr const char* kPython = "/usr/bin/python3";

bool python_has_zmq() {
  const std::string cmd = std::string(kPython) + " -c 'import zmq' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

// Runs the case script in `mode` on a thread; exit status and output are read after join().
class PythonProcess {
 public:
  PythonProcess(const Hub& hub, const TempDir& dir, const std::string& mode)
      : out_(dir.path() + "/python.log") {
    const std::string src = PARTITA_SOURCE_DIR;
    const std::string cmd =
        "PYTHONPATH='" + src + "/interfaces/python' PARTITA_ENDPOINT='" + hub.endpoint() +
        "' PARTITA_TOKEN='secret-token' PARTITA_TIMEOUT=10 " + kPython + " '" + src +
        "/tests/interfaces/python_participant_case.py' " + mode + " >'" + out_ + "' 2>&1";
    t_ = std::thread([this, cmd] { status_ = std::system(cmd.c_str()); });
  }
  ~PythonProcess() {
    if (t_.joinable()) t_.join();
  }
  int exit_code() {
    if (t_.joinable()) t_.join();
    return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1;
  }
  std::string output() {
    if (t_.joinable()) t_.join();
    std::ifstream in(out_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  std::string out_;
  int status_ = -1;
  std::thread t_;
};

Hub::Options options(const TempDir& dir, LogSink& log) {
  Hub::Options o;
  o.endpoint = dir.ipc();
  o.token = "secret-token";
  o.join_timeout_seconds = 10;
  o.response_timeout_seconds = 10;
  o.log = log.fn();
  return o;
}

const w::Welcome kSolidWelcome{
    0.1, 0.3, 3, 1, {{"force", "tube", 1}}, {{"displacement", "tube", 1}}};

}  // namespace

TEST(PythonParticipant, ImplicitRunWithCheckpoints) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"solid"});
  PythonProcess py(hub, dir, "run");
  const auto hellos = hub.join();
  EXPECT_EQ(hellos.at("solid").meshes.at(0).coords, (std::vector<double>{0, 1, 2, 3}));
  hub.welcome("solid", kSolidWelcome);
  EXPECT_EQ(hub.collect_initial("solid").fields.at(0).values, std::vector<double>(4, 0.0));
  const std::vector<int> iterations = {2, 1, 3};
  std::uint32_t flags = w::kOngoing | w::kWriteCheckpoint;
  for (std::uint64_t k = 0; k < 3; ++k) {
    for (int it = 0; it < iterations[k]; ++it) {
      const double f = 10.0 * double(k) + it;  // N, the "force" of this iteration
      hub.post("solid",
               w::Step{flags, k, std::uint32_t(it), 0.1 * double(k), {{"force", 1, {f, f, f, f}}}});
      const auto a = hub.collect("solid");
      EXPECT_DOUBLE_EQ(a.dt, 0.1);
      EXPECT_GE(a.compute_seconds, 0.0);
      EXPECT_EQ(a.fields.at(0).values,
                (std::vector<double>{0.5 * f, 0.5 * f + 1, 0.5 * f + 2, 0.5 * f + 3}));
      flags = it + 1 < iterations[k]
                  ? w::kOngoing | w::kReadCheckpoint
                  : w::kWindowComplete | (k < 2 ? w::kOngoing | w::kWriteCheckpoint : 0u);
    }
  }
  hub.post("solid", w::Step{flags, 3, 0, 0.3, {}});
  hub.finish();
  EXPECT_EQ(py.exit_code(), 0) << py.output();
  EXPECT_NE(py.output().find("saves=3 restores=3 commits=3"), std::string::npos) << py.output();
}

TEST(PythonParticipant, UserErrorReachesTheCouplerWithTheFieldName) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"solid"});
  PythonProcess py(hub, dir, "typo");
  hub.join();
  hub.welcome("solid", kSolidWelcome);
  try {
    hub.collect_initial("solid");
    FAIL() << "the Python participant's error did not reach the hub";
  } catch (const partita::CommunicationError& e) {
    EXPECT_EQ(std::string(e.what()),
              "coupler: participant `solid` failed (FieldMismatch): participant `solid`: write() "
              "of field `displacment`, which this participant does not write; it writes "
              "`displacement` (did you mean `displacement`?)");
  }
  EXPECT_EQ(py.exit_code(), 0) << py.output();
}

TEST(PythonParticipant, FailureBeforeHandshakeEndsTheJoinWithItsReason) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"solid", "fluid"});
  PythonProcess py(hub, dir, "early");
  try {
    hub.join();
    FAIL() << "join did not see the Python participant's failure";
  } catch (const partita::CommunicationError& e) {
    EXPECT_EQ(std::string(e.what()),
              "coupler: participant `solid` failed (ParticipantFailed): solid settings: Young's "
              "modulus E = -1 Pa must be positive");
  }
  EXPECT_EQ(py.exit_code(), 0) << py.output();
}

TEST(PythonParticipant, DecoderRaisesOnlyProtocolErrorOnHostileFrames) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  const std::string src = PARTITA_SOURCE_DIR;
  const std::string cmd = "PYTHONPATH='" + src + "/interfaces/python' " + kPython + " '" + src +
                          "/tests/interfaces/python_participant_case.py' fuzz >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "run: " << cmd;
}

// Protocol 2 from Python: the capability, the state answering SaveState (in the C++ StateWriter's
// format, byte for byte), and a restart handing it back.
TEST(PythonParticipant, SavesAndRestoresStateAsTheCppParticipantDoes) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  const w::Welcome explicit_welcome{
      0.1, 0.3, 3, 0, {{"force", "tube", 1}}, {{"displacement", "tube", 1}}};
  auto force = [](double f) { return w::FieldData{"force", 1, {f, f, f, f}}; };
  partita::StateWriter saved;  // what the Python solid must send in window 1
  saved.put(std::uint64_t{1});
  saved.put(1.0);
  {
    TempDir dir;
    LogSink log;
    Hub hub(options(dir, log), {"solid"});
    PythonProcess py(hub, dir, "restart");
    EXPECT_EQ(hub.join().at("solid").capabilities, w::kCanSaveState);
    hub.welcome("solid", explicit_welcome);
    hub.collect_initial("solid");
    hub.post("solid", w::Step{w::kOngoing, 0, 0, 0.0, {force(5)}});
    auto a = hub.collect("solid");
    EXPECT_EQ(a.has_state, 0u);
    EXPECT_EQ(a.fields.at(0).values, std::vector<double>(4, 5.0));
    hub.post("solid",
             w::Step{w::kOngoing | w::kWindowComplete | w::kSaveState, 1, 0, 0.1, {force(5)}});
    a = hub.collect("solid");
    EXPECT_EQ(a.has_state, 1u);
    EXPECT_EQ(a.state, saved.bytes());
    EXPECT_EQ(a.fields.at(0).values, std::vector<double>(4, 6.0));
    hub.post("solid", w::Step{w::kOngoing | w::kWindowComplete, 2, 0, 0.2, {force(5)}});
    EXPECT_EQ(hub.collect("solid").has_state, 0u);
    hub.post("solid", w::Step{w::kWindowComplete, 3, 0, 0.3, {}});
    hub.finish();
    EXPECT_EQ(py.exit_code(), 0) << py.output();
  }
  {
    TempDir dir;
    LogSink log;
    Hub hub(options(dir, log), {"solid"});
    PythonProcess py(hub, dir, "restart");
    hub.join();
    auto restarted = explicit_welcome;
    restarted.restarted = 1;
    restarted.state = saved.bytes();
    hub.welcome("solid", restarted);
    hub.collect_initial("solid");
    hub.post("solid", w::Step{w::kOngoing | w::kWindowComplete, 1, 0, 0.1, {force(5)}});
    EXPECT_EQ(hub.collect("solid").fields.at(0).values, std::vector<double>(4, 6.0))
        << "the restored count of solved windows continues";
    hub.post("solid", w::Step{w::kOngoing | w::kWindowComplete, 2, 0, 0.2, {force(5)}});
    EXPECT_EQ(hub.collect("solid").fields.at(0).values, std::vector<double>(4, 7.0));
    hub.post("solid", w::Step{w::kWindowComplete, 3, 0, 0.3, {}});
    hub.finish();
    EXPECT_EQ(py.exit_code(), 0) << py.output();
    EXPECT_NE(py.output().find("restored window=1 solved=1"), std::string::npos) << py.output();
  }
}

TEST(PythonParticipant, StateMisuseIsRefusedWithTheCppMessages) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  const w::Welcome explicit_welcome{
      0.1, 0.3, 3, 0, {{"force", "tube", 1}}, {{"displacement", "tube", 1}}};
  {
    TempDir dir;
    LogSink log;
    Hub hub(options(dir, log), {"solid"});
    PythonProcess py(hub, dir, "misuse");
    hub.join();
    hub.welcome("solid", explicit_welcome);
    hub.collect_initial("solid");
    hub.post("solid", w::Step{w::kOngoing, 0, 0, 0.0, {{"force", 1, {1, 1, 1, 1}}}});
    hub.collect("solid");
    hub.post("solid", w::Step{w::kOngoing | w::kWindowComplete | w::kSaveState, 1, 0, 0.1,
                              {{"force", 1, {1, 1, 1, 1}}}});
    try {
      hub.collect("solid");
      ADD_FAILURE() << "an Advance without the asked-for state was accepted";
    } catch (const partita::CommunicationError& e) {
      EXPECT_EQ(std::string(e.what()),
                "coupler: participant `solid` failed (ParticipantFailed): participant `solid`: "
                "advance() in window 1 without save_state(): the coupler asked for a restart "
                "checkpoint (requires_saving_state()); call save_state(blob) first");
    }
    EXPECT_EQ(py.exit_code(), 0) << py.output();
    EXPECT_NE(py.output().find("participant `solid`: save_state() in window 0, iteration 0 but the "
                               "coupler did not ask for it; call it only when "
                               "requires_saving_state()"),
              std::string::npos)
        << py.output();
  }
  {
    TempDir dir;
    LogSink log;
    Hub hub(options(dir, log), {"solid"});
    PythonProcess py(hub, dir, "norestart");
    EXPECT_EQ(hub.join().at("solid").capabilities, 0u);
    auto restarted = explicit_welcome;
    restarted.restarted = 1;
    hub.welcome("solid", restarted);
    try {
      hub.collect_initial("solid");
      ADD_FAILURE() << "a participant that cannot restore accepted a restart";
    } catch (const partita::CommunicationError& e) {
      EXPECT_EQ(std::string(e.what()),
                "coupler: participant `solid` failed (FieldMismatch): participant `solid`: the "
                "coupler's Welcome does not fit this participant: it restarts this participant "
                "from a checkpoint, but the participant did not call declare_restartable()");
    }
    EXPECT_EQ(py.exit_code(), 0) << py.output();
  }
}

TEST(PythonParticipant, StateBlobsAreByteForByteThoseOfStateWriter) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  partita::StateWriter cpp;
  cpp.put(std::uint64_t{42});
  cpp.put(0.1 + 0.2);
  const std::vector<double> v = {1.0, -0.0, 5e-324, 1.0000000000000002};
  cpp.put(std::span<const double>(v));
  cpp.put(std::string("partita-tube-fluid"));
  std::string hex;
  for (const auto b : cpp.bytes()) {
    const char* digits = "0123456789abcdef";
    hex += digits[b >> 4];
    hex += digits[b & 15];
  }
  TempDir dir;
  const std::string src = PARTITA_SOURCE_DIR;
  const std::string out = dir.path() + "/state.txt";
  const std::string cmd = "PYTHONPATH='" + src + "/interfaces/python' " + kPython + " '" + src +
                          "/tests/interfaces/python_participant_case.py' state >'" + out + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "run: " << cmd;
  std::ifstream in(out);
  std::string py_hex, py_error;
  std::getline(in, py_hex);
  std::getline(in, py_error);
  EXPECT_EQ(py_hex, hex);
  // The same truncated blob gives the C++ reader's message.
  std::string cpp_error;
  try {
    const std::vector<std::uint8_t> cut(cpp.bytes().begin(), cpp.bytes().begin() + 40);
    partita::StateReader r(cut, "participant `fluid` state");
    r.get_u64();
    r.get_double();
    std::vector<double> four(4);
    r.get_doubles(four);
  } catch (const partita::Error& e) {
    cpp_error = e.what();
  }
  EXPECT_EQ(py_error, cpp_error);
}

TEST(PythonParticipant, SaveStateOffAWindowsFirstStepIsAProtocolViolation) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"solid"});
  PythonProcess py(hub, dir, "restart");
  hub.join();
  hub.welcome("solid", kSolidWelcome);  // implicit
  hub.collect_initial("solid");
  const w::FieldData force{"force", 1, {1, 1, 1, 1}};
  hub.post("solid", w::Step{w::kOngoing | w::kWriteCheckpoint, 0, 0, 0.0, {force}});
  hub.collect("solid");
  hub.post("solid",
           w::Step{w::kOngoing | w::kReadCheckpoint | w::kSaveState, 0, 1, 0.0, {force}});
  try {
    hub.collect("solid");
    ADD_FAILURE() << "the Python participant accepted SaveState on iteration 1";
  } catch (const partita::CommunicationError& e) {
    EXPECT_EQ(std::string(e.what()),
              "coupler: participant `solid` failed (FieldMismatch): participant `solid`: protocol "
              "violation by the coupler: SaveState flag on iteration 1 of window 0; it belongs on "
              "a window's first Step (iteration 0, no ReadCheckpoint), where the participant "
              "holds the state at the start of the window");
  }
  EXPECT_NE(py.exit_code(), 0) << py.output();
}

// Messages longer than a frame from Python (FRAME_BYTES, framing.hpp): a mesh of 300000 points
// makes Hello, Initial and Advance 2.4 MB each; the hub reassembles every value.
TEST(PythonParticipant, MessagesLongerThanAFrameGoInSeveral) {
  if (!python_has_zmq()) GTEST_SKIP() << kPython << " cannot import zmq (install python3-zmq)";
  TempDir dir;
  LogSink log;
  Hub hub(options(dir, log), {"solid"});
  PythonProcess py(hub, dir, "large");
  constexpr std::size_t kPoints = 300000;
  std::vector<double> x(kPoints);
  for (std::size_t i = 0; i < kPoints; ++i) x[i] = static_cast<double>(i);
  const auto hellos = hub.join();
  EXPECT_EQ(hellos.at("solid").meshes.at(0).coords, x);
  hub.welcome("solid", w::Welcome{0.1, 0.1, 1, 0, {{"force", "tube", 1}},
                                  {{"displacement", "tube", 1}}});
  EXPECT_EQ(hub.collect_initial("solid").fields.at(0).values, std::vector<double>(kPoints, 0.5));
  hub.post("solid", w::Step{w::kOngoing, 0, 0, 0, {{"force", 1, x}}});
  EXPECT_EQ(hub.collect("solid").fields.at(0).values, x);
  hub.post("solid", w::Step{w::kWindowComplete, 1, 0, 0.1, {}});
  hub.finish();
  EXPECT_EQ(py.exit_code(), 0) << py.output();
}
