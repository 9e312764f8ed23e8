#pragma once
// The hub's reassembly of messages longer than one ZeroMQ frame (partita/interfaces/framing.hpp,
// PROTOCOL.md section 1). A message up to wire::kFrameBytes is one frame; a longer one comes as
// frames of exactly kFrameBytes (the last shorter), the first carrying the header with the whole
// length. The first frame decides: a message over the size limit, a non-Hello from a peer that
// has not joined, or a Hello whose first frame lacks its name and the run's token is refused
// there, and its other frames are dropped as they come, unread and unkept. So a peer without
// the token never makes the coupler hold more than the frame it is reading.
//
// Call order, per frame received from routing id `identity`:
//   std::vector<std::byte> assembled;
//   if (gatherer.add(identity, joined, body, assembled, refuse, admit))
//     decode(assembled.empty() ? body : assembled);   // a whole message
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "partita/interfaces/wire.hpp"

namespace partita::coupler {

// Little-endian integers of a frame (the wire's byte order), read without trusting its size.
std::uint64_t load_le(std::span<const std::byte> b, std::size_t at, std::size_t n);

// The name and token of a Hello from its first frame (the body starts with both strings), or
// nothing when they do not lie within it.
std::optional<std::pair<std::string, std::string>> hello_name_and_token(
    std::span<const std::byte> frame);

class FrameGatherer {
 public:
  // The refusal of a message (the hub answers with an Error, under its log budget).
  using Refuse = std::function<void(wire::ErrorCode, const std::string& text)>;
  // For a Hello in several frames from a peer that has not joined: true when its name and token
  // are accepted (the hub's constant-time token check, which refuses it itself otherwise).
  using Admit = std::function<bool(const std::string& name, const std::string& token)>;

  explicit FrameGatherer(std::size_t max_message_bytes) : max_message_bytes_(max_message_bytes) {}

  // True when `body` (or, for the last frame of several, `assembled`) is a whole message to
  // decode; false when more frames are due or the message was refused.
  bool add(const std::string& identity, bool joined, std::span<const std::byte> body,
           std::vector<std::byte>& assembled, const Refuse& refuse, const Admit& admit);

 private:
  // Refused messages of peers that have not joined whose frames are still being dropped: each
  // connection is a new routing id, so their number is bounded (beyond it, the rest of such a
  // message is judged frame by frame, each refusal under the log budget).
  static constexpr std::size_t kMaxRefusedPartials = 256;
  // A message arriving in several frames, by routing id: its bytes so far and how many are
  // still due; a refused one keeps no bytes, its frames are dropped as they come.
  struct Partial {
    std::vector<std::byte> bytes;
    std::uint64_t left = 0;
    bool refused = false;
  };
  std::size_t max_message_bytes_;
  std::map<std::string, Partial> partials_;
};

}  // namespace partita::coupler
