#include "coupler/transport/frames.hpp"

#include <algorithm>

#include "partita/interfaces/framing.hpp"

namespace partita::coupler {

using wire::ErrorCode;
using wire::Type;

std::uint64_t load_le(std::span<const std::byte> b, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i)
    v |= std::uint64_t{std::to_integer<unsigned>(b[at + i])} << (8 * i);
  return v;
}

std::optional<std::pair<std::string, std::string>> hello_name_and_token(
    std::span<const std::byte> frame) {
  std::size_t at = wire::kHeaderBytes;
  std::string out[2];
  for (auto& text : out) {
    if (at + 4 > frame.size()) return std::nullopt;
    const std::uint64_t n = load_le(frame, at, 4);
    at += 4;
    if (n > frame.size() - at) return std::nullopt;
    text.assign(reinterpret_cast<const char*>(frame.data() + at), n);
    at += n;
  }
  return std::make_pair(out[0], out[1]);
}

bool FrameGatherer::add(const std::string& identity, bool joined, std::span<const std::byte> body,
                        std::vector<std::byte>& assembled, const Refuse& refuse,
                        const Admit& admit) {
  if (const auto it = partials_.find(identity); it != partials_.end()) {
    Partial& q = it->second;
    if (body.size() > q.left || (body.size() < q.left && body.size() != wire::kFrameBytes)) {
      const bool refused = q.refused;
      const std::uint64_t due = std::min<std::uint64_t>(q.left, wire::kFrameBytes);
      partials_.erase(it);
      if (!refused)
        refuse(ErrorCode::Truncated, "a message in several frames went on with a frame of " +
                                         std::to_string(body.size()) + " bytes where " +
                                         std::to_string(due) +
                                         " were due (every frame but the last is " +
                                         std::to_string(wire::kFrameBytes) + " bytes)");
      return false;
    }
    q.left -= body.size();
    if (!q.refused) q.bytes.insert(q.bytes.end(), body.begin(), body.end());
    if (q.left) return false;
    const bool refused = q.refused;
    if (!refused) assembled = std::move(q.bytes);
    partials_.erase(it);
    return !refused;
  }
  if (body.size() != wire::kFrameBytes || load_le(body, 0, 4) != wire::kMagic ||
      load_le(body, 4, 2) != wire::kVersion)
    return true;  // one frame: decode() judges it
  const std::uint64_t total = wire::kHeaderBytes + load_le(body, 8, 8);
  if (total <= wire::kFrameBytes) return true;
  Partial q;
  q.left = total - body.size();
  q.refused = true;
  const auto type = static_cast<Type>(load_le(body, 6, 2));
  if (total > max_message_bytes_) {
    refuse(ErrorCode::Oversized, std::string(wire::type_name(type)) + " of " +
                                     std::to_string(total) +
                                     " bytes is more than the message size limit of " +
                                     std::to_string(max_message_bytes_) + " bytes");
  } else if (!joined && type != Type::Hello) {
    refuse(ErrorCode::Unexpected, std::string("got ") + wire::type_name(type) +
                                      " from a peer that has not joined; send Hello first");
  } else if (!joined) {
    const auto first = hello_name_and_token(body);
    if (!first) {
      refuse(ErrorCode::Malformed,
             "a Hello in several frames must hold its name and token in the first");
    } else if (admit(first->first, first->second)) {
      q.refused = false;
    }  // else refused by admit()
  } else {
    q.refused = false;
  }
  if (!q.refused) {
    q.bytes.reserve(total);
    q.bytes.assign(body.begin(), body.end());
  } else if (!joined && partials_.size() >= kMaxRefusedPartials) {
    return false;
  }
  partials_[identity] = std::move(q);
  return false;
}

}  // namespace partita::coupler
