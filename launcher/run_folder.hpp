#pragma once
// The run folder: <output>/<case name>-<UTC time>, owner-only (0700) because the coupler's ipc
// socket lives in it. It receives the effective case.toml (with --set applied), one settings
// file per participant, their logs, and everything the coupler writes.
#include <filesystem>
#include <string>

#include "coupler/config/case_spec.hpp"

namespace partita::launcher {

struct RunFolder {
  std::filesystem::path dir;
  std::filesystem::path case_file;  // the effective case, inside dir
  std::string token;                // random, 128 bits, hex
};

// `requested`: exact folder from --run-dir (must not exist, or be an empty folder owned by the
// user running fsi), or empty for the default under the case's output folder.
RunFolder make_run_folder(const coupler::CaseSpec& spec, const std::string& case_text,
                          const std::filesystem::path& requested);

std::string random_token();

// <run>/<name>.<suffix> (settings.toml, log, env): throws if `name` breaks the name rule
// (partita/common/names.hpp), so no participant file lands outside the run folder.
std::filesystem::path participant_file(const RunFolder& rf, const std::string& name,
                                       const std::string& suffix);

}  // namespace partita::launcher
