// The Python participant module (interfaces/python) as a real process against a Hub in this
// test: the same implicit sequence as the C++ participant, and a user error reported across.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <sstream>
#include <thread>

#include "coupler/transport/hub.hpp"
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
