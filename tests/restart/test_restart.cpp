// Restart from checkpoints, end to end, as a user does it: `fsi run` of the elastic tube with
// run.checkpoint_interval set, every process of the run killed with SIGKILL at a random window
// after the first checkpoint (a crash: nothing is told), `fsi run --restart RUN_DIR`, and the
// whole interface history compared with an uninterrupted run of the same case.
//
// Tolerance: none. interface.h5 is compared with == (every double of /time and /fields/*), and
// coupling.csv and iterations.csv line by line, except coupling.csv's last column (wall_seconds,
// a timing). The restarted run repeats exactly the operations of the uninterrupted one from the
// same doubles (the coupler's state and the participants' state blobs are stored bit for bit),
// so any difference is a bug, not round-off.
//
// The seed of the kill window is printed (and taken from PARTITA_RESTART_SEED when set), so a
// failure can be repeated.
//
// Every restart must continue from the NEWEST checkpoint: the summary's restarted_from_window
// and the coupler's "restart: continuing from" line are compared with the highest w<N>.h5.
//
// Refusals: no checkpoint, a truncated one, one from another case (an edited coupling value),
// one of another format or protocol version, one whose participant state or coupler state was
// changed after it was written (a byte flipped: the checksums). Each must exit 2 with a message
// naming the file and the reason, and leave the run folder exactly as it was (names, sizes,
// contents and modification times of every file, compared before and after). A participant that
// refuses a checkpoint-valid state at restart fails the run, and leaves the outputs
// (coupling.csv, iterations.csv, interface.h5, checkpoints/) as they were.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <random>
#include <thread>

#include "coupler/output/checkpoint.hpp"
#include "restart/restart_support.hpp"

using namespace partita::testing;

