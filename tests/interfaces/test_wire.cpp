// The wire codec: every message round-trips; each kind of bad frame gives the right ErrorCode and
// a message naming the problem; no truncation or byte flip of a valid frame crashes decode().
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "partita/interfaces/wire.hpp"

namespace w = partita::wire;

namespace {

std::vector<w::Message> samples() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  return {
      w::Hello{"fluid", "t0k3n", {{"tube", 1, {0.0, 0.25, 0.5}}, {"wall", 2, {0, 0, 1, 0}}}},
      w::Welcome{0.01, 1.0, 100, 1, {{"displacement", "tube", 1}}, {{"pressure", "tube", 1}}},
      w::Initial{{{"pressure", 1, {1.0, 2.0, 3.0}}}},
      w::Advance{0.01, 0.125, {{"pressure", 1, {4.0, -inf, 6.0}}, {"v", 2, {1, 2, 3, 4}}}},
      w::Step{w::kOngoing | w::kWriteCheckpoint, 7, 2, 0.07, {{"area", 1, {1e-300, 0.0, 3}}}},
      w::Finalize{},
      w::Bye{},
      w::ErrorMsg{w::ErrorCode::CouplingFailed, "diverged in window 3 (residual 1e+12) \xc3\xa9"},
      w::Advance{nan, 0, {}},  // non-finite values pass the codec: the coupler judges them
      // Protocol 2: capabilities, a restart Welcome with its state, an Advance carrying state.
      w::Hello{"solid", "t", {{"tube", 1, {0.5}}}, w::kCanSaveState},
      w::Welcome{0.01, 1.0, 100, 0, {}, {{"area", "tube", 1}}, 1, {'P', 'S', 0, 255, 7}},
      w::Welcome{0.01, 1.0, 100, 0, {}, {}, 1, {}},  // restarted with an empty state
      w::Advance{0.01, 0.5, {{"area", 1, {1.0}}}, 1, std::vector<std::uint8_t>(300, 0xab)},
      w::Step{w::kOngoing | w::kWindowComplete | w::kSaveState, 20, 0, 0.2, {}},
      // Protocol 3: meshes with segments and triangles.
      w::Hello{"fluid", "t", {{"flag", 2, {0, 0, 1, 0, 1, 1}, 2, {0, 1, 1, 2, 2, 0}},
                              {"skin", 3, {0, 0, 0, 1, 0, 0, 0, 1, 0}, 3, {0, 1, 2}}}},
  };
}

std::vector<std::byte> bytes(std::initializer_list<unsigned> v) {
  std::vector<std::byte> out;
  for (unsigned b : v) out.push_back(static_cast<std::byte>(b));
  return out;
}

void put_u16(std::vector<std::byte>& f, std::size_t at, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) f[at + i] = static_cast<std::byte>((v >> (8 * i)) & 0xff);
}
void put_u32(std::vector<std::byte>& f, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) f[at + i] = static_cast<std::byte>((v >> (8 * i)) & 0xff);
}
void put_u64(std::vector<std::byte>& f, std::size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) f[at + i] = static_cast<std::byte>((v >> (8 * i)) & 0xff);
}

// Decodes and returns the ProtocolError, failing the test when decode accepts the frame.
w::ProtocolError decode_error(const std::vector<std::byte>& frame,
                              std::size_t max = w::kDefaultMaxMessageBytes) {
  try {
    w::decode(frame, max);
  } catch (const w::ProtocolError& e) {
    return e;
  }
  ADD_FAILURE() << "decode accepted a bad frame";
  return w::ProtocolError(w::ErrorCode::Malformed, "");
}

#define EXPECT_WIRE_ERROR(frame, code_, text)                             \
  do {                                                                    \
    const auto e_ = decode_error(frame);                                  \
    EXPECT_EQ(e_.code(), w::ErrorCode::code_) << e_.what();               \
    EXPECT_NE(std::string(e_.what()).find(text), std::string::npos)       \
        << "message: " << e_.what() << "\nexpected to contain: " << text; \
  } while (0)

}  // namespace

