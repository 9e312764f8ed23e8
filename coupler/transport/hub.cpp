// The coupler's ROUTER end. Every incoming frame goes through handle(), which either files it as
// the pending request of a joined participant, answers it with an Error (garbage, strangers,
// messages at the wrong time: logged, never thrown), or throws CommunicationError when a joined
// participant has failed (its Error message, an early Finalize, fields that do not fit).
#include "coupler/transport/hub.hpp"
#include "coupler/transport/frames.hpp"

#include <sys/stat.h>
#include <sys/un.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <zmq.hpp>

#include "partita/common/printable.hpp"
#include "partita/common/strings.hpp"
#include "partita/interfaces/framing.hpp"

namespace partita::coupler {

namespace {

using Clock = std::chrono::steady_clock;
using wire::ErrorCode;
using wire::Type;

constexpr int kLingerMs = 1000;  // time the last Bye/Error may take to leave at close
// How long join() waits for the Error that follows a Hello declaring no mesh (a participant
// failing before its handshake): the Error sent right after it need not have arrived yet.
constexpr double kMeshlessGraceSeconds = 1.0;

// A peer's routing id for logs: ZeroMQ's generated ids are 5 binary bytes.
std::string peer_label(const std::string& id) {
  static const char* digits = "0123456789abcdef";
  std::string s = "peer 0x";
  for (unsigned char c : id.substr(0, 16)) {
    s += digits[c >> 4];
    s += digits[c & 0xf];
  }
  return s;
}

// Compares without an early exit, so response timing does not reveal how much of a guessed
// token was right.
bool same_token(const std::string& a, const std::string& b) {
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned>(x ^ y);
  }
  return diff == 0;
}

// At most `bytes` of a peer's text, cut at a character boundary, before it is escaped: an Error
// text or a claimed name can be as long as a whole message.
std::string clipped(const std::string& text, std::size_t bytes) {
  if (text.size() <= bytes) return text;
  std::size_t n = bytes;
  while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xc0) == 0x80) --n;
  return text.substr(0, n) + "... (" + std::to_string(text.size()) + " bytes)";
}

Clock::time_point deadline_after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

struct Hub::Impl {
  struct Peer {
    std::string name;
    std::string identity;  // ZeroMQ routing id; empty until its Hello is accepted
    bool joined = false;
    bool owes_reply = false;             // a request of this peer is unanswered
    std::optional<wire::Message> inbox;  // a request received and not yet collected
    Type expect = Type::Hello;           // the request this peer may send next
    wire::Hello hello;
    std::map<std::string, std::size_t> mesh_points;
    wire::Welcome welcome;
    std::string last_reply = "none yet";  // what it was last told, for timeout messages
    bool done = false;                    // sent Bye: nothing more is accepted from it
  };

  Options opt;
  zmq::context_t ctx{1};
  zmq::socket_t sock{ctx, zmq::socket_type::router};
  std::string bound;
  std::vector<std::string> order;  // participant names as given
  std::map<std::string, Peer> peers;
  std::map<std::string, Peer*> by_identity;
  HubStats stats;
  std::size_t refused = 0;  // Hellos refused during join, for the timeout message
  std::string last_refusal;
  // The log budget of peers that have not joined (kUnjoinedLog* in hub.hpp): a token bucket.
  double unjoined_tokens = kUnjoinedLogBurst;
  Clock::time_point unjoined_refill = Clock::now();
  std::uint64_t unjoined_lines = 0, unjoined_held_back = 0;
  // Messages in several frames (frames.hpp), reassembled or dropped by their first frame.
  FrameGatherer gatherer{0};

  void log(const std::string& s) const {
    if (!opt.log) return;
    try {
      opt.log(s);
    } catch (...) {
      // A failing log sink must not take the coupler down with it.
    }
  }

