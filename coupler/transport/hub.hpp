#pragma once
// The coupler's end of the wire: one ZeroMQ ROUTER socket that every participant connects to
// with a DEALER socket. Each participant always has at most one request outstanding (its Hello,
// Initial, Advance or Finalize); the coupler answers it when the scheme wants that participant to
// run, which is how serial schemes hold the second participant back.
//
// Call order:
//   Hub hub(options, {"fluid", "solid"});
//   auto hellos = hub.join();                         // all Hellos (bad tokens refused + logged)
//   hub.welcome(name, welcome) for each;  hub.collect_initial(name) for each;
//   loop: hub.post(name, step); ...; hub.collect(name) -> Advance
//   hub.finish();                                     // last Step had no kOngoing flag
// On any failure: hub.abort(reason) tells every participant with a request pending.
//
// What the hub checks itself (PROTOCOL.md section 6): tokens, names, message order, and that
// Initial/Advance carry exactly the Welcome's write fields with points(mesh) * components values
// (else Error(FieldMismatch) to the participant and CommunicationError here); welcome() refuses
// a Welcome naming a mesh the participant did not declare. It does not judge values (NaN), dt or
// Step contents: those are the scheme's. Calling out of order (post() with no request to answer,
// collect() before the Step that asks for it, finish() before the last Step) is a coupler bug
// and throws std::logic_error. A message longer than a frame (partita/interfaces/framing.hpp)
// is gathered frame by frame, judged on its first (a stranger's Hello by its token) and, if
// refused there, its other frames are dropped unread: no frame over 1 MiB is read at all.
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "partita/interfaces/wire.hpp"

namespace partita::coupler {

struct HubStats {
  std::uint64_t messages_sent = 0, messages_received = 0;
  std::uint64_t bytes_sent = 0, bytes_received = 0;
  double wait_seconds = 0;  // s, wall time spent blocked in collect_initial(), collect(), finish()
  // Frames from peers that had not joined (no valid Hello yet), and the log lines about them
  // that the budget below kept out of the log.
  std::uint64_t unjoined_frames = 0, unjoined_lines_suppressed = 0;
};

// What peers that have not joined can make the coupler write (PROTOCOL.md section 7): a burst
// of kUnjoinedLogBurst lines, then kUnjoinedLogPerSecond a second, at most kUnjoinedLogLines in
// all, each cut to kUnjoinedLogLineBytes. A flood of bad frames from a peer without the token
// thus adds at most ~130 kB to coupler.log and coupler.events; the rest is counted
// (HubStats::unjoined_lines_suppressed, summary.json).
inline constexpr double kUnjoinedLogBurst = 32;
inline constexpr double kUnjoinedLogPerSecond = 2;
inline constexpr std::uint64_t kUnjoinedLogLines = 256;
inline constexpr std::size_t kUnjoinedLogLineBytes = 512;

class Hub {
 public:
  struct Options {
    std::string endpoint;  // ipc://<run>/coupler.sock or tcp://127.0.0.1:port
    std::string token;
    double join_timeout_seconds = 60;
    double response_timeout_seconds = 600;  // longest a participant may take for one request
    std::size_t max_message_bytes = wire::kDefaultMaxMessageBytes;
    std::function<void(const std::string&)> log;  // diagnostics (refused peers, garbage)
    // Asked when a signal interrupts a wait: true stops the wait with a CommunicationError
    // (the coupler's SIGTERM handler sets what it reads), false goes on waiting.
    std::function<bool()> interrupted;
  };
  Hub(Options options, std::vector<std::string> participants);
  ~Hub();

  // The endpoint actually bound (tcp port 0 resolves to the chosen port).
  std::string endpoint() const;

  std::map<std::string, wire::Hello> join();
  void welcome(const std::string& participant, const wire::Welcome& w);
  wire::Initial collect_initial(const std::string& participant);
  void post(const std::string& participant, const wire::Step& step);
  // Waits for the participant's next Advance. Messages from others arriving meanwhile are
  // queued. Throws CommunicationError naming the participant on timeout, on an Error message
  // from any participant, or on an early Finalize. Garbage from anyone gets an Error reply and
  // is logged; the wait goes on.
  wire::Advance collect(const std::string& participant);
  void finish();
  void abort(const std::string& reason) noexcept;

  const HubStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace partita::coupler
