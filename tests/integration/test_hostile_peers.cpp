// Hostile peers and lost processes around a real `fsi run`: a local process without the token
// flooding the coupler's socket with bad frames, a bind to every network interface, a coupler
// killed by SIGKILL, and the exit statuses of the shared table (partita/common/exit_status.hpp)
// as a script sees them.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <iostream>
#include <thread>
#include <zmq.hpp>

#include "integration/run_support.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/interfaces/framing.hpp"
#include "partita/interfaces/wire.hpp"

using namespace partita::testing;
namespace w = partita::wire;
namespace exit_status = partita::exit_status;

namespace {

const fs::path kCase = source("cases/elastic_tube_1d");

// `fsi ARGS...` started in the background, stdout and stderr to files beside the run folder.
struct Background {
  pid_t pid = -1;
  fs::path base = fresh_dir("peers");
  fs::path run = base / "run";
  explicit Background(const std::vector<std::string>& args) {
    std::string cmd = "exec '" + binary("fsi").string() + "' run '" + kCase.string() +
                      "' --quiet --run-dir '" + run.string() + "'";
    for (const auto& a : args) cmd += " '" + a + "'";
    cmd += " > '" + (base / "fsi.out").string() + "' 2> '" + (base / "fsi.err").string() + "'";
    pid = ::fork();
    if (pid == 0) {
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  // fsi's exit status (-1 when it did not exit within `seconds`, then it is killed).
  int wait(double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) != pid) {
      if (std::chrono::steady_clock::now() > deadline) {
        std::vector<pid_t> all;
        descendants(pid, all);
        for (pid_t p : all) ::kill(p, SIGKILL);
        ::waitpid(pid, nullptr, 0);
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string err() const { return slurp(base / "fsi.err"); }
  std::string out() const { return slurp(base / "fsi.out"); }
};

// The partita-coupler process among fsi's children (0 if there is none yet).
pid_t coupler_of(pid_t fsi) {
  std::vector<pid_t> all;
  descendants(fsi, all);
  for (pid_t p : all) {
    std::string comm = slurp("/proc/" + std::to_string(p) + "/comm");
    if (comm.rfind("partita-coupler", 0) == 0) return p;
  }
  return 0;
}

bool wait_for(const std::function<bool()>& ready, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!ready()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// Both participants started by hand (never, here): the coupler waits `join` seconds for them.
std::vector<std::string> alone(double join) {
  return {"--set", "participants.fluid.launch=\"external\"", "--set",
          "participants.solid.launch=\"external\"", "--set",
          "transport.join_timeout=" + std::to_string(join)};
}

}  // namespace

// A local process without the token sends 20000 bad frames of every kind (garbage, Hellos with
// wrong tokens and 2 kB names, 4 kB Error texts, requests before Hello) while the coupler waits
// for its participants. Before, every one was a line of coupler.log and of coupler.events
// (200 MB each in 2.4 s in the adversarial pass); the budget of hub.hpp (kUnjoinedLog*) keeps
// each under 256 lines of at most ~600 bytes, and summary.json counts the rest.
TEST(HostilePeers, FloodOfBadFramesFromAPeerWithoutTheTokenKeepsTheLogsSmall) {
  // The join timeout bounds how long the coupler reads the flood: with one frame queued per
  // connection (framing.hpp, kReceiveQueueFrames) the test failed once at a join timeout of 8 s
  // beside a parallel test suite (it took 10.8 s; 9.3 s when it passed); 20 s leaves a margin.
  Background fsi(alone(20));
  ASSERT_TRUE(wait_for([&] { return fs::exists(fsi.run / "coupler.sock"); }, 20))
      << fsi.out() << fsi.err();
  zmq::context_t ctx{1};
  zmq::socket_t s(ctx, zmq::socket_type::dealer);
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::sndhwm, 0);
  s.connect("ipc://" + (fsi.run / "coupler.sock").string());
  const std::vector<std::vector<std::byte>> frames{
      std::vector<std::byte>(64, std::byte{'x'}),
      w::encode(w::Hello{std::string(2000, 'n'), "guessed-token", {}}),
      w::encode(w::ErrorMsg{w::ErrorCode::ParticipantFailed, std::string(4000, 'e')}),
      w::encode(w::Finalize{}),
  };
  constexpr int kFrames = 20000;
  for (int i = 0; i < kFrames; ++i) {
    const auto& f = frames[static_cast<std::size_t>(i) % frames.size()];
    s.send(zmq::buffer(f.data(), f.size()), zmq::send_flags::none);
  }
  const int code = fsi.wait(60);
  EXPECT_EQ(code, exit_status::kCommunication) << fsi.err();  // the join timed out
  // 256 lines of at most 512 bytes plus the held-back note: 160 kB with room for the prefixes.
  constexpr std::uintmax_t kMaxLogBytes = 160 * 1024;
  for (const char* log : {"coupler.log", "coupler.events"}) {
    ASSERT_TRUE(fs::exists(fsi.run / log)) << log;
    EXPECT_LT(fs::file_size(fsi.run / log), kMaxLogBytes) << log;
  }
  // Every frame was read and answered or counted (the peer sent them all before the timeout).
  EXPECT_EQ(summary_number(fsi.run, "unjoined_frames"), kFrames) << slurp(fsi.run / "summary.json");
  EXPECT_GT(summary_number(fsi.run, "unjoined_lines_suppressed"), kFrames - 300.0);
  const std::string log = slurp(fsi.run / "coupler.log");
  EXPECT_NE(log.find("more lines about peers that have not joined were not logged"),
            std::string::npos);
  EXPECT_EQ(log.find(std::string(600, 'e')), std::string::npos) << "an Error text not cut";
}

// The coupler's peak resident memory (VmHWM, kB) from /proc.
double peak_kb(pid_t pid) {
  const std::string status = slurp("/proc/" + std::to_string(pid) + "/status");
  const auto at = status.find("VmHWM:");
  return at == std::string::npos ? std::nan("") : std::strtod(status.c_str() + at + 6, nullptr);
}

// One frame of 256 MiB, then a Hello of 256 MiB with a wrong token in frames of 1 MiB, from a
// peer without the token while the coupler waits for its participants. Before, ZeroMQ read
// every frame up to the 1 GiB limit whole: one 512 MiB frame took the coupler from 16 to 541 MB.
// Now no frame over 1 MiB is read (framing.hpp), the Hello is refused at its first frame and
// the rest dropped as they come: the peak grows by at most the receive queue of the
// connection (16 frames of 1 MiB) and the allocator's slack; 48 MB is that with a margin of 2.
TEST(HostilePeers, LargeFramesFromAPeerWithoutTheTokenDoNotRaiseTheCouplersMemory) {
  Background fsi(alone(10));
  ASSERT_TRUE(wait_for([&] { return fs::exists(fsi.run / "coupler.sock"); }, 20)) << fsi.err();
  const pid_t coupler = coupler_of(fsi.pid);
  ASSERT_GT(coupler, 0);
  const double before = peak_kb(coupler);
  {
    zmq::context_t ctx{1};
    const std::string endpoint = "ipc://" + (fsi.run / "coupler.sock").string();
    zmq::socket_t one(ctx, zmq::socket_type::dealer);
    one.set(zmq::sockopt::linger, 0);
    one.connect(endpoint);
    // A Hello (name, wrong token, no mesh) padded to 256 MiB, its header saying so.
    std::vector<std::byte> huge = w::encode(w::Hello{"fluid", "guessed", {}});
    huge.resize(std::size_t{256} << 20);
    const std::uint64_t body = huge.size() - w::kHeaderBytes;
    for (std::size_t i = 0; i < 8; ++i) huge[8 + i] = static_cast<std::byte>((body >> (8 * i)) & 0xff);
    one.send(zmq::buffer(huge.data(), huge.size()), zmq::send_flags::none);
    zmq::socket_t chunks(ctx, zmq::socket_type::dealer);
    chunks.set(zmq::sockopt::linger, 0);
    chunks.connect(endpoint);
    for (std::size_t at = 0; at < huge.size(); at += w::kFrameBytes)
      chunks.send(zmq::buffer(huge.data() + at, w::kFrameBytes), zmq::send_flags::none);
    std::this_thread::sleep_for(std::chrono::seconds(3));  // what was sent has been handled
  }
  const double after = peak_kb(coupler);
  EXPECT_LT(after - before, 48.0 * 1024) << "VmHWM " << before << " kB -> " << after << " kB";
  std::cout << "[ measured ] coupler VmHWM " << before << " kB -> " << after << " kB\n";
  EXPECT_EQ(fsi.wait(60), exit_status::kCommunication) << fsi.err();
  const std::string log = slurp(fsi.run / "coupler.log");
  EXPECT_NE(log.find("BadToken"), std::string::npos) << log;
}

// With transport.address = "0.0.0.0" the coupler listens on every interface: its warning must
// reach the user at the terminal (fsi's stderr, even with --quiet), not only coupler.log.
TEST(HostilePeers, ListeningOnEveryInterfaceIsWarnedAboutOnTheTerminal) {
  auto args = alone(1);
  for (const char* s : {"transport.kind=\"tcp\"", "transport.address=\"0.0.0.0\""}) {
    args.push_back("--set");
    args.push_back(s);
  }
  Background fsi(args);
  EXPECT_EQ(fsi.wait(60), exit_status::kCommunication) << fsi.err();
  const std::string err = fsi.err();
  EXPECT_NE(err.find("fsi: transport: warning: listening on every network interface"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("the token travels in clear text"), std::string::npos) << err;
}

// A coupler killed with SIGKILL (the OOM killer, a user) cannot write summary.json: fsi writes
// one saying so, naming the process and the signal, and the windows the run completed.
TEST(HostilePeers, SigkilledCouplerLeavesASummaryWrittenByFsi) {
  Background fsi({"--set", "run.end_time=100.0"});
  ASSERT_TRUE(wait_for([&] { return rows(fsi.run / "coupling.csv") >= 3; }, 60)) << fsi.err();
  const pid_t coupler = coupler_of(fsi.pid);
  ASSERT_GT(coupler, 0);
  ASSERT_EQ(::kill(coupler, SIGKILL), 0);
  EXPECT_EQ(fsi.wait(60), exit_status::kCommunication) << fsi.err();
  const std::string summary = slurp(fsi.run / "summary.json");
  for (const char* piece : {"\"status\": \"killed\"", "\"process\": \"coupler\"",
                            "\"signal\": 9,", "\"signal_name\": \"KILL\"", "\"written_by\": \"fsi\"",
                            "was killed by signal 9", "no summary.json from the coupler"}) {
    EXPECT_NE(summary.find(piece), std::string::npos) << piece << " in " << summary;
  }
  EXPECT_GE(summary_number(fsi.run, "windows"), 3) << summary;
  EXPECT_NE(fsi.err().find("the coupler was killed by signal 9"), std::string::npos) << fsi.err();
}

// A run folder on a disk that fills up (a 400 KiB tmpfs; mounting one needs root, skipped
// otherwise) with a checkpoint every window: the checkpoint that no longer fits stops the run
// with exit status 5 (a file system refusal) and a message saying the disk is full, no broken
// checkpoint or .tmp is left, and fsi says the run folder's file system is full, which is why
// the logs are empty.
TEST(HostilePeers, RunOnAFullDiskStopsSayingSoWithoutABrokenCheckpoint) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  const fs::path disk = fresh_dir("peers-full");
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=400k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  const std::string cmd = "'" + binary("fsi").string() + "' run '" + kCase.string() +
                          "' --quiet --run-dir '" + (disk / "run").string() +
                          "' --set run.checkpoint_interval=1 --set run.end_time=10.0 " +
                          // interface.h5 only at the end: the checkpoints are what fills the disk
                          "--set run.output_interval=100000 2> '" +
                          (disk.parent_path() / (disk.filename().string() + ".err")).string() +
                          "' > /dev/null";
  const int status = std::system(cmd.c_str());
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(disk / "run" / "checkpoints"))
    left.push_back(e.path().filename().string());
  ::umount(disk.c_str());
  const std::string err = slurp(disk.parent_path() / (disk.filename().string() + ".err"));
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, exit_status::kFiles) << err;
  EXPECT_NE(err.find("the disk is full"), std::string::npos) << err;
  EXPECT_NE(err.find("no checkpoint of window"), std::string::npos) << err;
  EXPECT_NE(err.find("the file system of the run folder is full"), std::string::npos) << err;
  EXPECT_FALSE(left.empty()) << "some checkpoints fit before the disk filled";
  for (const auto& f : left) EXPECT_EQ(f.find(".tmp"), std::string::npos) << f;
}

// interface.h5 outgrowing the disk (a 1200 KiB tmpfs; 500 tube cells make a row of 8 kB and a
// chunk of 256 kB a field): before, HDF5's flush failed half-way ("H5Fflush failed"), the
// coupler crashed in H5close (signal 11, fsi status 4) and h5py could not read the file ("address
// of object past end of allocation"). Now the room a row may take is checked before it is
// written: the run stops with status 5 and a message naming the file and "no space left", and
// interface.h5 keeps the rows written so far, readable.
TEST(HostilePeers, InterfaceHistoryOutgrowingTheDiskStopsTheRunAndStaysReadable) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  const fs::path disk = fresh_dir("peers-full-interface");
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=1200k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  const fs::path err_file = disk.parent_path() / (disk.filename().string() + ".err");
  const std::string cmd = "'" + binary("fsi").string() + "' run '" + kCase.string() +
                          "' --quiet --run-dir '" + (disk / "run").string() +
                          "' --set participants.fluid.settings.cells=500 --set "
                          "participants.solid.settings.cells=500 --set run.end_time=20.0 2> '" +
                          err_file.string() + "' > /dev/null";
  const int status = std::system(cmd.c_str());
  Eigen::MatrixXd area;
  bool readable = true;
  try {
    area = interface_field(disk / "run", "area");
  } catch (const std::exception&) {
    readable = false;
  }
  const bool damaged = fs::exists(disk / "run" / "interface.h5.damaged");
  ::umount(disk.c_str());
  const std::string err = slurp(err_file);
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, exit_status::kFiles) << err;
  EXPECT_NE(err.find("interface.h5: no space left on the device"), std::string::npos) << err;
  EXPECT_EQ(err.find("signal"), std::string::npos) << err;
  EXPECT_TRUE(readable) << "interface.h5 cannot be read after the disk filled";
  EXPECT_GT(area.rows(), 0) << "some rows fit before the disk filled";
  EXPECT_LT(area.rows(), 2000);
  EXPECT_EQ(area.cols(), 500);
  EXPECT_FALSE(damaged);
}

// The shared exit-status table as a script sees it from fsi: a case error is 2 wherever it is
// found, the participants' settings included (before, a misspelled setting gave 4, the status of
// a failed process).
TEST(HostilePeers, ExitStatusesFollowTheSharedTable) {
  struct Row {
    const char* what;
    std::vector<std::string> sets;
    int code;
    const char* expected;
  };
  const std::vector<Row> table{
      {"misspelled fluid setting", {"participants.fluid.settings.cels=100"}, exit_status::kBadInput,
       "cels"},
      {"misspelled solid setting", {"participants.solid.settings.young_modulos=1.0"},
       exit_status::kBadInput, "young_modulos"},
      {"case key out of range", {"coupling.max_iterations=0"}, exit_status::kBadInput,
       "max_iterations"},
  };
  for (const auto& row : table) {
    std::vector<std::string> args;
    for (const auto& s : row.sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    Background fsi(args);
    EXPECT_EQ(fsi.wait(60), row.code) << row.what << ": " << fsi.err();
    EXPECT_NE(fsi.err().find(row.expected), std::string::npos) << row.what << ": " << fsi.err();
  }
}