  // A line caused by a peer that has not joined: written while the budget lasts, else counted.
  // The next line written says how many were held back before it.
  void log_unjoined(const std::string& s) {
    const auto now = Clock::now();
    unjoined_tokens = std::min(kUnjoinedLogBurst,
                               unjoined_tokens + kUnjoinedLogPerSecond *
                                                     std::chrono::duration<double>(now - unjoined_refill).count());
    unjoined_refill = now;
    if (unjoined_lines >= kUnjoinedLogLines || unjoined_tokens < 1) {
      ++stats.unjoined_lines_suppressed;
      ++unjoined_held_back;
      return;
    }
    unjoined_tokens -= 1;
    ++unjoined_lines;
    std::string line = clipped(s, kUnjoinedLogLineBytes);
    if (unjoined_held_back)
      line += " [" + std::to_string(unjoined_held_back) +
              " more lines about peers that have not joined were not logged before this one]";
    unjoined_held_back = 0;
    if (unjoined_lines == kUnjoinedLogLines)
      line += " [the last line about peers that have not joined: " +
              std::to_string(kUnjoinedLogLines) +
              " is the limit; the rest are counted in summary.json, unjoined_lines_suppressed]";
    log(line);
  }

  // Says how many lines were held back since the last one written (at the end of the join, of
  // the run, at an abort), so a flood that stopped is still on record.
  void log_held_back() {
    if (!unjoined_held_back) return;
    log("transport: " + std::to_string(unjoined_held_back) +
        " more lines about peers that have not joined were not logged (" +
        std::to_string(stats.unjoined_frames) + " frames from such peers so far; the log budget " +
        "of unjoined peers is spent)");
    unjoined_held_back = 0;
  }

  Peer& peer(const std::string& name, const char* call) {
    const auto it = peers.find(name);
    if (it == peers.end())
      throw std::invalid_argument(
          "Hub::" + std::string(call) + ": " + backticked(name) +
          " is not a participant of this run (participants: " + join_quoted(order) + ")");
    return it->second;
  }

  // --- sending ---

  // Returns false when the peer is gone (ROUTER_MANDATORY) or its queue is full; never blocks.
  bool send_to(const std::string& identity, const wire::Message& m, bool req_envelope = false) {
    const std::size_t n = wire::encoded_size(m);
    zmq::message_t body(n);
    wire::encode_into(m, std::span<std::byte>(static_cast<std::byte*>(body.data()), n));
    try {
      zmq::message_t id(identity.data(), identity.size());
      if (!sock.send(id, zmq::send_flags::sndmore | zmq::send_flags::dontwait)) return false;
      if (req_envelope) sock.send(zmq::message_t(), zmq::send_flags::sndmore);
      sock.send(body, zmq::send_flags::none);
    } catch (const zmq::error_t&) {
      return false;  // EHOSTUNREACH: the peer disconnected
    }
    ++stats.messages_sent;
    stats.bytes_sent += n;
    return true;
  }

  // Answers garbage or a refused request: an Error reply plus a log line. Never throws.
  void refuse(const std::string& identity, ErrorCode code, const std::string& text,
              const std::string& who, bool req_envelope = false) {
    const bool joined = by_identity.count(identity) != 0;
    const auto note = [&](const std::string& line) { joined ? log(line) : log_unjoined(line); };
    note("transport: refused " + who + ": " + wire::error_code_name(code) + ": " + text);
    bool sent = false;
    try {
      sent = send_to(identity, wire::ErrorMsg{code, text}, req_envelope);
    } catch (...) {
      sent = false;
    }
    if (!sent) note("transport: could not send the Error reply to " + who + " (disconnected)");
  }

  // Sends a reply the scheme depends on; throws when the participant is unreachable.
  void reply(Peer& p, const wire::Message& m) {
    if (!send_to(p.identity, m))
      throw CommunicationError("coupler: participant " + backticked(p.name) +
                               " is no longer connected; could not send it " +
                               wire::type_name(wire::type_of(m)));
    p.owes_reply = false;
  }

  // --- receiving ---

