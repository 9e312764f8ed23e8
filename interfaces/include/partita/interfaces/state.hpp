#pragma once
// A small, checked format for a participant's restart state (protocol 2's opaque state blob), so
// participants don't each invent one. The coupler never looks inside: it stores the bytes in the
// run folder's checkpoint and hands them back at restart (participant.hpp: save_state(),
// restored_state()).
//
//   StateWriter w;  w.put(std::uint64_t{n});  w.put(time);  w.put(std::span<const double>(u));
//   p.save_state(w.bytes());
//   ...
//   StateReader r(p.restored_state(), "fluid tube state");
//   const auto n = r.get_u64();  const double t = r.get_double();  r.get_doubles(u);  r.expect_end();
//
// Format: a 4-byte magic "PSB1", then entries, each a one-byte tag followed by its value, all
// little-endian: 'd' f64 | 'u' u64 | 'v' u64 count, f64[count] | 's' u64 count, bytes[count].
// Every read checks the tag and the bytes left, so a short, garbled or differently laid out blob
// throws partita::Error naming the entry, what was expected and what was found; it never
// over-reads.
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "partita/common/error.hpp"

namespace partita {

static_assert(std::endian::native == std::endian::little,
              "partita state blobs are little-endian; this port needs byte swapping");

namespace state_detail {
inline constexpr char kMagic[4] = {'P', 'S', 'B', '1'};
inline constexpr std::uint8_t kDouble = 'd';
inline constexpr std::uint8_t kU64 = 'u';
inline constexpr std::uint8_t kDoubles = 'v';
inline constexpr std::uint8_t kString = 's';
inline const char* tag_name(std::uint8_t tag) {
  switch (tag) {
    case kDouble: return "a double";
    case kU64: return "an unsigned integer";
    case kDoubles: return "a list of doubles";
    case kString: return "a string";
    default: return "an unknown tag";
  }
}
}  // namespace state_detail

class StateWriter {
 public:
  StateWriter() : bytes_{'P', 'S', 'B', '1'} {}  // state_detail::kMagic
  void put(double v) {
    tag(state_detail::kDouble);
    raw(&v, sizeof v);
  }
  void put(std::uint64_t v) {
    tag(state_detail::kU64);
    raw(&v, sizeof v);
  }
  void put(std::span<const double> v) {
    tag(state_detail::kDoubles);
    const std::uint64_t n = v.size();
    raw(&n, sizeof n);
    if (n) raw(v.data(), n * sizeof(double));
  }
  void put(const std::string& s) {
    tag(state_detail::kString);
    const std::uint64_t n = s.size();
    raw(&n, sizeof n);
    if (n) raw(s.data(), n);
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  void tag(std::uint8_t t) { bytes_.push_back(t); }
  void raw(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  std::vector<std::uint8_t> bytes_;
};

class StateReader {
 public:
  // `what` names the blob in error messages, e.g. "participant `fluid` state".
  StateReader(std::span<const std::uint8_t> blob, std::string what)
      : blob_(blob), what_(std::move(what)) {
    if (blob_.size() < 4 || std::memcmp(blob_.data(), state_detail::kMagic, 4) != 0)
      fail("expected the state blob to start with the magic \"PSB1\"; found " +
           (blob_.size() < 4 ? std::to_string(blob_.size()) + " bytes in all"
                             : std::string("other bytes")) +
           " (not a blob written by partita::StateWriter)");
    pos_ = 4;
  }
  double get_double() {
    check_tag(state_detail::kDouble);
    double v;
    raw(&v, sizeof v, "the double's 8 bytes");
    ++entry_;
    return v;
  }
  std::uint64_t get_u64() {
    check_tag(state_detail::kU64);
    std::uint64_t v;
    raw(&v, sizeof v, "the integer's 8 bytes");
    ++entry_;
    return v;
  }
  std::vector<double> get_doubles() {
    check_tag(state_detail::kDoubles);
    const std::uint64_t n = count(sizeof(double), "doubles");
    std::vector<double> v(n);
    if (n) raw(v.data(), n * sizeof(double), "the list's values");
    ++entry_;
    return v;
  }
  // Reads a list of doubles that must have exactly out.size() values.
  void get_doubles(std::span<double> out) {
    const std::size_t at = pos_;
    check_tag(state_detail::kDoubles);
    std::uint64_t n;
    raw(&n, sizeof n, "the list's length");
    if (n != out.size()) {
      pos_ = at;
      fail("expected a list of " + std::to_string(out.size()) + " doubles; found " +
           std::to_string(n) + " (saved by a run with another size?)");
    }
    if (n) raw(out.data(), n * sizeof(double), "the list's values");
    ++entry_;
  }
  std::string get_string() {
    check_tag(state_detail::kString);
    const std::uint64_t n = count(1, "bytes of text");
    std::string s(n, '\0');
    if (n) raw(s.data(), n, "the string's bytes");
    ++entry_;
    return s;
  }
  bool at_end() const { return pos_ == blob_.size(); }
  // Throws unless every byte has been read (a blob with more entries than this reader expects).
  void expect_end() const {
    if (!at_end())
      fail("expected the end of the blob; " + std::to_string(blob_.size() - pos_) +
           " bytes are left (written by another version of the program?)");
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw Error(what_ + ": entry #" + std::to_string(entry_) + " at byte " + std::to_string(pos_) +
                ": " + why);
  }
  void check_tag(std::uint8_t want) {
    if (pos_ >= blob_.size())
      fail(std::string("expected ") + state_detail::tag_name(want) +
           "; the blob ends here (truncated, or saved by another version of the program)");
    const std::uint8_t got = blob_[pos_];
    if (got != want)
      fail(std::string("expected ") + state_detail::tag_name(want) + "; found " +
           state_detail::tag_name(got) + " (garbled, or saved by another version of the program)");
    ++pos_;
  }
  void raw(void* out, std::size_t n, const char* what) {
    if (blob_.size() - pos_ < n)
      fail(std::string("expected ") + what + " (" + std::to_string(n) + " bytes); only " +
           std::to_string(blob_.size() - pos_) + " are left (truncated blob)");
    std::memcpy(out, blob_.data() + pos_, n);
    pos_ += n;
  }
  std::uint64_t count(std::size_t elem, const char* unit) {
    std::uint64_t n;
    raw(&n, sizeof n, "the length");
    if (n > (blob_.size() - pos_) / elem)
      fail("a length of " + std::to_string(n) + " " + unit + " but only " +
           std::to_string(blob_.size() - pos_) + " bytes are left (truncated or garbled blob)");
    return n;
  }

  std::span<const std::uint8_t> blob_;
  std::string what_;
  std::size_t pos_ = 0;
  std::size_t entry_ = 0;
};

}  // namespace partita
