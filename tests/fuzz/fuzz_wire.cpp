// libFuzzer target: the wire decoder. Any input must either decode or throw ProtocolError;
// whatever decodes must re-encode to the very same bytes and decode back to the same message
// (the codec is a bijection on valid frames). ASan/UBSan catch over-reads and undefined behaviour.
// A state blob that decodes (Welcome, Advance) is then read entry by entry with StateReader,
// which must read it or throw partita::Error.
#include <cstdlib>
#include <cstring>

#include "partita/interfaces/state.hpp"
#include "partita/interfaces/wire.hpp"

namespace w = partita::wire;

namespace {
// Reads every entry of a blob with the getter its tag names; the position is tracked here to
// peek at the next tag. Only partita::Error may escape StateReader.
void read_state(const std::vector<std::uint8_t>& blob) {
  try {
    partita::StateReader r(blob, "fuzz");
    std::size_t pos = 4;
    while (!r.at_end()) {
      switch (blob[pos]) {
        case 'd': r.get_double(); pos += 9; break;
        case 'u': r.get_u64(); pos += 9; break;
        case 'v': pos += 9 + 8 * r.get_doubles().size(); break;
        case 's': pos += 9 + r.get_string().size(); break;
        default: r.get_u64(); std::abort();  // an unknown tag must throw
      }
    }
    r.expect_end();
  } catch (const partita::Error&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> frame(reinterpret_cast<const std::byte*>(data), size);
  w::Message m;
  try {
    m = w::decode(frame, std::size_t{1} << 20);
  } catch (const w::ProtocolError&) {
    return 0;
  }
  if (const auto* wl = std::get_if<w::Welcome>(&m)) read_state(wl->state);
  if (const auto* a = std::get_if<w::Advance>(&m)) read_state(a->state);
  const std::vector<std::byte> again = w::encode(m);
  if (again.size() != w::encoded_size(m)) std::abort();
  // The encoding is canonical, so a frame that decodes is exactly the encoding of what it
  // decodes to: a decoder that skipped or invented bytes would fail here.
  if (again.size() != size || std::memcmp(again.data(), data, size) != 0) std::abort();
  const w::Message back = w::decode(again, std::size_t{1} << 21);
  // NaN payloads compare unequal; compare the bytes of a second encoding instead.
  const std::vector<std::byte> third = w::encode(back);
  if (third != again) std::abort();
  return 0;
}
