// How much a peer without the token can make the coupler hold while the hub is not reading
// (the coupler busy between two reads: mapping set-up, acceleration, output). ZeroMQ's I/O
// thread keeps accepting frames of a connection until the socket's receive queue for it is
// full (ZMQ_RCVHWM = wire::kReceiveQueueFrames frames of at most wire::kFrameBytes,
// ZMQ_MAXMSGSIZE) plus the frame it is decoding. With 16 frames that was 17 MiB a connection
// (measured 17.5 MiB); with 1 it is 2 MiB (measured 2.4 MiB). The hub runs in a child process that
// never reads, the stranger in this one, so the child's resident memory is the coupler's queue
// alone.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <zmq.hpp>

#include "coupler/transport/hub.hpp"
#include "partita/interfaces/framing.hpp"
#include "test_support.hpp"

namespace w = partita::wire;
using partita::coupler::Hub;
using partita::test::TempDir;

namespace {

double rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6));
  return -1;
}

}  // namespace

TEST(HubStrangerQueue, AStrangersConnectionQueuesAtMostTwoFramesWhileTheHubIsBusy) {
  TempDir dir;
  const std::string endpoint = dir.ipc();
  const pid_t hub_pid = ::fork();  // before any ZeroMQ context exists in this process
  ASSERT_GE(hub_pid, 0);
  if (hub_pid == 0) {
    try {
      Hub::Options o;
      o.endpoint = endpoint;
      o.token = "secret-token";
      o.join_timeout_seconds = 30;
      o.response_timeout_seconds = 30;
      o.log = [](const std::string&) {};
      Hub hub(o, {"solid"});
      std::this_thread::sleep_for(std::chrono::seconds(60));  // busy: never reads (killed below)
    } catch (...) {
      _exit(1);
    }
    _exit(0);
  }
  const std::string sock = dir.path() + "/coupler.sock";
  for (int i = 0; i < 250 && !std::filesystem::exists(sock); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(sock));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double before = rss_kb(hub_pid);
  double after = before;
  int accepted = 0;
  {
    zmq::context_t ctx{1};
    zmq::socket_t stranger(ctx, zmq::socket_type::dealer);
    stranger.set(zmq::sockopt::linger, 0);
    stranger.set(zmq::sockopt::sndtimeo, 200);
    stranger.set(zmq::sockopt::sndhwm, 1);
    stranger.connect(endpoint);
    // 64 MiB in frames of the largest size the hub accepts, as fast as they are taken.
    std::vector<std::byte> frame(w::kFrameBytes, std::byte{0x5a});
    // (Three sends in a row held back 200 ms each: nothing more is taken.)
    for (int i = 0, refused = 0; i < 64 && refused < 3; ++i) {
      if (stranger.send(zmq::buffer(frame.data(), frame.size()), zmq::send_flags::none)) {
        ++accepted;
        refused = 0;
      } else {
        ++refused;
      }
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));  // everything that can move has
    after = rss_kb(hub_pid);
  }
  ::kill(hub_pid, SIGKILL);
  ::waitpid(hub_pid, nullptr, 0);
  ASSERT_GT(before, 0);
  ASSERT_GT(after, 0) << "the hub's process ended early";
  const double queued_mib = (after - before) / 1024;
  std::cout << "[ measured ] hub VmRSS " << before << " kB -> " << after << " kB (+" << queued_mib
            << " MiB); the stranger's socket took " << accepted << " of 64 frames\n";
  // Bound: the receive queue (kReceiveQueueFrames frames) and the frame being decoded, of
  // kFrameBytes each, plus 1 MiB for the kernel's socket buffers and the allocator (measured
  // 0.44 MiB above the frames with 1 frame queued, 0.48 MiB with 16).
  const double bound = (w::kReceiveQueueFrames + 1) * (w::kFrameBytes / 1048576.0) + 1.0;
  EXPECT_LE(w::kReceiveQueueFrames, 1) << "a stranger may queue more than 2 frames";
  EXPECT_LT(queued_mib, bound);
  EXPECT_LT(accepted, 64) << "the stranger was never held back";
}
