// libFuzzer target: the case-file reader. Any text must parse into a Config or throw
// ConfigError: never crash, overflow the stack (toml++ recurses per nesting level: the depth
// pre-scan of input_file.hpp must refuse what would go deep) or hang. Whatever parses is walked
// key by key through the accessors, re-serialized with to_toml() and parsed again.
#include <cstdint>
#include <string_view>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/common/input_file.hpp"

namespace {

void walk(const partita::Config& c) {
  for (const auto& k : c.keys()) {
    try {
      if (const auto t = c.optional_table(k)) {
        walk(*t);
      } else if (c.is_array(k)) {
        for (const auto& e : c.tables(k)) walk(e);
      } else {
        (void)c.string(k);
      }
    } catch (const partita::ConfigError&) {
      // A value of another type than asked for: the accessor's error, as it should be.
    }
    try {
      (void)c.number(k);
    } catch (const partita::ConfigError&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > partita::kMaxInputFileBytes) return 0;  // read_input_file refuses these unread
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto c = partita::Config::parse(text, "fuzz.toml");
    walk(c);
    (void)partita::Config::parse(c.to_toml(), "again.toml");
  } catch (const partita::ConfigError&) {
  }
  return 0;
}