namespace {

const fs::path kCase = source("cases/elastic_tube_1d");
constexpr int kWindows = 30;   // end_time 0.3 s of 0.01 s windows: about 1 s per run
constexpr int kInterval = 5;   // checkpoints at the start of windows 5, 10, ..., 25

std::vector<std::string> sets_for(const std::string& method) {
  std::vector<std::string> s{"run.end_time=0.3", "run.checkpoint_interval=" + std::to_string(kInterval)};
  if (method == "serial-explicit") {
    // A stiffer wall: explicit coupling of the reference tube (|lambda| ~ 55) diverges.
    s.insert(s.end(), {"coupling.scheme=serial-explicit", "coupling.max_iterations=1",
                       "participants.solid.settings.young_modulus=1e8"});
  } else {
    s.push_back("coupling.acceleration.kind=" + method);
  }
  return s;
}

std::string command_line(const fs::path& run_dir, const std::vector<std::string>& sets) {
  std::string cmd = "'" + binary("fsi").string() + "' run '" + kCase.string() +
                    "' --quiet --run-dir '" + run_dir.string() + "'";
  for (const auto& s : sets) cmd += " --set '" + s + "'";
  return cmd;
}

Shell restart(const fs::path& run_dir) {
  return shell("'" + binary("fsi").string() + "' run --restart '" + run_dir.string() + "' --quiet",
               run_dir.parent_path() / ("restart-" + std::to_string(::time(nullptr)) + ".out"));
}

void expect_same_history(const fs::path& a, const fs::path& b, int interface_rows) {
  for (const std::string ds : {"/time", "/fields/pressure", "/fields/area"}) {
    const Eigen::MatrixXd x = dataset(a, ds), y = dataset(b, ds);
    ASSERT_EQ(x.rows(), interface_rows) << ds;
    ASSERT_EQ(x.rows(), y.rows()) << ds;
    ASSERT_EQ(x.cols(), y.cols()) << ds;
    int differ = 0;
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      for (Eigen::Index j = 0; j < x.cols(); ++j) differ += x(i, j) != y(i, j);
    EXPECT_EQ(differ, 0) << ds << ": max |difference| " << (x - y).cwiseAbs().maxCoeff();
  }
  const auto ca = lines(a / "coupling.csv", true), cb = lines(b / "coupling.csv", true);
  ASSERT_EQ(ca.size(), static_cast<std::size_t>(kWindows + 1));
  EXPECT_EQ(ca, cb) << "coupling.csv";
  EXPECT_EQ(lines(a / "iterations.csv", false), lines(b / "iterations.csv", false))
      << "iterations.csv";
}

// The restart continued from the newest checkpoint, `newest`.
void expect_restarted_from(const fs::path& run_dir, long newest, const std::string& output) {
  ASSERT_GT(newest, 0);
  EXPECT_EQ(summary_number(run_dir, "restarted_from_window"), newest);
  const std::string line = "restart: continuing from " +
                           (run_dir / "checkpoints" / ("w" + std::to_string(newest) + ".h5")).string() +
                           " (start of window " + std::to_string(newest) + ",";
  EXPECT_NE(output.find(line), std::string::npos) << "missing `" << line << "` in:\n" << output;
}

unsigned seed() {
  if (const char* s = std::getenv("PARTITA_RESTART_SEED")) return static_cast<unsigned>(std::atoll(s));
  return static_cast<unsigned>(std::random_device{}());
}

void kill_and_restart(const std::string& method, const std::vector<std::string>& extra = {},
                      int interface_rows = kWindows) {
  auto sets = sets_for(method);
  sets.insert(sets.end(), extra.begin(), extra.end());
  // Runs of one method with different extra settings get folders of their own (ctest -j).
  std::string joined;
  for (const auto& e : extra) joined += e + ";";
  const std::string tag =
      extra.empty() ? "" : "-" + std::to_string(std::hash<std::string>{}(joined) % 100000);
  const fs::path base = fresh_dir("restart-" + method + tag);
  const fs::path whole = base / "whole", cut = base / "cut";
  const Shell w = shell(command_line(whole, sets), base / "whole.out");
  ASSERT_EQ(w.code, 0) << w.output;

  const unsigned s = seed();
  std::mt19937 rng(s);
  // After the first checkpoint and before the last window. The checkpoint of window kInterval is
  // written once that window has been accepted, just after its coupling.csv row: only the next
  // window's row (kInterval + 2 rows) proves it is on disk.
  const int kill_after = std::uniform_int_distribution<int>(kInterval + 2, kWindows - 2)(rng);
  std::cout << "[ restart ] " << method << ": seed " << s << " (PARTITA_RESTART_SEED), kill after "
            << kill_after << " windows" << std::endl;
  const int at = run_and_kill(cut, command_line(cut, sets), kill_after);
  ASSERT_GE(at, kill_after) << "the run ended before it could be killed";
  ASSERT_LT(rows(cut / "coupling.csv"), kWindows + 1) << "the run completed before the kill";
  ::testing::Test::RecordProperty("killed_after_windows", at);

  // A write cut short leaves only a .tmp, with the highest window of all: never read.
  std::ofstream(cut / "checkpoints" / "w99.h5.tmp") << "half a checkpoint";
  const long newest = newest_checkpoint(cut);
  const Shell r = restart(cut);
  ASSERT_EQ(r.code, 0) << r.output << "\ncoupler.log:\n" << slurp(cut / "coupler.log");
  expect_restarted_from(cut, newest, r.output);
  expect_same_history(whole, cut, interface_rows);
  EXPECT_NE(slurp(cut / "summary.json").find("\"status\": \"completed\""), std::string::npos);
  EXPECT_EQ(summary_number(cut, "windows"), kWindows);
  EXPECT_GE(summary_number(cut, "restarted_from_window"), kInterval);
  EXPECT_EQ(summary_number(cut, "iterations"), summary_number(whole, "iterations"));
}

// --- refusals ---

// A finished run with checkpoints (or without, interval 0), for the refusal tests.
fs::path finished_run(const std::string& tag, int interval) {
  const fs::path dir = fresh_dir("refuse-" + tag) / "run";
  const Shell r = shell(command_line(dir, {"run.end_time=0.12", "run.checkpoint_interval=" +
                                                                      std::to_string(interval)}),
                        dir.parent_path() / "fsi.out");
  EXPECT_EQ(r.code, 0) << r.output;
  return dir;
}

void expect_refused(const fs::path& dir, const std::vector<std::string>& says) {
  const std::string before = folder_state(dir);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a rewrite would move mtimes
  const Shell r = restart(dir);
  EXPECT_EQ(r.code, 2) << r.output;
  std::cout << "[ refused ] " << r.output;
  if (fs::exists(dir / "case.toml")) {
    EXPECT_NE(r.output.find("nothing in the run folder was changed"), std::string::npos);
  }
  for (const auto& s : says) EXPECT_NE(r.output.find(s), std::string::npos) << "missing `" << s << "` in:\n" << r.output;
  EXPECT_EQ(folder_state(dir), before) << "a refused restart changed the run folder";
}

// Only the outputs (what a restart continues) of folder_state(): the logs and summary.json of a
// restart that failed after it had started are the record of that attempt.
std::string outputs_state(const fs::path& dir) {
  std::istringstream in(folder_state(dir));
  std::string line, out;
  for (const std::string keep : {"coupling.csv ", "iterations.csv ", "interface.h5 ", "checkpoints"}) {
    in.clear();
    in.seekg(0);
    while (std::getline(in, line))
      if (line.rfind(keep, 0) == 0) out += line + "\n";
  }
  return out;
}

}  // namespace