  // Waits until one message has been handled or the deadline passed (returns false). With
  // `nowait`, handles one message only if one is already there.
  bool pump(Clock::time_point deadline, bool nowait = false) {
    zmq_pollitem_t item{sock.handle(), 0, ZMQ_POLLIN, 0};
    for (;;) {
      if (opt.interrupted && opt.interrupted()) {  // a signal that came between two waits
        throw CommunicationError("coupler: interrupted by a signal while waiting for participants");
      }
      auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
      if (nowait) left = std::chrono::milliseconds(0);
      if (left.count() <= 0 && !nowait) return false;
      // Wait in slices of at most 100 ms, so a signal that lands between the check above and
      // the poll (no EINTR then) is seen within 100 ms instead of at the deadline: fsi's Ctrl-C
      // stops the participants too, so no message would come to end the wait (a flaky
      // Faults.CtrlCStopsEverythingCleanly: the coupler was SIGKILLed after the 5 s grace
      // without its summary).
      const auto slice = std::min(left, std::chrono::milliseconds(100));
      int rc = 0;
      try {
        rc = zmq::poll(&item, 1, slice);
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) {
          if (opt.interrupted && opt.interrupted()) {
            throw CommunicationError("coupler: interrupted by a signal while waiting for "
                                     "participants");
          }
          continue;
        }
        throw CommunicationError(std::string("coupler: polling the hub socket failed: ") +
                                 e.what());
      }
      if (rc > 0) break;
      if (nowait) return false;
    }
    std::vector<zmq::message_t> frames;
    try {
      do {
        frames.emplace_back();
        if (!sock.recv(frames.back(), zmq::recv_flags::dontwait)) frames.pop_back();
      } while (!frames.empty() && frames.back().more());
    } catch (const zmq::error_t& e) {
      throw CommunicationError(std::string("coupler: receiving on the hub socket failed: ") +
                               e.what());
    }
    if (frames.empty()) return true;  // spurious wake-up
    for (const auto& f : frames) stats.bytes_received += f.size();
    handle(frames);
    return true;
  }

  void handle(std::vector<zmq::message_t>& frames) {
    const std::string identity(static_cast<const char*>(frames[0].data()), frames[0].size());
    const auto known = by_identity.find(identity);
    Peer* p = known == by_identity.end() ? nullptr : known->second;
    const std::string who = p ? "participant " + backticked(p->name) : peer_label(identity);
    if (!p) ++stats.unjoined_frames;

    if (frames.size() != 2) {
      // A REQ socket puts an empty delimiter frame first: answer in kind so it can read why.
      const bool req = frames.size() == 3 && frames[1].size() == 0;
      refuse(identity, ErrorCode::Malformed,
             req ? "REQ sockets are not supported: connect with a DEALER socket and send each "
                   "message as one frame"
                 : "expected one frame per message, got " + std::to_string(frames.size() - 1),
             who, req);
      return;
    }
    std::span<const std::byte> body(static_cast<const std::byte*>(frames[1].data()),
                                    frames[1].size());
    std::vector<std::byte> assembled;
    const bool whole = gatherer.add(
        identity, p != nullptr, body, assembled,
        [&](ErrorCode code, const std::string& text) { refuse(identity, code, text, who); },
        [&](const std::string& name, const std::string& token) {
          return token_accepted(identity, name, token);
        });
    if (!whole) return;  // more frames of it are due, or it was refused
    if (!assembled.empty()) body = assembled;
    ++stats.messages_received;
    wire::Message m;
    try {
      m = wire::decode(body, opt.max_message_bytes);
    } catch (const wire::ProtocolError& e) {
      refuse(identity, e.code(), e.what(), who);
      return;
    }
    const Type t = wire::type_of(m);

    if (!p) {
      if (auto* h = std::get_if<wire::Hello>(&m)) {
        hello(identity, std::move(*h));
      } else if (auto* e = std::get_if<wire::ErrorMsg>(&m)) {
        // Never answer an Error with an Error: two confused ends would ping-pong forever.
        log_unjoined("transport: Error from " + who + " that has not joined (" +
                     wire::error_code_name(e->code) +
                     "): " + printable(clipped(e->text, kUnjoinedLogLineBytes)));
      } else {
        refuse(identity, ErrorCode::Unexpected,
               std::string("got ") + wire::type_name(t) +
                   " from a peer that has not joined; send Hello first",
               who);
      }
      return;
    }

    if (auto* e = std::get_if<wire::ErrorMsg>(&m)) {
      p->owes_reply = false;  // it has given up on its request
      // Its text keeps its lines (a case error with a hint) but no control character.
      throw CommunicationError("coupler: participant " + backticked(p->name) + " failed (" +
                               wire::error_code_name(e->code) + "): " +
                               printable_lines(e->text, "  "));
    }
    if (p->done) {
      refuse(identity, ErrorCode::Unexpected,
             std::string("got ") + wire::type_name(t) + " after the run ended (you were sent Bye)",
             who);
      return;
    }
    if (p->owes_reply) {
      refuse(identity, ErrorCode::Unexpected,
             std::string("got ") + wire::type_name(t) + " while your " +
                 wire::type_name(p->expect) +
                 " is still unanswered; send one request at a time and wait for the reply",
             who);
      return;
    }
    if (t == Type::Finalize && p->expect != Type::Finalize) {
      p->owes_reply = true;  // so abort() can tell it why the run stops
      throw CommunicationError("coupler: participant " + backticked(p->name) +
                               " sent Finalize while the coupler expected " +
                               wire::type_name(p->expect) + " (last told: " + p->last_reply +
                               "); it stopped early");
    }
    if (t != p->expect) {
      refuse(identity, ErrorCode::Unexpected,
             std::string("got ") + wire::type_name(t) + ", expected " + wire::type_name(p->expect) +
                 " (last told: " + p->last_reply + ")",
             who);
      return;
    }
    if (t == Type::Initial || t == Type::Advance) {
      const auto& fields = t == Type::Initial ? std::get<wire::Initial>(m).fields
                                              : std::get<wire::Advance>(m).fields;
      const std::string problem = field_problem(*p, fields);
      if (!problem.empty()) {
        const std::string text = std::string(wire::type_name(t)) + " from participant " +
                                 backticked(p->name) + ": " + problem;
        refuse(identity, ErrorCode::FieldMismatch, text, who);
        throw CommunicationError("coupler: " + text);
      }
    }
    p->owes_reply = true;
    p->inbox = std::move(m);
  }

  // The token check of a Hello (constant time), with the refusal when it fails. The token
  // comes first: a peer without it learns nothing, not even the participant names.
  bool token_accepted(const std::string& identity, const std::string& name,
                      const std::string& token) {
    if (same_token(token, opt.token)) return true;
    const std::string who =
        peer_label(identity) + " (claims " + printable(clipped(name, 128), Quote::backticks) + ")";
    ++refused;
    last_refusal = who + ": wrong token";
    refuse(identity, ErrorCode::BadToken,
           "token refused: this run's coupler accepts only the token `fsi run` handed to its "
           "participants (PARTITA_TOKEN)",
           who);
    return false;
  }

  void hello(const std::string& identity, wire::Hello h) {
    // A claimed name is the peer's text: escaped wherever it is logged or echoed.
    const std::string claimed = printable(clipped(h.participant, 128), Quote::backticks);
    const std::string who = peer_label(identity) + " (claims " + claimed + ")";
    if (!token_accepted(identity, h.participant, h.token)) return;
    const auto it = peers.find(h.participant);
    if (it == peers.end()) {
      ++refused;
      last_refusal = who + ": not a participant of this run";
      const std::string near = nearest_name(h.participant, order);
      refuse(identity, ErrorCode::Unexpected,
             "unknown participant " + claimed + "; this run expects " +
                 join_quoted(order) +
                 (near.empty() ? "" : " (did you mean " + backticked(near) + "?)"),
             who);
      return;
    }
    Peer& p = it->second;
    if (p.joined) {
      ++refused;
      last_refusal = who + ": duplicate";
      refuse(identity, ErrorCode::Unexpected,
             "participant " + claimed +
                 " has already joined from another connection; each participant joins once",
             who);
      return;
    }
    std::map<std::string, std::size_t> points;
    for (const auto& mesh : h.meshes) {
      if (mesh.name.empty() || points.count(mesh.name)) {
        refuse(identity, ErrorCode::Malformed,
               "mesh name " + printable(mesh.name, Quote::backticks) +
                   " is empty or declared twice in Hello",
               who);
        return;
      }
      points[mesh.name] = mesh.coords.size() / mesh.dim;
    }
    p.identity = identity;
    p.joined = true;
    p.owes_reply = true;
    p.hello = std::move(h);
    p.mesh_points = std::move(points);
    p.inbox = p.hello;
    by_identity[identity] = &p;
    log("transport: participant " + backticked(p.name) + " joined (" + peer_label(identity) + ", " +
        std::to_string(p.hello.meshes.size()) + " meshes)");
  }

  // What is wrong with the fields of an Initial or Advance, or "" when they are exactly the
  // participant's write fields with the sizes of its meshes.
  std::string field_problem(const Peer& p, const std::vector<wire::FieldData>& fields) const {
    std::set<std::string> seen;
    std::vector<std::string> names;
    for (const auto& s : p.welcome.writes) names.push_back(s.name);
    for (const auto& f : fields) {
      const auto spec = std::find_if(p.welcome.writes.begin(), p.welcome.writes.end(),
                                     [&](const auto& s) { return s.name == f.name; });
      if (spec == p.welcome.writes.end())
        return "field " + printable(f.name, Quote::backticks) + " is not one it writes (writes: " +
               (names.empty() ? std::string("none") : join_quoted(names)) + ")";
      if (!seen.insert(f.name).second) return "field " + backticked(f.name) + " sent twice";
      const auto mesh = p.mesh_points.find(spec->mesh);
      const std::size_t want = mesh == p.mesh_points.end() ? 0 : mesh->second * spec->components;
      if (f.components != spec->components || f.values.size() != want)
        return "field " + backticked(f.name) + " has " + std::to_string(f.values.size()) +
               " values of " + std::to_string(f.components) + " components; expected " +
               std::to_string(want) + " of " + std::to_string(spec->components) + " (mesh " +
               backticked(spec->mesh) + ")";
    }
    for (const auto& n : names)
      if (!seen.count(n)) return "field " + backticked(n) + " is missing";
    return "";
  }

  // Waits for p's pending request of type t.
  wire::Message wait_for(Peer& p, Type t, double seconds) {
    const auto start = Clock::now();
    const auto deadline = deadline_after(seconds);
    while (!p.inbox) {
      if (!pump(deadline))
        throw CommunicationError("coupler: participant " + backticked(p.name) + " sent no " +
                                 wire::type_name(t) + " within " + format_seconds(seconds) +
                                 " s (last told: " + p.last_reply + ")");
    }
    stats.wait_seconds += std::chrono::duration<double>(Clock::now() - start).count();
    wire::Message m = std::move(*p.inbox);
    p.inbox.reset();
    return m;
  }

  void bind(const std::string& endpoint) {
    const bool ipc = endpoint.rfind("ipc://", 0) == 0;
    std::string path = ipc ? endpoint.substr(6) : "";
    if (ipc && path != "*" && !path.empty() && path[0] != '@') {
      constexpr std::size_t max_path = sizeof(sockaddr_un::sun_path) - 1;
      if (path.size() > max_path)
        throw CommunicationError("coupler: ipc socket path " + backticked(path) + " is " +
                                 std::to_string(path.size()) + " bytes; the OS allows at most " +
                                 std::to_string(max_path) + ": use a shorter run folder");
      const std::size_t slash = path.rfind('/');
      const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
      struct stat st {};
      if (::stat(dir.c_str(), &st) != 0)
        throw CommunicationError("coupler: the folder of ipc socket " + backticked(path) +
                                 " does not exist");
      if (st.st_mode & 077)
        log("transport: warning: folder " + backticked(dir) +
            " of the coupler socket is accessible to other users (mode " +
            std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) +
            std::to_string(st.st_mode & 7) + "); the run folder should be 0700");
    }
    try {
      sock.bind(endpoint);
    } catch (const zmq::error_t& e) {
      throw CommunicationError("coupler: cannot bind " + backticked(endpoint) + ": " + e.what());
    }
    bound = sock.get(zmq::sockopt::last_endpoint);
    if (ipc) {
      const std::string actual = bound.substr(6);
      if (!actual.empty() && actual[0] != '@' && ::chmod(actual.c_str(), 0600) != 0)
        throw CommunicationError("coupler: cannot restrict ipc socket " + backticked(actual) +
                                 " to its owner (chmod 0600 failed)");
    } else if (endpoint.find("://*") != std::string::npos ||
               endpoint.find("0.0.0.0") != std::string::npos) {
      log("transport: warning: listening on every network interface (" + bound +
          "); the token travels in clear text, so use this only on a trusted network");
    }
  }
};

