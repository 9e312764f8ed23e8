#pragma once
// Names that become parts of file names (participants, run.name, fields, meshes, output stems).
//
// A name is 1 to 64 characters from [A-Za-z0-9_-] and starts with a letter or a digit. That
// keeps every file a program builds from it (`<run>/<name>.log`, `<output>/<name>-<time>/`)
// inside the folder it is meant for: no `/`, no `..`, no leading `-` (read as an option), no
// control characters or spaces (docs/architecture.md, "Names and limits").
#include <string>
#include <string_view>

namespace partita {

inline constexpr std::size_t kMaxNameLength = 64;

// "" when `name` is acceptable, else why not ("contains `/`", "is empty", ...).
std::string name_problem(std::string_view name);

// The rule, as an error message says it.
std::string name_rule();

// A file name inside a folder (`points.csv`): the name rule with `.` allowed after the first
// character. Without `/` it cannot name another folder.
std::string file_name_problem(std::string_view name);
std::string file_name_rule();

}  // namespace partita