TEST(Restart, KilledSerialExplicitRunContinuesBitForBit) { kill_and_restart("serial-explicit"); }
TEST(Restart, KilledAitkenRunContinuesBitForBit) { kill_and_restart("aitken"); }
TEST(Restart, KilledIqnIlsRunContinuesBitForBit) { kill_and_restart("iqn-ils"); }
// IQN-IMVJ with the case's RS-SVD table (chunk 8: restarts fall in windows 8-30, across the
// checkpoints) and with the dense Jacobian, which goes through the checkpoint as 100 x 100 values.
TEST(Restart, KilledIqnImvjRunContinuesBitForBit) { kill_and_restart("iqn-imvj"); }
TEST(Restart, KilledIqnImvjDenseRunContinuesBitForBit) {
  kill_and_restart("iqn-imvj", {"coupling.acceleration.iqn-imvj.restart=none"});
}

// The solid in Python (solid/tube/python): its state blob comes from the Python module's
// StateWriter, and the restart is as exact.
TEST(Restart, KilledRunWithPythonSolidContinuesBitForBit) {
  if (std::system("/usr/bin/python3 -c 'import zmq' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 cannot import zmq (Debian package python3-zmq)";
  }
  kill_and_restart("iqn-ils", {"participants.solid.program=\"" +
                               source("solid/tube/python/tube_law_solid.py").string() + "\""});
}

// interface.h5 every 4th window (and the last): the restart keeps exactly the rows written
// before the checkpoint's window, 7 of windows 4 .. 28 and the last, 30.
TEST(Restart, KilledRunWithOutputIntervalContinuesBitForBit) {
  kill_and_restart("aitken", {"run.output_interval=4"}, kWindows / 4 + 1);
}

// Killed, restarted, killed again later, restarted again: the second restart continues from a
// checkpoint the first restart wrote, and the history is still the uninterrupted one.
TEST(Restart, KilledTwiceContinuesBitForBit) {
  const auto sets = sets_for("iqn-ils");
  const fs::path base = fresh_dir("restart-twice");
  const fs::path whole = base / "whole";
  ASSERT_EQ(shell(command_line(whole, sets), base / "whole.out").code, 0);
  // The kills are timed by polling coupling.csv, and on a loaded machine a kill can land several
  // windows late (a window takes ~30 ms; it once failed under load 8 with fixed kill points).
  // What the test needs: the first run is killed before it ends, and the restarted run writes a
  // checkpoint of its own before it is killed too. An attempt whose kill came after the run had
  // ended is repeated with a fresh run folder, at most three times.
  for (int attempt = 1; attempt <= 3; ++attempt) {
    const fs::path cut = base / ("cut" + std::to_string(attempt));
    if (run_and_kill(cut, command_line(cut, sets), 8) < 0 || rows(cut / "coupling.csv") >= kWindows)
      continue;
    const long first = newest_checkpoint(cut);
    ASSERT_GE(first, kInterval) << "killed after 8 windows, yet no checkpoint";
    // Past the next checkpoint the restarted run writes, by two windows.
    const int second_kill = static_cast<int>(first) + kInterval + 2;
    if (second_kill >= kWindows) continue;
    const std::string again =
        "'" + binary("fsi").string() + "' run --restart '" + cut.string() + "' --quiet";
    if (run_and_kill(cut, again, second_kill) < 0 || rows(cut / "coupling.csv") >= kWindows)
      continue;
    const long newest = newest_checkpoint(cut);
    ASSERT_GT(newest, first) << "the restarted run was killed before it wrote a checkpoint";
    const Shell r = restart(cut);
    ASSERT_EQ(r.code, 0) << r.output;
    expect_restarted_from(cut, newest, r.output);
    EXPECT_GT(summary_number(cut, "restarted_from_window"), first) << r.output;
    expect_same_history(whole, cut, kWindows);
    ::testing::Test::RecordProperty("attempts", attempt);
    return;
  }
  FAIL() << "in three attempts every kill came after the run had ended (the machine is too loaded "
            "for this test's timing)";
}

TEST(RestartRefused, NoCheckpoint) {
  const fs::path dir = finished_run("none", 0);
  expect_refused(dir, {"cannot restart " + dir.string(), "holds no checkpoint",
                       "checkpoint_interval = 0"});
}

TEST(RestartRefused, TruncatedCheckpoint) {
  const fs::path dir = finished_run("truncated", 4);  // checkpoints w4, w8
  const fs::path w8 = dir / "checkpoints" / "w8.h5";
  ASSERT_TRUE(fs::exists(w8));
  fs::resize_file(w8, fs::file_size(w8) / 2);
  expect_refused(dir, {w8.string() + " cannot be used", "HDF5 cannot open it",
                       "move this file away", "w4.h5"});
}

TEST(RestartRefused, CheckpointOfAnotherCase) {
  const fs::path dir = finished_run("other-case", 4);
  // The effective case edited after the run: one coupling value.
  std::string text = slurp(dir / "case.toml");
  const auto at = text.find("max_iterations = 100");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 20, "max_iterations = 99");
  std::ofstream(dir / "case.toml") << text;
  expect_refused(dir, {(dir / "checkpoints" / "w8.h5").string(), "written by another case",
                       "[coupling]"});
}

