#pragma once
// Reading case files (TOML) with errors a person can act on.
//
// Every accessor knows the file it came from and the dotted key path, so an error reads like
//   case.toml:14: `coupling.acceleration.kind` = "aitkn" is not accepted.
//   Accepted values: `none`, `constant`, `aitken`, `iqn-ils`. Did you mean `aitken`?
//
// Usage: auto root = Config::load(path); auto c = root.table("coupling");
//        double tol = c.number("tolerance", {.min = 0, .min_exclusive = true});
//        c.check_keys({"tolerance", ...});   // unknown keys are errors with a hint
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace toml {
inline namespace v3 {
class table;
class node;
}  // namespace v3
}  // namespace toml

namespace partita {

struct Range {
  std::optional<double> min;
  std::optional<double> max;
  bool min_exclusive = false;
  bool max_exclusive = false;

  static Range above(double lo) { return {.min = lo, .min_exclusive = true}; }       // (lo, inf)
  static Range at_least(double lo) { return {.min = lo}; }                          // [lo, inf)
  static Range between(double lo, double hi) { return {.min = lo, .max = hi}; }     // [lo, hi]
};

class Config {
 public:
  // Parses a TOML file; a syntax error becomes a ConfigError naming the file, line and column.
  static Config load(const std::filesystem::path& file);
  // A participant's own settings, as `fsi run` hands them over: the file named by
  // PARTITA_SETTINGS, with relative paths resolved against PARTITA_CASE_DIR (the case folder).
  // Outside a launcher run, `fallback_file` (e.g. from the command line) is used instead.
  static Config load_settings(const std::filesystem::path& fallback_file = {});
  // Paths in the file resolve against `base` instead of the file's own folder.
  // `what` names the file in errors ("case file", "settings file"). Before parsing, the file
  // must be a regular file of at most 1 MiB nested at most 64 levels (input_file.hpp).
  static Config load(const std::filesystem::path& file, const std::filesystem::path& base,
                     const std::string& what = "case file");
  // Parses TOML text (for tests and for settings passed inline); `origin` names it in errors.
  static Config parse(std::string_view text, const std::string& origin);
  // A table already parsed (fsi's case with its `--set` keys, launcher/overrides.hpp), read as
  // the file `file` with paths resolving against `base`. A value whose TOML source is not `file`
  // (a `--set` argument) is cited by that source in errors, not by a line of `file`.
  static Config adopt(std::shared_ptr<toml::table> root, const std::filesystem::path& file,
                      const std::filesystem::path& base);

  const std::filesystem::path& file() const { return state_->file; }
  // Dotted path of this table inside the file ("" for the root).
  const std::string& path() const { return path_; }
  std::string key_path(std::string_view key) const;

  bool has(std::string_view key) const;
  bool is_array(std::string_view key) const;  // present and an array
  std::vector<std::string> keys() const;

  Config table(std::string_view key) const;  // required sub-table
  std::optional<Config> optional_table(std::string_view key) const;
  std::vector<Config> tables(std::string_view key) const;  // array of tables [[key]], may be empty

  double number(std::string_view key, const Range& range = {}) const;
  double number(std::string_view key, double fallback, const Range& range = {}) const;
  long long integer(std::string_view key, const Range& range = {}) const;
  long long integer(std::string_view key, long long fallback, const Range& range = {}) const;
  bool boolean(std::string_view key) const;
  bool boolean(std::string_view key, bool fallback) const;
  std::string string(std::string_view key) const;
  std::string string(std::string_view key, const std::string& fallback) const;
  // A string that must be one of `accepted`; the error lists them and the nearest one.
  // A string that becomes part of a file name: it must pass name_problem() (names.hpp).
  std::string name(std::string_view key) const;
  std::string name(std::string_view key, const std::string& fallback) const;
  // A file name in an output folder: must pass file_name_problem() (names.hpp).
  std::string file_name(std::string_view key, const std::string& fallback) const;
  std::string choice(std::string_view key, const std::vector<std::string>& accepted) const;
  std::string choice(std::string_view key, const std::vector<std::string>& accepted,
                     const std::string& fallback) const;
  std::vector<double> numbers(std::string_view key) const;
  std::vector<std::string> strings(std::string_view key, std::vector<std::string> fallback) const;
  // A path relative to the case file's folder, resolved; must exist when `must_exist`.
  std::filesystem::path file_path(std::string_view key, bool must_exist = true) const;

  // Throws on any key not in `allowed`, with the nearest allowed name.
  void check_keys(const std::vector<std::string>& allowed) const;

  // Throws a ConfigError located at `key` with the given explanation.
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;

  // The TOML text of this table (used to hand a participant its own settings).
  std::string to_toml() const;

 private:
  struct State {
    std::filesystem::path file;
    std::filesystem::path base;  // folder that relative paths resolve against
    std::shared_ptr<toml::table> root;
  };
  Config(std::shared_ptr<const State> state, const toml::table* table, std::string path);
  const toml::node* node(std::string_view key) const;
  std::string where(std::string_view key) const;  // "file:line: `path.key`"
  std::string found(std::string_view key) const;  // "= <value>"

  std::shared_ptr<const State> state_;
  const toml::table* table_;
  std::string path_;
};

}  // namespace partita
