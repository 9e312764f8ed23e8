#pragma once
// `fsi run CASE --set coupling.acceleration.kind=aitken`: a case-file key set from the command
// line (sweeps use this). The value is TOML (numbers, true/false, "strings"; a bare word is taken
// as a string). The result is the case's TOML text with the keys replaced or added. An element of
// an array of tables is named by its index from 0: `participants.solid.settings.materials.0.density`.
//
// Each value set keeps its origin, the `--set` argument, as its TOML source: an error about it
// (Config::where) cites "--set KEY=VALUE", not a line of the re-serialized case.
#include <filesystem>
#include <memory>
#include <string>
#include <toml++/toml.h>
#include <vector>

namespace partita::launcher {

struct Overridden {
  std::shared_ptr<toml::table> root;  // the case with the keys set; the values know their --set
  std::string text;                   // its TOML text, for the run folder's case.toml
};

Overridden apply_overrides(const std::filesystem::path& case_file,
                           const std::vector<std::string>& assignments);

}  // namespace partita::launcher