TEST(RestartRefused, CheckpointOfAnotherFormatVersion) {
  const fs::path dir = finished_run("format", 4);
  const fs::path w8 = dir / "checkpoints" / "w8.h5";
  {
    H5::H5File f(w8.string(), H5F_ACC_RDWR);
    const long long v = 99;
    f.openGroup("/").openAttribute("format").write(H5::PredType::NATIVE_LLONG, &v);
  }
  expect_refused(dir, {w8.string(), "checkpoint format 99", "reads formats 2 to 4"});
}

TEST(RestartRefused, CheckpointOfAnotherProtocolVersion) {
  const fs::path dir = finished_run("protocol", 4);
  const fs::path w8 = dir / "checkpoints" / "w8.h5";
  {
    H5::H5File f(w8.string(), H5F_ACC_RDWR);
    const long long v = 1;
    f.openGroup("/").openAttribute("protocol").write(H5::PredType::NATIVE_LLONG, &v);
  }
  expect_refused(dir, {w8.string(), "protocol version 1"});
}

// A byte of the solid's state blob flipped after the checkpoint was written (the HDF5 file is
// still valid): refused by the blob's checksum, naming the participant and the file, before
// anything is started or written.
TEST(RestartRefused, ParticipantStateChangedAfterItWasWritten) {
  const fs::path dir = finished_run("blob", 4);
  const fs::path w8 = dir / "checkpoints" / "w8.h5";
  {
    H5::H5File f(w8.string(), H5F_ACC_RDWR);
    H5::DataSet ds = f.openDataSet("/participants/solid");
    auto blob = read_blob(ds);
    ASSERT_GT(blob.size(), 100u);
    blob[blob.size() / 2] ^= 0x10;
    ds.write(blob.data(), H5::PredType::NATIVE_UINT8);
  }
  expect_refused(dir, {w8.string() + " cannot be used", "the state of participant `solid`",
                       "does not match its checksum", "FNV-1a 64", "move this file away",
                       "w4.h5"});
}

// The same for the coupler's own datasets: one interface value changed.
TEST(RestartRefused, CouplerStateChangedAfterItWasWritten) {
  const fs::path dir = finished_run("scheme", 4);
  const fs::path w8 = dir / "checkpoints" / "w8.h5";
  {
    H5::H5File f(w8.string(), H5F_ACC_RDWR);
    H5::DataSet ds = f.openDataSet("/values/pressure");
    hsize_t n = 0;
    ds.getSpace().getSimpleExtentDims(&n);
    std::vector<double> v(n);
    ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    ASSERT_GT(n, 0u);
    v[n / 2] = std::nextafter(v[n / 2], 1e300);  // the smallest change there is
    ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
  }
  expect_refused(dir, {w8.string() + " cannot be used", "the coupler's state",
                       "does not match its checksum", "move this file away", "w4.h5"});
}