Hub::Hub(Options options, std::vector<std::string> participants) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.opt = std::move(options);
  d.gatherer = FrameGatherer(d.opt.max_message_bytes);
  if (d.opt.token.empty())
    throw ConfigError("coupler: the run token is empty; the hub refuses to accept anyone");
  if (participants.empty()) throw ConfigError("coupler: no participants to wait for");
  for (const auto& n : participants) {
    if (n.empty() || d.peers.count(n))
      throw ConfigError("coupler: participant name " + backticked(n) + " is empty or repeated");
    d.peers[n].name = n;
    d.order.push_back(n);
  }
  for (double s : {d.opt.join_timeout_seconds, d.opt.response_timeout_seconds})
    if (!(s > 0) || !std::isfinite(s))
      throw ConfigError("coupler: transport timeout of " + format_seconds(s) +
                        " s; expected a positive number of seconds");
  try {
    d.sock.set(zmq::sockopt::router_mandatory, true);
    d.sock.set(zmq::sockopt::linger, kLingerMs);
    // No frame larger than framing.hpp's: a longer message comes in several, so a peer is read
    // a frame at a time, its token checked on the first (gather()).
    d.sock.set(zmq::sockopt::maxmsgsize, static_cast<std::int64_t>(std::min<std::size_t>(
                                             d.opt.max_message_bytes, wire::kFrameBytes)));
    d.sock.set(zmq::sockopt::rcvhwm, wire::kReceiveQueueFrames);
  } catch (const zmq::error_t& e) {
    throw CommunicationError(std::string("coupler: cannot configure the hub socket: ") + e.what());
  }
  d.bind(d.opt.endpoint);
}

