// Faults injected with real processes: a participant that crashes, leaves early, hangs or
// reports an error; Ctrl-C; a bad case. Each must stop every process, exit non-zero, name the
// participant and what happened, and leave the output written so far readable.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "integration/run_support.hpp"

using namespace partita::testing;

namespace {

const fs::path kCase = source("cases/elastic_tube_1d");

std::vector<std::string> with_fault(const std::string& fault, int window,
                                    std::vector<std::string> extra = {}) {
  extra.push_back("participants.solid.program=\"" + binary("partita-test-fault-solid").string() + "\"");
  extra.push_back("participants.solid.settings.fault=\"" + fault + "\"");
  extra.push_back("participants.solid.settings.fault_window=" + std::to_string(window));
  return extra;
}

// No process of this run is left: every child ran with its cwd in the run folder.
bool no_process_left(const fs::path& run_dir) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::error_code ec;
    const fs::path cwd = fs::read_symlink(e.path() / "cwd", ec);
    if (!ec && cwd == run_dir) return false;
  }
  return true;
}

void expect_readable_history(const fs::path& run_dir, int at_least_windows) {
  const Eigen::MatrixXd p = interface_field(run_dir, "pressure");
  EXPECT_GE(p.rows(), at_least_windows);
  EXPECT_TRUE(p.allFinite());
}

}  // namespace

TEST(Faults, CrashingParticipantIsNamedWithItsSignalAndLog) {
  const auto r = fsi("run", kCase, with_fault("crash", 5), "crash");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("participant `solid` was killed by signal 11"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("injecting fault `crash` at window 5"), std::string::npos) << r.output;
  EXPECT_TRUE(no_process_left(r.dir));
  expect_readable_history(r.dir, 5);
}

TEST(Faults, ParticipantLeavingEarlyIsNamed) {
  const auto r = fsi("run", kCase, with_fault("exit-early", 3), "early");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("participant `solid` exited (status 0) before the coupler ended"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(no_process_left(r.dir));
  expect_readable_history(r.dir, 3);
}

TEST(Faults, UnresponsiveParticipantTimesOut) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = fsi("run", kCase, with_fault("hang", 4, {"transport.response_timeout=2"}), "hang");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("solid"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2 s"), std::string::npos) << r.output;  // says how long it waited
  EXPECT_LT(s, 30.0);
  EXPECT_TRUE(no_process_left(r.dir));
  expect_readable_history(r.dir, 4);
}

TEST(Faults, ParticipantErrorStopsTheRunWithItsReason) {
  const auto r = fsi("run", kCase, with_fault("error", 2), "error");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("injected failure at window 2"), std::string::npos) << r.output;
  EXPECT_TRUE(no_process_left(r.dir));
}

// Before its Hello: the coupler must stop on the participant's reason, not on its absent mesh
// (the Error follows the meshless Hello and may not have arrived when the join completes).
TEST(Faults, ErrorBeforeTheHandshakeIsTheReason) {
  for (int round = 0; round < 15; ++round) {  // ~0.2 s each
    const auto r = fsi("run", kCase, with_fault("error-before-hello", 0),
                       "error-before-hello-" + std::to_string(round));
    EXPECT_NE(r.code, 0) << r.output;
    const auto first_line = r.output.substr(0, r.output.find('\n'));
    EXPECT_NE(first_line.find("injected configuration error before the handshake"),
              std::string::npos)
        << "round " << round << ": " << r.output;
    EXPECT_EQ(r.output.find("declared no mesh"), std::string::npos) << r.output;
    EXPECT_TRUE(no_process_left(r.dir));
  }
}

TEST(Faults, CtrlCStopsEverythingCleanly) {
  const fs::path base = fresh_dir("sigint");
  const fs::path run_dir = base / "run";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string fsi = binary("fsi").string();
    const std::string c = kCase.string(), d = run_dir.string();
    // Long enough to be interrupted mid-run.
    execl(fsi.c_str(), fsi.c_str(), "run", c.c_str(), "--quiet", "--run-dir", d.c_str(), "--set",
          "run.end_time=100.0", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for a few windows to be written, then interrupt as a terminal would.
  for (int i = 0; i < 200; ++i) {
    if (fs::exists(run_dir / "coupling.csv") && slurp(run_dir / "coupling.csv").size() > 400) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGINT);
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  waitpid(pid, &status, 0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_LT(s, 10.0);
  EXPECT_TRUE(no_process_left(run_dir));
  expect_readable_history(run_dir, 2);
  // The coupler, stopped by SIGTERM, still says how the run ended.
  const std::string summary = slurp(run_dir / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"interrupted\""), std::string::npos) << summary;
}

TEST(Faults, BadCaseFileNamesFileKeyValueAndFix) {
  const auto r = fsi("check", kCase, {"coupling.acceleration.kind=\"aitkn\""}, "badcase");
  EXPECT_EQ(r.code, 2) << r.output;
  // The value came from --set: the error cites that argument, not a line of the case.
  EXPECT_NE(r.output.find("--set coupling.acceleration.kind=\"aitkn\": "), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("`coupling.acceleration.kind` = \"aitkn\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Did you mean `aitken`?"), std::string::npos) << r.output;

  const auto missing = fsi("run", kCase, {"participants.solid.program=\"no-such-solver\""}, "noprog");
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("`participants.solid.program` = \"no-such-solver\""),
            std::string::npos)
      << missing.output;
  EXPECT_FALSE(fs::exists(missing.dir)) << "a refused case must not create a run folder";
}

// The programs a user starts by hand answer --help with their usage on stdout and status 0, and
// an unknown option with a message naming it and a non-zero status.
TEST(Faults, EveryProgramAnswersHelpAndNamesAnUnknownOption) {
  const fs::path dir = fresh_dir("help");
  auto run = [&](const std::string& prog, const std::string& arg, std::string& out) {
    const fs::path file = dir / (prog + ".out");
    const std::string cmd = "env -u PARTITA_ENDPOINT '" + binary(prog).string() + "' " + arg +
                            " > '" + file.string() + "' 2>&1";
    const int status = std::system(cmd.c_str());
    out = slurp(file);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  for (const std::string prog : {"fsi", "partita-coupler", "partita-fluid2d", "partita-solid"}) {
    std::string out;
    EXPECT_EQ(run(prog, "--help", out), 0) << prog << ": " << out;
    EXPECT_NE(out.find("usage: " + prog), std::string::npos) << prog << ": " << out;
    EXPECT_NE(run(prog, "--no-such-option", out), 0) << prog << ": " << out;
  }
  std::string out;
  run("partita-fluid2d", "--help", out);
  for (const char* option : {"--cells", "--spacing", "--end", "--output", "--initial",
                             "--initial-time", "--quiet", "Exit status"})
    EXPECT_NE(out.find(option), std::string::npos) << option << " is not described:\n" << out;
  EXPECT_EQ(run("partita-fluid2d", "case.toml --bogus", out), 2) << out;
  EXPECT_NE(out.find("unknown option `--bogus`"), std::string::npos) << out;
}
