#pragma once
// Reading a case or settings file that may be anything a user (or a typo) points at: a FIFO
// that never ends, /dev/zero, a folder, a file of gigabytes, or a TOML text nested deeply
// enough to overflow the stack of a recursive parser. Each is refused with a message naming
// the file before anything is parsed (docs/architecture.md, "Names and limits").
//
//   read_input_file: the file must be a regular file (after following symlinks) of at most
//     kMaxInputFileBytes; it is opened non-blocking, so a FIFO cannot hang the check.
//   check_toml_depth: a pre-scan of the text; refuses tables nested deeper than kMaxTomlDepth
//     (dotted keys and table headers count one level per part, inline tables and arrays one
//     per bracket).
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace partita {

inline constexpr std::uintmax_t kMaxInputFileBytes = 1u << 20;  // 1 MiB
inline constexpr int kMaxTomlDepth = 64;

// The whole text of `file`; `what` names it in errors ("case file", "settings file").
std::string read_input_file(const std::filesystem::path& file, const std::string& what);

// The deepest nesting of the TOML text (0 for an empty text); see the header comment.
int toml_depth(std::string_view text);

// Throws ConfigError("<origin>: ... nested N levels deep; at most 64 ...") when over the limit.
void check_toml_depth(std::string_view text, const std::string& origin);

}  // namespace partita