Hub::~Hub() = default;

std::string Hub::endpoint() const { return impl_->bound; }

std::map<std::string, wire::Hello> Hub::join() {
  Impl& d = *impl_;
  const auto deadline = deadline_after(d.opt.join_timeout_seconds);
  auto missing = [&] {
    std::vector<std::string> out;
    for (const auto& n : d.order)
      if (!d.peers.at(n).joined) out.push_back(n);
    return out;
  };
  while (!missing().empty()) {
    if (!d.pump(deadline)) {
      std::vector<std::string> joined;
      for (const auto& n : d.order)
        if (d.peers.at(n).joined) joined.push_back(n);
      std::string text =
          "coupler: timed out after " + format_seconds(d.opt.join_timeout_seconds) +
          " s waiting for participants to join: missing " + join_quoted(missing()) +
          "; joined: " + (joined.empty() ? std::string("none") : join_quoted(joined));
      if (d.refused)
        text +=
            "; " + std::to_string(d.refused) + " Hello(s) refused, the last from " + d.last_refusal;
      if (d.stats.unjoined_frames)
        text += "; " + std::to_string(d.stats.unjoined_frames) +
                " frames came from peers that had not joined";
      d.log_held_back();
      throw CommunicationError(text);
    }
  }
  // A participant failing before its handshake sends Hello then Error back to back: handle
  // what has already arrived, so the run stops with its reason rather than a confusing later
  // complaint about its (absent) meshes.
  for (int i = 0; i < 64 && d.pump(Clock::now(), /*nowait=*/true); ++i) {
  }
  // Its Error may still be in flight, though: the Hello it sends first is the only one that
  // declares no mesh (the library refuses initialize() before add_mesh()), and a run cannot
  // go on without one. Give such a peer a moment for its Error (it throws here with the
  // participant's own reason) before the caller complains about the absent meshes.
  bool meshless = false;
  for (const auto& [name, p] : d.peers) meshless = meshless || p.hello.meshes.empty();
  if (meshless) {
    const auto grace = deadline_after(std::min(kMeshlessGraceSeconds, d.opt.response_timeout_seconds));
    for (int i = 0; i < 64 && d.pump(grace); ++i) {
    }
  }
  d.log_held_back();
  std::map<std::string, wire::Hello> out;
  for (auto& [name, p] : d.peers) {
    out[name] = p.hello;
    p.inbox.reset();  // the Hello is answered by welcome()
  }
  return out;
}

