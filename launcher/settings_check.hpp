#pragma once
// `fsi check CASE`: each participant's settings read by its own program (`PROGRAM --check
// SETTINGS`, partita/common/settings_check.hpp) before anything else happens, so a misspelled
// key in `[participants.X.settings]` is found without a run folder. The Partita programs that
// have `--check` are listed in programs_with_check(); another program (your own solver, a
// Python script) is not started by `fsi check`: its settings are read when it runs.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "coupler/config/case_spec.hpp"

namespace partita::launcher {

const std::vector<std::string>& programs_with_check();

// One line per participant checked ("participant `fluid`: settings valid (partita-fluid2d
// --check)") or skipped. Throws a ConfigError for the first participant whose program refuses
// its settings: the program's message with the settings file's location replaced by the case
// table (`[participants.X.settings]`), or by the `--set` argument that set the key when one did.
std::vector<std::string> check_participant_settings(
    const coupler::CaseSpec& spec, const std::map<std::string, std::filesystem::path>& programs,
    const std::filesystem::path& case_dir, const std::filesystem::path& case_file,
    const std::vector<std::string>& sets);

// The message of a settings error from participant `name`'s program, whose settings file was
// `settings_file`, located in the case: every "settings_file[:line]" becomes the `--set`
// argument that set the key the message names (participants.<name>.settings.<key>, or a table
// holding it), else "case_file [participants.<name>.settings]".
std::string locate_settings_error(const std::string& message, const std::string& settings_file,
                                  const std::string& name, const std::filesystem::path& case_file,
                                  const std::vector<std::string>& sets);

}  // namespace partita::launcher
