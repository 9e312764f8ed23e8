#pragma once
// `fsi run CASE --set coupling.acceleration.kind=aitken`: a case-file key set from the command
// line (sweeps use this). The value is TOML (numbers, true/false, "strings"; a bare word is taken
// as a string). The result is the case's TOML text with the keys replaced or added. An element of
// an array of tables is named by its index from 0: `participants.solid.settings.materials.0.density`.
#include <filesystem>
#include <string>
#include <vector>

namespace partita::launcher {

std::string apply_overrides(const std::filesystem::path& case_file,
                            const std::vector<std::string>& assignments);

}  // namespace partita::launcher