void Hub::welcome(const std::string& participant, const wire::Welcome& w) {
  Impl& d = *impl_;
  Impl::Peer& p = d.peer(participant, "welcome");
  if (!p.joined || p.expect != Type::Hello || !p.owes_reply)
    throw std::logic_error("Hub::welcome(" + participant + ") outside the handshake");
  for (const auto* list : {&w.reads, &w.writes})
    for (const auto& s : *list)
      if (!p.mesh_points.count(s.mesh)) {
        std::vector<std::string> meshes;
        for (const auto& m : p.hello.meshes) meshes.push_back(printable(m.name));  // its text
        const std::string text = "field " + backticked(s.name) + " of participant " +
                                 backticked(p.name) + " is configured on mesh " +
                                 backticked(s.mesh) + ", but the participant declared only " +
                                 (meshes.empty() ? std::string("no meshes") : join_quoted(meshes));
        d.refuse(p.identity, ErrorCode::FieldMismatch, text, "participant " + backticked(p.name));
        p.owes_reply = false;
        throw CommunicationError("coupler: " + text);
      }
  p.welcome = w;
  d.reply(p, w);
  p.expect = Type::Initial;
  p.last_reply = "Welcome";
}

wire::Initial Hub::collect_initial(const std::string& participant) {
  Impl& d = *impl_;
  Impl::Peer& p = d.peer(participant, "collect_initial");
  if (p.expect != Type::Initial)
    throw std::logic_error("Hub::collect_initial(" + participant + ") before welcome()");
  return std::get<wire::Initial>(d.wait_for(p, Type::Initial, d.opt.response_timeout_seconds));
}

