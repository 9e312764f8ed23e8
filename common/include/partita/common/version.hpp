#pragma once
// The release of this build and the revision of the source it was built from, for `--version`
// and every run's summary (summary.json, summary.toml), so a result can be traced to its code.
// version(): project(VERSION) of the top CMakeLists.txt. revision(): `git describe --always
// --dirty` of the source tree when the library was built ("-dirty": uncommitted changes), the
// configure option PARTITA_REVISION when set (a build from a release tarball), else "unknown".
#include <string>
#include <string_view>

namespace partita {

std::string_view version();   // "0.1.0"
std::string_view revision();  // "213e02b3e4b4", "v0.1.0-3-g213e02b3e4b4-dirty" or "unknown"

// "<program> <version> (revision <revision>)": the line every program's --version prints.
std::string version_line(std::string_view program);

// For a program's main(): true (after printing version_line(program) on stdout) when the
// command line is `program --version`; the caller then exits with status 0.
bool print_version_if_asked(int argc, char** argv, std::string_view program);

}  // namespace partita