// A state blob whose checksum is right but that the participant refuses (cut short, checksum
// recomputed: as a participant of another version would find it): the solid fails at the
// restart, and nothing the restart continues was cut or rewritten: coupling.csv, iterations.csv,
// interface.h5 and the checkpoints are as they were (the outputs are cut only once the
// restart's first window has been accepted).
TEST(RestartRefused, ParticipantRefusingItsStateLeavesTheOutputsAlone) {
  const fs::path dir = finished_run("participant-refuses", 4);
  const fs::path w8 = dir / "checkpoints" / "w8.h5";
  partita::coupler::CheckpointHeader header;
  partita::coupler::read_checkpoint(w8, header);
  {
    H5::H5File f(w8.string(), H5F_ACC_RDWR);
    H5::Group parts = f.openGroup("/participants");
    std::vector<std::uint8_t> blob;
    {
      H5::DataSet ds = parts.openDataSet("solid");
      blob = read_blob(ds);
    }
    ASSERT_GT(blob.size(), 100u);
    blob.resize(blob.size() / 2);
    parts.unlink("solid");
    const hsize_t dims[1] = {blob.size()};
    H5::DataSet ds = parts.createDataSet("solid", H5::PredType::NATIVE_UINT8, H5::DataSpace(1, dims));
    ds.write(blob.data(), H5::PredType::NATIVE_UINT8);
    // The checksum as the coupler computes it (format 4: of the blob, its name, case, window).
    const std::string sum = partita::coupler::checksum_text(
        partita::coupler::participant_checksum(header, "solid", blob));
    H5::StrType t(H5::PredType::C_S1, sum.size());
    ds.createAttribute("fnv1a64", t, H5::DataSpace(H5S_SCALAR)).write(t, sum.c_str());
  }
  ASSERT_EQ(rows(dir / "coupling.csv"), 12);
  const std::string before = outputs_state(dir);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a rewrite would move mtimes
  const Shell r = restart(dir);
  std::cout << "[ failed ] " << r.output;
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("tube wall restart state"), std::string::npos)
      << "the solid did not say why:\n" << r.output;
  EXPECT_EQ(outputs_state(dir), before) << "a failed restart changed the run's outputs";
  EXPECT_EQ(rows(dir / "coupling.csv"), 12);
}

TEST(RestartRefused, NotARunFolder) {
  const fs::path dir = fresh_dir("refuse-not-run");
  std::ofstream(dir / "notes.txt") << "x\n";
  expect_refused(dir, {"not a run folder"});
}

// A participant that cannot save its state (Hello without CanSaveState) is refused at the start
// of a run with checkpoints, by name, not at the first checkpoint window.
TEST(RestartRefused, ParticipantThatCannotSaveItsState) {
  if (std::system("/usr/bin/python3 -c 'import zmq' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 cannot import zmq (Debian package python3-zmq)";
  }
  const fs::path base = fresh_dir("refuse-capability");
  const fs::path solid = source("tests/restart/solid_without_restart.py");
  const Shell r = shell(command_line(base / "run", {"run.end_time=0.1", "run.checkpoint_interval=5",
                                                    "participants.solid.program=\"" +
                                                        solid.string() + "\""}),
                        base / "fsi.out");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("`run.checkpoint_interval` = 5 asks for restart checkpoints, but "
                          "participant `solid` (program `" + solid.string() +
                          "`) cannot save its state"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(base / "run" / "coupling.csv")) << "the run started anyway";
}

// A restart of a run that is still going is refused (the coupler holds a lock on its folder),
// and the run goes on undisturbed to its end.
TEST(RestartRefused, RunStillGoing) {
  const fs::path dir = fresh_dir("refuse-running") / "run";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string cmd =
        command_line(dir, {"run.end_time=1.0", "run.checkpoint_interval=5"}) + " > /dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (rows(dir / "coupling.csv") < 12 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const Shell r = restart(dir);
  const int at = rows(dir / "coupling.csv");
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_LT(at, 100) << "the run ended before the restart was tried; the test proves nothing";
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("the run in this folder is still going"), std::string::npos) << r.output;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the running run was disturbed";
  EXPECT_EQ(rows(dir / "coupling.csv"), 100);
}
