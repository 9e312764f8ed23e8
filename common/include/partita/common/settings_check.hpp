#pragma once
// `PROGRAM --check SETTINGS`: a participant program reads its settings file exactly as a coupled
// run would, and exits without connecting to anything. `fsi check CASE` calls it for every
// participant whose program has it (launcher/settings_check.hpp), so a misspelled key in
// `[participants.X.settings]` is found before a run folder is made.
//
// Relative paths in the file resolve against PARTITA_CASE_DIR when it is set (as in a run),
// else against the file's folder. Exit status (partita/common/exit_status.hpp): 0 the settings
// are valid ("<program>: <file>: settings valid" on stdout), 2 a settings error (its message,
// which names the key, on stderr as "<program>: <message>"), another status for other failures.
//
// Usage, first in main() (after print_version_if_asked):
//   if (auto s = check_settings_if_asked(argc, argv, "partita-tube-fluid",
//                                        [](const Config& c) { read_fluid_options(c); }))
//     return *s;
#include <functional>
#include <optional>
#include <string_view>

#include "partita/common/config.hpp"

namespace partita {

// std::nullopt unless argv[1] is `--check`; then the exit status for main().
std::optional<int> check_settings_if_asked(int argc, char** argv, std::string_view program,
                                           const std::function<void(const Config&)>& read);

}  // namespace partita