TEST(Wire, EveryMessageTypeRoundTrips) {
  for (const auto& m : samples()) {
    const auto frame = w::encode(m);
    ASSERT_EQ(frame.size(), w::encoded_size(m));
    const auto back = w::decode(frame);
    EXPECT_EQ(w::type_of(back), w::type_of(m)) << w::type_name(w::type_of(m));
    if (const auto* a = std::get_if<w::Advance>(&m); a && std::isnan(a->dt)) {
      EXPECT_TRUE(std::isnan(std::get<w::Advance>(back).dt));
    } else {
      EXPECT_TRUE(back == m) << w::type_name(w::type_of(m));
    }
  }
}

TEST(Wire, HeaderLayoutIsLittleEndianAsDocumented) {
  const auto f = w::encode(w::ErrorMsg{w::ErrorCode::BadToken, "no"});
  // "PRTA", version 3, type 8, body 4 (code) + 4 (length) + 2 (text) = 10 bytes.
  const auto expected = bytes(
      {'P', 'R', 'T', 'A', 3, 0, 8, 0, 10, 0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 2, 0, 0, 0, 'n', 'o'});
  EXPECT_EQ(f, expected);
}

TEST(Wire, DecodesFromUnalignedBuffer) {
  const auto frame = w::encode(samples()[3]);
  std::vector<std::byte> shifted(frame.size() + 1);
  std::memcpy(shifted.data() + 1, frame.data(), frame.size());
  const auto back = w::decode(std::span<const std::byte>(shifted).subspan(1));
  EXPECT_TRUE(back == samples()[3]);
}

TEST(Wire, EncodeRejectsWhatDecodeWould) {
  EXPECT_THROW(w::encode(w::Initial{{{"p", 0, {1.0}}}}), w::ProtocolError);
  EXPECT_THROW(w::encode(w::Initial{{{"p", 2, {1.0, 2.0, 3.0}}}}), w::ProtocolError);
  EXPECT_THROW(w::encode(w::Hello{"f", "t", {{"m", 4, {}}}}), w::ProtocolError);
}

TEST(Wire, BadMagicNamesTheStranger) {
  const auto f = bytes({'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P', '/', '1', '.', '1'});
  EXPECT_WIRE_ERROR(f, BadMagic, "not a Partita message");
  EXPECT_WIRE_ERROR(bytes({'X'}), BadMagic, "bad magic");
}

TEST(Wire, ShortFrameIsTruncated) {
  EXPECT_WIRE_ERROR(bytes({}), Truncated, "frame of 0 bytes is shorter than the 16-byte header");
  EXPECT_WIRE_ERROR(bytes({'P', 'R', 'T', 'A', 1}), Truncated, "frame of 5 bytes");
}

TEST(Wire, VersionMismatchNamesBothVersions) {
  auto f = w::encode(w::Bye{});
  put_u16(f, 4, 1);  // a peer built before restart support
  EXPECT_WIRE_ERROR(f, VersionMismatch,
                    "peer speaks Partita wire version 1, this side speaks version 3");
  put_u16(f, 4, 2);  // a peer built before meshes had cells
  EXPECT_WIRE_ERROR(f, VersionMismatch,
                    "peer speaks Partita wire version 2, this side speaks version 3");
  put_u16(f, 4, 4);
  EXPECT_WIRE_ERROR(f, VersionMismatch,
                    "peer speaks Partita wire version 4, this side speaks version 3");
}

