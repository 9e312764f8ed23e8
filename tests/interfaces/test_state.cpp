// partita::StateWriter / StateReader (state.hpp), the checked format of participants' restart
// state: bitwise round trip, and a clear partita::Error (never a crash or an over-read) for a
// truncated, garbled, differently sized or differently laid out blob.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "partita/interfaces/state.hpp"

using partita::StateReader;
using partita::StateWriter;

namespace {

std::vector<std::uint8_t> sample() {
  StateWriter w;
  w.put(std::uint64_t{42});
  w.put(0.1 + 0.2);
  const std::vector<double> v = {1.0, -0.0, std::numeric_limits<double>::denorm_min(),
                                 std::nextafter(1.0, 2.0)};
  w.put(std::span<const double>(v));
  w.put(std::string("partita-tube-fluid"));
  return w.bytes();
}

std::string error_of(const std::vector<std::uint8_t>& blob) {
  try {
    StateReader r(blob, "participant `fluid` state");
    r.get_u64();
    r.get_double();
    std::vector<double> v(4);
    r.get_doubles(v);
    r.get_string();
    r.expect_end();
  } catch (const partita::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(State, RoundTripIsBitwise) {
  const auto blob = sample();
  StateReader r(blob, "s");
  EXPECT_EQ(r.get_u64(), 42u);
  const double d = r.get_double();
  EXPECT_EQ(std::bit_cast<std::uint64_t>(d), std::bit_cast<std::uint64_t>(0.1 + 0.2));
  const auto v = r.get_doubles();
  ASSERT_EQ(v.size(), 4u);
  EXPECT_TRUE(std::signbit(v[1]));
  EXPECT_EQ(v[2], std::numeric_limits<double>::denorm_min());
  EXPECT_EQ(v[3], std::nextafter(1.0, 2.0));
  EXPECT_EQ(r.get_string(), "partita-tube-fluid");
  EXPECT_TRUE(r.at_end());
  EXPECT_NO_THROW(r.expect_end());
  // Layout as documented: magic, then 'u' + 8 bytes, 'd' + 8 bytes, ...
  EXPECT_EQ(std::string(blob.begin(), blob.begin() + 4), "PSB1");
  EXPECT_EQ(blob[4], 'u');
  EXPECT_EQ(blob[5], 42);
  EXPECT_EQ(blob[13], 'd');
  EXPECT_EQ(blob.size(), 4u + 9 + 9 + (9 + 32) + (9 + 18));
}

TEST(State, NotAStateBlob) {
  EXPECT_EQ(error_of({}),
            "participant `fluid` state: entry #0 at byte 0: expected the state blob to start with "
            "the magic \"PSB1\"; found 0 bytes in all (not a blob written by "
            "partita::StateWriter)");
  EXPECT_NE(error_of({'P', 'S', 'B', '2', 'u'}).find("found other bytes"), std::string::npos);
}

TEST(State, TruncatedBlobNamesTheEntry) {
  auto blob = sample();
  blob.resize(4 + 9 + 9 + 9 + 10);  // in the middle of the list's values
  EXPECT_EQ(error_of(blob),
            "participant `fluid` state: entry #2 at byte 31: expected the list's values (32 "
            "bytes); only 10 are left (truncated blob)");
  blob.resize(4 + 9);  // ends after the first entry
  EXPECT_EQ(error_of(blob),
            "participant `fluid` state: entry #1 at byte 13: expected a double; the blob ends "
            "here (truncated, or saved by another version of the program)");
  // Every cut of a valid blob fails cleanly.
  const auto full = sample();
  for (std::size_t n = 0; n < full.size(); ++n)
    EXPECT_NE(error_of(std::vector<std::uint8_t>(full.begin(), full.begin() + long(n))), "") << n;
}

TEST(State, GarbledTagOrLengthIsCaught) {
  auto blob = sample();
  blob[13] = 'u';  // the double's tag
  EXPECT_EQ(error_of(blob),
            "participant `fluid` state: entry #1 at byte 13: expected a double; found an unsigned "
            "integer (garbled, or saved by another version of the program)");
  blob = sample();
  blob[13] = 0x7f;
  EXPECT_NE(error_of(blob).find("found an unknown tag"), std::string::npos);
  // A hostile length: the reader refuses before allocating.
  blob = sample();
  const std::size_t string_len_at = 4 + 9 + 9 + 9 + 32 + 1;
  for (int i = 0; i < 8; ++i) blob[string_len_at + i] = 0xff;
  const std::string e = error_of(blob);
  EXPECT_NE(e.find("a length of 18446744073709551615 bytes of text but only 18 bytes are left"),
            std::string::npos)
      << e;
  StateReader r(blob, "s");
  r.get_u64();
  r.get_double();
  r.get_doubles();
  EXPECT_THROW(r.get_string(), partita::Error);
  // Random byte flips: an Error or a successful read, never anything else (ASan build: no
  // over-read).
  std::mt19937 rng(6);
  for (int k = 0; k < 5000; ++k) {
    auto f = sample();
    f[rng() % f.size()] = static_cast<std::uint8_t>(rng());
    error_of(f);
  }
}

TEST(State, OtherSizeOrLayoutIsRefused) {
  auto blob = sample();
  StateReader r(blob, "participant `solid` state");
  r.get_u64();
  r.get_double();
  std::vector<double> wrong(5);
  try {
    r.get_doubles(wrong);
    FAIL();
  } catch (const partita::Error& e) {
    EXPECT_STREQ(e.what(),
                 "participant `solid` state: entry #2 at byte 22: expected a list of 5 doubles; "
                 "found 4 (saved by a run with another size?)");
  }
  // Extra entries the reader does not expect.
  StateWriter w;
  w.put(std::uint64_t{1});
  w.put(2.0);
  StateReader short_reader(w.bytes(), "s");
  short_reader.get_u64();
  try {
    short_reader.expect_end();
    FAIL();
  } catch (const partita::Error& e) {
    EXPECT_STREQ(e.what(),
                 "s: entry #1 at byte 13: expected the end of the blob; 9 bytes are left (written "
                 "by another version of the program?)");
  }
}
