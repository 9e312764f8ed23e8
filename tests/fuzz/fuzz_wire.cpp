// libFuzzer target: the wire decoder. Any input must either decode or throw ProtocolError;
// whatever decodes must re-encode to the very same bytes and decode back to the same message
// (the codec is a bijection on valid frames). ASan/UBSan catch over-reads and undefined behaviour.
#include <cstdlib>
#include <cstring>

#include "partita/interfaces/wire.hpp"

namespace w = partita::wire;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> frame(reinterpret_cast<const std::byte*>(data), size);
  w::Message m;
  try {
    m = w::decode(frame, std::size_t{1} << 20);
  } catch (const w::ProtocolError&) {
    return 0;
  }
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
