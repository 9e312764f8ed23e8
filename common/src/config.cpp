#include "partita/common/config.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <toml++/toml.h>

#include "partita/common/error.hpp"
#include "partita/common/input_file.hpp"
#include "partita/common/names.hpp"
#include "partita/common/printable.hpp"
#include "partita/common/strings.hpp"

namespace partita {

namespace {
std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

std::string render(const toml::node& n) {
  std::ostringstream os;
  if (n.is_table()) return "{...}";
  if (n.is_array()) {
    os << *n.as_array();
  } else if (n.is_string()) {
    os << '"' << n.as_string()->get() << '"';
  } else if (n.is_integer()) {
    os << n.as_integer()->get();
  } else if (n.is_floating_point()) {
    os << n.as_floating_point()->get();
  } else if (n.is_boolean()) {
    os << (n.as_boolean()->get() ? "true" : "false");
  } else {
    os << "<date/time>";
  }
  return os.str();
}

std::string describe(const Range& r) {
  std::ostringstream os;
  if (r.min && r.max) {
    os << (r.min_exclusive ? "(" : "[") << *r.min << ", " << *r.max << (r.max_exclusive ? ")" : "]");
  } else if (r.min) {
    os << (r.min_exclusive ? "> " : ">= ") << *r.min;
  } else if (r.max) {
    os << (r.max_exclusive ? "< " : "<= ") << *r.max;
  }
  return os.str();
}

bool in_range(double v, const Range& r) {
  if (r.min && (r.min_exclusive ? !(v > *r.min) : !(v >= *r.min))) return false;
  if (r.max && (r.max_exclusive ? !(v < *r.max) : !(v <= *r.max))) return false;
  return true;
}
}  // namespace

Config::Config(std::shared_ptr<const State> state, const toml::table* table, std::string path)
    : state_(std::move(state)), table_(table), path_(std::move(path)) {}

Config Config::load(const std::filesystem::path& file) { return load(file, file.parent_path()); }

Config Config::load_settings(const std::filesystem::path& fallback_file) {
  const char* env = std::getenv("PARTITA_SETTINGS");
  const std::filesystem::path file = env && *env ? std::filesystem::path(env) : fallback_file;
  if (file.empty()) {
    throw ConfigError("no settings: PARTITA_SETTINGS is not set (it is when `fsi run` starts " +
                      std::string("this program) and no settings file was given."));
  }
  const char* base = std::getenv("PARTITA_CASE_DIR");
  return load(file, base && *base ? std::filesystem::path(base) : file.parent_path(),
              "settings file");
}

Config Config::load(const std::filesystem::path& file, const std::filesystem::path& base,
                    const std::string& what) {
  if (!std::filesystem::exists(file)) {
    throw ConfigError(file.string() + ": no such case file. Give the path of a case.toml, or of " +
                      "the case folder that holds one.");
  }
  // A FIFO, a device, a folder, a huge or a too deeply nested file: refused before parsing.
  const std::string text = read_input_file(file, what);
  check_toml_depth(text, file.string());
  auto state = std::make_shared<State>();
  state->file = file;
  state->base = base;
  try {
    state->root = std::make_shared<toml::table>(toml::parse(text, file.string()));
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << file.string() << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": not valid TOML: " << e.description();
    throw ConfigError(os.str());
  }
  const toml::table* t = state->root.get();
  return Config(std::move(state), t, "");
}

Config Config::parse(std::string_view text, const std::string& origin) {
  check_toml_depth(text, origin);
  auto state = std::make_shared<State>();
  state->file = origin;
  try {
    state->root = std::make_shared<toml::table>(toml::parse(text, origin));
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << origin << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": not valid TOML: " << e.description();
    throw ConfigError(os.str());
  }
  const toml::table* t = state->root.get();
  return Config(std::move(state), t, "");
}

Config Config::adopt(std::shared_ptr<toml::table> root, const std::filesystem::path& file,
                     const std::filesystem::path& base) {
  auto state = std::make_shared<State>();
  state->file = file;
  state->base = base;
  state->root = std::move(root);
  const toml::table* t = state->root.get();
  return Config(std::move(state), t, "");
}

std::string Config::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const toml::node* Config::node(std::string_view key) const { return table_->get(key); }

std::string Config::where(std::string_view key) const {
  std::ostringstream os;
  const toml::node* n = node(key);
  // A value set on fsi's command line: its origin is the `--set` argument (Config::adopt).
  if (n && n->source().path && *n->source().path != state_->file.string()) {
    os << printable(*n->source().path) << ": `" << printable(key_path(key)) << "`";
    return os.str();
  }
  // Paths, keys and values came from outside: printed with control characters escaped.
  os << printable(state_->file.string());
  if (n && n->source().begin.line > 0) {
    os << ":" << n->source().begin.line;
  } else if (table_->source().begin.line > 0) {
    os << ":" << table_->source().begin.line;
  }
  os << ": `" << printable(key_path(key)) << "`";
  return os.str();
}

std::string Config::found(std::string_view key) const {
  const toml::node* n = node(key);
  return n ? " = " + printable(render(*n)) : std::string{};
}

void Config::fail(std::string_view key, const std::string& what) const {
  throw ConfigError(where(key) + found(key) + ": " + what);
}

bool Config::has(std::string_view key) const { return node(key) != nullptr; }

std::vector<std::string> Config::keys() const {
  std::vector<std::string> out;
  for (auto&& [k, v] : *table_) out.emplace_back(k.str());
  return out;
}

Config Config::table(std::string_view key) const {
  const toml::node* n = node(key);
  if (!n) {
    std::string hint = nearest_name(key, keys());
    throw ConfigError(state_->file.string() + ": missing table `[" + key_path(key) + "]`." +
                      (hint.empty() ? "" : " Found `" + key_path(hint) + "`: did you mean `" +
                                               key_path(key) + "`?"));
  }
  if (!n->is_table()) fail(key, "must be a table, found " + type_name(*n) + ".");
  return Config(state_, n->as_table(), key_path(key));
}

std::optional<Config> Config::optional_table(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return table(key);
}

std::vector<Config> Config::tables(std::string_view key) const {
  std::vector<Config> out;
  const toml::node* n = node(key);
  if (!n) return out;
  if (!n->is_array_of_tables()) {
    fail(key, "must be an array of tables (`[[" + key_path(key) + "]]`), found " + type_name(*n) +
                  ".");
  }
  const auto& arr = *n->as_array();
  for (std::size_t i = 0; i < arr.size(); ++i) {
    out.push_back(Config(state_, arr[i].as_table(), key_path(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

static void require_present(const Config& c, std::string_view key) {
  if (!c.has(key)) {
    std::string hint = nearest_name(key, c.keys());
    throw ConfigError(c.file().string() + ": missing key `" + c.key_path(key) + "`." +
                      (hint.empty() ? "" : " Found `" + c.key_path(hint) + "`: did you mean `" +
                                               std::string(key) + "`?"));
  }
}

double Config::number(std::string_view key, const Range& range) const {
  require_present(*this, key);
  const toml::node* n = node(key);
  double v;
  if (n->is_floating_point()) {
    v = n->as_floating_point()->get();
  } else if (n->is_integer()) {
    v = static_cast<double>(n->as_integer()->get());
  } else {
    fail(key, "must be a number, found " + type_name(*n) + ".");
  }
  if (!std::isfinite(v)) fail(key, "must be a finite number.");
  if (!in_range(v, range)) fail(key, "out of range: accepted values are " + describe(range) + ".");
  return v;
}

double Config::number(std::string_view key, double fallback, const Range& range) const {
  return has(key) ? number(key, range) : fallback;
}

long long Config::integer(std::string_view key, const Range& range) const {
  require_present(*this, key);
  const toml::node* n = node(key);
  if (!n->is_integer()) fail(key, "must be a whole number, found " + type_name(*n) + ".");
  long long v = n->as_integer()->get();
  if (!in_range(static_cast<double>(v), range)) {
    fail(key, "out of range: accepted values are " + describe(range) + ".");
  }
  return v;
}

long long Config::integer(std::string_view key, long long fallback, const Range& range) const {
  return has(key) ? integer(key, range) : fallback;
}

bool Config::boolean(std::string_view key) const {
  require_present(*this, key);
  const toml::node* n = node(key);
  if (!n->is_boolean()) fail(key, "must be true or false, found " + type_name(*n) + ".");
  return n->as_boolean()->get();
}

bool Config::boolean(std::string_view key, bool fallback) const {
  return has(key) ? boolean(key) : fallback;
}

std::string Config::string(std::string_view key) const {
  require_present(*this, key);
  const toml::node* n = node(key);
  if (!n->is_string()) fail(key, "must be a string, found " + type_name(*n) + ".");
  return n->as_string()->get();
}

std::string Config::string(std::string_view key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string Config::name(std::string_view key) const {
  std::string v = string(key);
  if (const std::string why = name_problem(v); !why.empty()) {
    fail(key, why + ": " + name_rule() + ".");
  }
  return v;
}

std::string Config::name(std::string_view key, const std::string& fallback) const {
  return has(key) ? name(key) : fallback;
}

std::string Config::file_name(std::string_view key, const std::string& fallback) const {
  if (!has(key)) return fallback;
  std::string v = string(key);
  if (const std::string why = file_name_problem(v); !why.empty()) {
    fail(key, why + ": " + file_name_rule() + ".");
  }
  return v;
}

std::string Config::choice(std::string_view key, const std::vector<std::string>& accepted) const {
  std::string v = string(key);
  for (const auto& a : accepted) {
    if (a == v) return v;
  }
  std::string hint = nearest_name(v, accepted);
  fail(key, "is not accepted. Accepted values: " + join_quoted(accepted) + "." +
                (hint.empty() ? "" : " Did you mean `" + hint + "`?"));
}

std::string Config::choice(std::string_view key, const std::vector<std::string>& accepted,
                           const std::string& fallback) const {
  return has(key) ? choice(key, accepted) : fallback;
}

bool Config::is_array(std::string_view key) const {
  const toml::node* n = has(key) ? node(key) : nullptr;
  return n != nullptr && n->is_array();
}

std::vector<double> Config::numbers(std::string_view key) const {
  require_present(*this, key);
  const toml::node* n = node(key);
  if (!n->is_array()) fail(key, "must be an array of numbers, found " + type_name(*n) + ".");
  std::vector<double> out;
  for (const auto& e : *n->as_array()) {
    if (e.is_floating_point()) {
      out.push_back(e.as_floating_point()->get());
    } else if (e.is_integer()) {
      out.push_back(static_cast<double>(e.as_integer()->get()));
    } else {
      fail(key, "must be an array of numbers; an element is " + type_name(e) + ".");
    }
    if (!std::isfinite(out.back())) fail(key, "must hold finite numbers only.");
  }
  return out;
}

std::vector<std::string> Config::strings(std::string_view key,
                                         std::vector<std::string> fallback) const {
  if (!has(key)) return fallback;
  const toml::node* n = node(key);
  if (!n->is_array()) fail(key, "must be an array of strings, found " + type_name(*n) + ".");
  std::vector<std::string> out;
  for (const auto& e : *n->as_array()) {
    if (!e.is_string()) fail(key, "must be an array of strings; an element is " + type_name(e) + ".");
    out.push_back(e.as_string()->get());
  }
  return out;
}

std::filesystem::path Config::file_path(std::string_view key, bool must_exist) const {
  std::filesystem::path p = string(key);
  if (p.is_relative()) p = state_->base / p;
  if (must_exist && !std::filesystem::exists(p)) {
    fail(key, "no such file: " + p.string() + ". Paths are relative to the case folder " +
                  state_->base.string() + ".");
  }
  return p;
}

void Config::check_keys(const std::vector<std::string>& allowed) const {
  for (const auto& k : keys()) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k;
    if (!ok) {
      std::string hint = nearest_name(k, allowed);
      fail(k, "unknown key. Accepted keys here: " + join_quoted(allowed) + "." +
                  (hint.empty() ? "" : " Did you mean `" + hint + "`?"));
    }
  }
}

std::string Config::to_toml() const {
  std::ostringstream os;
  os << *table_;
  return os.str();
}

}  // namespace partita