void Hub::post(const std::string& participant, const wire::Step& step) {
  Impl& d = *impl_;
  Impl::Peer& p = d.peer(participant, "post");
  if (!p.owes_reply || p.inbox)
    throw std::logic_error("Hub::post(" + participant + ") without a collected request to answer");
  d.reply(p, step);
  p.expect = (step.flags & wire::kOngoing) ? Type::Advance : Type::Finalize;
  p.last_reply = "Step for window " + std::to_string(step.window) + ", iteration " +
                 std::to_string(step.iteration);
}

wire::Advance Hub::collect(const std::string& participant) {
  Impl& d = *impl_;
  Impl::Peer& p = d.peer(participant, "collect");
  if (p.expect != Type::Advance)
    throw std::logic_error("Hub::collect(" + participant + ") but it is not due to send Advance");
  return std::get<wire::Advance>(d.wait_for(p, Type::Advance, d.opt.response_timeout_seconds));
}

void Hub::finish() {
  Impl& d = *impl_;
  for (const auto& n : d.order)
    if (d.peers.at(n).expect != Type::Finalize)
      throw std::logic_error("Hub::finish() before the last Step (without kOngoing) went to " + n);
  for (const auto& n : d.order) {
    Impl::Peer& p = d.peers.at(n);
    d.wait_for(p, Type::Finalize, d.opt.response_timeout_seconds);
    d.reply(p, wire::Bye{});
    p.done = true;
    p.last_reply = "Bye";
  }
  d.log_held_back();
}

void Hub::abort(const std::string& reason) noexcept {
  Impl& d = *impl_;
  try {
    d.log_held_back();
  } catch (...) {
    // Out of memory for the note: the count is in the stats all the same.
  }
  for (auto& [name, p] : d.peers) {
    if (!p.joined || !p.owes_reply) continue;
    try {
      if (d.send_to(p.identity, wire::ErrorMsg{ErrorCode::CouplingFailed, reason}))
        d.log("transport: told participant " + backticked(name) + " the run stops: " + reason);
      p.owes_reply = false;
      p.inbox.reset();
    } catch (...) {
      // Out of memory or similar while encoding: nothing more can be done for this peer.
    }
  }
}

const HubStats& Hub::stats() const { return impl_->stats; }

}  // namespace partita::coupler
