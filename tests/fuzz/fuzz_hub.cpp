// libFuzzer target: the coupler's message handling. A real Hub runs join() in a thread (it
// waits for participants `fluid` and `solid` that never complete a handshake) while each input is
// sent to it as a ZeroMQ message from a DEALER: byte 0 chooses how the rest is cut into 1-4
// frames. The hub must answer or ignore, never crash, never stop serving: every 64 inputs a
// well-formed Hello with a wrong token must still get a reply.
//
// join() may end legitimately: an Error (or an early Finalize) from a joined participant stops
// the run with that participant's reason, as it should. The thread then starts a fresh Hub on the
// same endpoint (the dealers reconnect), as a new run of the coupler would be; only a crash, a
// hang or join() returning (every participant joined) is a finding.
//
// The token is drawn at random when the harness starts, so neither the seeds nor anything the
// fuzzer can learn hold it. With a fixed token the seeds also carried (once "the-right-token"),
// a seed Hello as `solid` from a fresh connection joined after a bit-7 input had joined `fluid`:
// join() returned, the hub ended, and the liveness check reported a hub that stopped answering
// (a rare CI failure, seed 3371747047). tests/fuzz/CMakeLists.txt replays that sequence
// (fuzz.hub_sequence).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>
#include <zmq.hpp>

#include "coupler/transport/hub.hpp"
#include "partita/interfaces/wire.hpp"

namespace w = partita::wire;

namespace {
zmq::context_t* g_ctx = nullptr;
zmq::socket_t* g_dealer = nullptr;
std::uint64_t g_inputs = 0;
std::string g_endpoint;
std::string g_token;
std::atomic<std::uint64_t> g_hub_ends{0};  // runs of the hub that ended legitimately

std::string random_token() {
  std::random_device rd;
  std::ostringstream out;
  out << std::hex;
  for (int i = 0; i < 4; ++i) out << rd();
  return "fuzz-" + out.str();
}

// A fresh DEALER connected to the hub (its previous one, if any, closed first).
void fresh_dealer() {
  delete g_dealer;
  g_dealer = new zmq::socket_t(*g_ctx, zmq::socket_type::dealer);
  g_dealer->set(zmq::sockopt::linger, 0);
  g_dealer->connect(g_endpoint);
}

bool await_reply(int ms) {
  zmq::pollitem_t item{g_dealer->handle(), 0, ZMQ_POLLIN, 0};
  bool got = false;
  while (zmq::poll(&item, 1, std::chrono::milliseconds(got ? 0 : ms)) > 0) {
    zmq::message_t m;
    if (!g_dealer->recv(m, zmq::recv_flags::dontwait)) break;
    got = true;
  }
  return got;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  char tmpl[] = "/tmp/partita-fuzz-hub-XXXXXX";
  if (!mkdtemp(tmpl)) std::abort();
  const std::string endpoint = std::string("ipc://") + tmpl + "/hub.sock";
  g_endpoint = endpoint;
  g_token = random_token();
  std::thread([endpoint, token = g_token] {
    for (int run = 1;; ++run) {
      try {
        partita::coupler::Hub::Options o;
        o.endpoint = endpoint;
        o.token = token;
        o.join_timeout_seconds = 1e6;
        o.log = [](const std::string&) {};
        partita::coupler::Hub hub(o, {"fluid", "solid"});
        hub.join();
        // Only a peer with the token can join both, and only the harness has it.
        std::cerr << "hub run " << run << ": join() returned, every participant joined (the "
                     "token leaked to the fuzzer?)" << std::endl;
        std::abort();
      } catch (const std::exception&) {
        // A legitimate end of the run (a participant's Error, an early Finalize): start again.
        g_hub_ends.fetch_add(1);
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
  }).detach();
  g_ctx = new zmq::context_t;
  fresh_dealer();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The token is random and compared in constant time, so the fuzzer cannot learn it: with bit
  // 7 of byte 0 set, a fresh peer first joins properly as `fluid` (or is refused as a duplicate),
  // and the input then exercises what a joined peer may send while its Hello is unanswered (the
  // hub never sends Welcome here): refusals, and an Error or Finalize that ends the run.
  if (data[0] & 0x80) {
    fresh_dealer();
    const auto hello = w::encode(w::Hello{"fluid", g_token, {{"tube", 1, {0.0, 1.0}}}});
    g_dealer->send(zmq::buffer(hello.data(), hello.size()), zmq::send_flags::none);
  }
  const int frames = 1 + data[0] % 4;
  std::size_t offset = 1;
  const std::size_t rest = size - 1;
  for (int f = 0; f < frames; ++f) {
    const std::size_t len = f + 1 == frames ? size - offset : rest / frames;
    zmq::message_t m(data + offset, len);
    offset += len;
    g_dealer->send(m, f + 1 == frames ? zmq::send_flags::none : zmq::send_flags::sndmore);
  }
  await_reply(5);
  if (++g_inputs % 64 == 0) {
    // Sent up to three times: a Hello written into the connection of a hub that has just ended
    // is lost with it (the dealer reconnects to the next one within ~100 ms).
    const auto hello = w::encode(w::Hello{"fluid", "a-wrong-token", {}});
    bool answered = false;
    for (int attempt = 0; attempt < 3 && !answered; ++attempt) {
      g_dealer->send(zmq::buffer(hello.data(), hello.size()), zmq::send_flags::none);
      answered = await_reply(2000);
    }
    if (!answered) {
      std::cerr << "the hub stopped answering after " << g_inputs << " inputs ("
                << g_hub_ends.load() << " runs of it ended legitimately before)" << std::endl;
      std::abort();
    }
  }
  return 0;
}