// Version 3: a mesh ends with u32 cell vertices | u64 index count | u32 indices.
TEST(Wire, Version3MeshCarriesItsCells) {
  const w::MeshDecl m{"m", 2, {0.0, 0.0, 1.0, 0.0, 1.0, 1.0}, 2, {0, 1, 1, 2}};
  const auto h = w::encode(w::Hello{"a", "b", {m}, 0});
  // header | 'a' | 'b' | u32 1 mesh | u32 1 'm' | u32 2 | u64 6 | 6 f64 | u32 2 | u64 4 | 4 u32 | caps
  ASSERT_EQ(h.size(), 16u + 5 + 5 + 4 + 5 + 4 + 8 + 48 + 4 + 8 + 16 + 4);
  EXPECT_EQ(std::vector<std::byte>(h.end() - 32, h.end() - 4),
            bytes({2, 0, 0, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0}));
  const auto back = std::get<w::Hello>(w::decode(h));
  EXPECT_EQ(back.meshes.at(0), m);
  // A mesh without cells sends 0, 0.
  const auto plain = w::encode(w::Hello{"a", "b", {{"m", 1, {0.5}}}, 0});
  EXPECT_EQ(std::vector<std::byte>(plain.end() - 16, plain.end() - 4),
            bytes({0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  // What decode refuses, the encoder refuses too: an index past the points, a count that is not
  // a multiple of the cell size, indices with no cells, a cell size other than 0, 2, 3.
  const std::size_t cv_at = h.size() - 32;  // the u32 cell vertices
  auto f = h;
  put_u32(f, h.size() - 8, 3);
  EXPECT_WIRE_ERROR(f, Malformed, "cell index #3 is 3, but the mesh has 3 points");
  f = h;
  put_u32(f, cv_at, 3);
  EXPECT_WIRE_ERROR(f, Malformed, "cell index count 4 is not a multiple of 3 cell vertices");
  f = h;
  put_u32(f, cv_at, 0);
  EXPECT_WIRE_ERROR(f, Malformed, "cell vertices is 0 (no cells) but 4 cell indices follow");
  f = h;
  put_u32(f, cv_at, 4);
  EXPECT_WIRE_ERROR(f, Malformed, "cell vertices is 4 (accepted: 0 = no cells, 2 = segments");
  f = h;
  put_u64(f, cv_at + 4, std::uint64_t{1} << 61);
  EXPECT_WIRE_ERROR(f, Oversized, "cell index count claims");
  EXPECT_THROW(w::encode(w::Hello{"a", "b", {{"m", 2, {0.0, 0.0}, 2, {0, 1}}}, 0}),
               w::ProtocolError);
  EXPECT_THROW(w::encode(w::Hello{"a", "b", {{"m", 2, {0.0, 0.0}, 0, {0}}}, 0}), w::ProtocolError);
}

// Version 2's body layouts, byte by byte: Hello ends with its capabilities, Welcome with
// restarted | state, Advance with has_state | state.
TEST(Wire, Version2BodyLayouts) {
  const auto h = w::encode(w::Hello{"a", "b", {}, w::kCanSaveState});
  // u32 1 'a' | u32 1 'b' | u32 0 meshes | u32 capabilities (layout unchanged in version 3)
  EXPECT_EQ(std::vector<std::byte>(h.begin() + 16, h.end()),
            bytes({1, 0, 0, 0, 'a', 1, 0, 0, 0, 'b', 0, 0, 0, 0, 1, 0, 0, 0}));
  const auto a = w::encode(w::Advance{0.5, 0.25, {}, 1, {9, 8}});
  // f64 dt | f64 compute | u32 0 fields | u32 has_state 1 | u64 2 | 9 8
  ASSERT_EQ(a.size(), 16u + 8 + 8 + 4 + 4 + 8 + 2);
  EXPECT_EQ(std::vector<std::byte>(a.begin() + 32, a.end()),
            bytes({0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 9, 8}));
  const auto wl = w::encode(w::Welcome{0.1, 1, 10, 0, {}, {}, 0, {}});
  // 8 + 8 + 8 + 4 + 4 (reads) + 4 (writes) | u32 restarted 0 | u64 0
  ASSERT_EQ(wl.size(), 16u + 36 + 4 + 8);
  EXPECT_EQ(std::vector<std::byte>(wl.end() - 12, wl.end()), bytes({0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
}

TEST(Wire, StateFlagsMustBeZeroOrOneAndZeroMeansNoState) {
  // Advance{dt, compute, no fields, has_state, state}: has_state at byte 36, the count at 40.
  const auto good = w::encode(w::Advance{0.01, 0, {}, 1, {1, 2, 3}});
  auto f = good;
  put_u32(f, 36, 2);
  EXPECT_WIRE_ERROR(f, Malformed, "Advance message: has_state flag is 2 (accepted: 0, 1)");
  f = good;
  put_u32(f, 36, 0);
  EXPECT_WIRE_ERROR(f, Malformed, "has_state flag is 0 but a state of 3 bytes follows");
  // Welcome: the restarted flag, just before the state's u64 count.
  const auto wgood = w::encode(w::Welcome{0.1, 1, 10, 0, {}, {}, 1, {5}});
  auto g = wgood;
  put_u32(g, g.size() - 13, 7);
  EXPECT_WIRE_ERROR(g, Malformed, "Welcome message: restarted flag is 7 (accepted: 0, 1)");
  put_u32(g, g.size() - 13, 0);
  EXPECT_WIRE_ERROR(g, Malformed, "restarted flag is 0 but a state of 1 bytes follows");
  // The encoder refuses what the decoder would.
  EXPECT_THROW(w::encode(w::Advance{0.01, 0, {}, 2, {}}), w::ProtocolError);
  EXPECT_THROW(w::encode(w::Advance{0.01, 0, {}, 0, {1}}), w::ProtocolError);
  EXPECT_THROW(w::encode(w::Welcome{0.1, 1, 10, 0, {}, {}, 0, {1}}), w::ProtocolError);
  // A v1-shaped Advance (no state section) is now short by 12 bytes: Truncated, not misread.
  auto v1 = w::encode(w::Advance{0.01, 0, {}});
  v1.resize(v1.size() - 12);
  put_u64(v1, 8, v1.size() - 16);
  EXPECT_WIRE_ERROR(v1, Truncated, "has_state flag needs 4 bytes");
}

TEST(Wire, HostileStateLengthIsCheckedBeforeAllocating) {
  const auto good = w::encode(w::Advance{0.01, 0, {}, 1, {1, 2, 3}});
  auto f = good;
  put_u64(f, 40, std::uint64_t{1} << 62);
  EXPECT_WIRE_ERROR(f, Oversized, "state byte count claims 4611686018427387904 bytes, more than");
  put_u64(f, 40, 4);
  EXPECT_WIRE_ERROR(f, Truncated, "state byte count claims 4 bytes (at least 4 bytes) but only 3");
  put_u64(f, 40, 2);
  EXPECT_WIRE_ERROR(f, Malformed, "1 trailing bytes after the last element");
}

TEST(Wire, UnknownTypeListsTheKnownOnes) {
  auto f = w::encode(w::Bye{});
  put_u16(f, 6, 42);
  EXPECT_WIRE_ERROR(f, UnknownType, "unknown message type 42 (known: 1 Hello");
  put_u16(f, 6, 0);
  EXPECT_WIRE_ERROR(f, UnknownType, "unknown message type 0");
}

TEST(Wire, BodyLengthAgainstFrame) {
  auto f = w::encode(samples()[2]);
  auto cut = f;
  cut.resize(cut.size() - 3);
  EXPECT_WIRE_ERROR(cut, Truncated, "Initial message: header claims a body of");
  auto longer = f;
  longer.push_back(std::byte{0});
  EXPECT_WIRE_ERROR(longer, Malformed, "(1 trailing bytes)");
  auto huge = w::encode(w::Bye{});
  put_u64(huge, 8, std::uint64_t{1} << 40);
  EXPECT_WIRE_ERROR(huge, Oversized, "more than the message size limit of 1073741824 bytes");
}

TEST(Wire, FrameLargerThanLimitIsOversized) {
  const auto f = w::encode(samples()[3]);
  const auto e = decode_error(f, 32);
  EXPECT_EQ(e.code(), w::ErrorCode::Oversized);
  EXPECT_NE(std::string(e.what()).find("exceeds the message size limit of 32 bytes"),
            std::string::npos)
      << e.what();
}

TEST(Wire, TrailingBytesInsideTheBody) {
  // A Bye whose header claims 3 body bytes that no field accounts for.
  auto f = w::encode(w::Bye{});
  f.resize(19);
  put_u64(f, 8, 3);
  EXPECT_WIRE_ERROR(f, Malformed, "Bye message: 3 trailing bytes after the last element");
}

TEST(Wire, HostileCountsAreCheckedBeforeAllocating) {
  // Hello "f" "t" with a mesh count of 2^32-1: bounded by the size limit.
  auto f = w::encode(w::Hello{"f", "t", {}});
  put_u32(f, f.size() - 8, 0xffffffffu);  // before the u32 capabilities
  EXPECT_WIRE_ERROR(f, Oversized, "mesh count claims 4294967295 elements");
  // A coordinate count of 2^60 doubles inside a small frame.
  auto g = w::encode(w::Hello{"f", "t", {{"m", 1, {1.0}}}});
  // u64 count, one double, u32 cell vertices, u64 index count, u32 capabilities
  const std::size_t count_at = g.size() - 32;
  put_u64(g, count_at, std::uint64_t{1} << 60);
  EXPECT_WIRE_ERROR(g, Oversized,
                    "mesh #1 `m`: coordinate count claims 1152921504606846976 doubles");
  // A count below the limit but beyond the frame is Truncated, and says how much is left.
  put_u64(g, count_at, 1000);
  EXPECT_WIRE_ERROR(g, Truncated, "claims 1000 doubles (at least 8000 bytes) but only 24 bytes");
  // A string longer than the frame.
  auto s = w::encode(w::ErrorMsg{w::ErrorCode::Unexpected, "abc"});
  put_u32(s, 20, 4000);
  EXPECT_WIRE_ERROR(s, Truncated, "error text claims 4000 bytes");
}

TEST(Wire, InconsistentCountsAreMalformed) {
  auto f = w::encode(w::Initial{{{"p", 1, {1.0, 2.0, 3.0}}}});
  // body from byte 16: u32 field count | u32 name length | "p" | u32 components | u64 count | ...
  const std::size_t components_at = 16 + 4 + 4 + 1;
  put_u32(f, components_at, 2);
  EXPECT_WIRE_ERROR(f, Malformed, "field #1 `p`: value count 3 is not a multiple of 2 components");
  put_u32(f, components_at, 0);
  EXPECT_WIRE_ERROR(f, Malformed, "components is 0");
  auto m = w::encode(w::Hello{"f", "t", {{"m", 1, {1.0}}}});
  put_u32(m, m.size() - 36, 5);  // dim (then u64 count, one double, 12 bytes of cells, u32 caps)
  EXPECT_WIRE_ERROR(m, Malformed, "dim is 5 (accepted: 1, 2, 3)");
}

TEST(Wire, StringsMustBeUtf8) {
  auto f = w::encode(w::Hello{"fluid", "t", {}});
  f[16 + 4] = std::byte{0xff};
  EXPECT_WIRE_ERROR(f, Malformed, "participant name (string at byte 16) is not valid UTF-8");
  auto g = w::encode(w::Hello{"\xc0\xaf", "t", {}});  // overlong '/'
  EXPECT_WIRE_ERROR(g, Malformed, "not valid UTF-8");
}

TEST(Wire, UnknownErrorCodesFromNewerPeersAreKept) {
  auto f = w::encode(w::ErrorMsg{w::ErrorCode::Unexpected, "x"});
  put_u32(f, 16, 99);
  const auto m = std::get<w::ErrorMsg>(w::decode(f));
  EXPECT_EQ(static_cast<std::uint32_t>(m.code), 99u);
  EXPECT_STREQ(w::error_code_name(m.code), "unknown");
}

// Every truncation and thousands of byte flips of every sample: decode either accepts or throws
// ProtocolError; never crashes, over-reads (run under FSI_SANITIZE to see) or throws anything else.
TEST(Wire, BruteForceTruncationsAndFlipsNeverCrash) {
  std::mt19937 rng(20261212);
  std::size_t rejected = 0, accepted = 0;
  auto attempt = [&](const std::vector<std::byte>& f) {
    try {
      w::decode(f, 1 << 20);
      ++accepted;
    } catch (const w::ProtocolError&) {
      ++rejected;
    }
  };
  for (const auto& m : samples()) {
    const auto frame = w::encode(m);
    for (std::size_t n = 0; n < frame.size(); ++n) {
      std::vector<std::byte> cut(frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
      attempt(cut);
      // The same cut with the header's body length made consistent, so the body parser runs
      // out of bytes instead of the header check catching it.
      if (n >= w::kHeaderBytes) {
        put_u64(cut, 8, n - w::kHeaderBytes);
        attempt(cut);
      }
    }
    for (int k = 0; k < 3000; ++k) {
      auto f = frame;
      const int flips = 1 + static_cast<int>(rng() % 3);
      for (int i = 0; i < flips; ++i) {
        // Mostly in the body, where the parser's own checks are exercised.
        const std::size_t lo =
            (rng() % 8 == 0 || f.size() == w::kHeaderBytes) ? 0 : w::kHeaderBytes;
        const std::size_t at = lo + rng() % (f.size() - lo);
        f[at] = static_cast<std::byte>(rng() & 0xff);
      }
      attempt(f);
    }
  }
  EXPECT_GT(rejected, 10000u);
  EXPECT_GT(accepted, 0u);  // flips inside doubles are valid messages
}
