#include "overrides.hpp"

#include <sstream>
#include <toml++/toml.h>

#include "partita/common/error.hpp"

namespace partita::launcher {

namespace {
std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string p;
  while (std::getline(ss, p, '.')) parts.push_back(p);
  return parts;
}
}  // namespace

std::string apply_overrides(const std::filesystem::path& case_file,
                            const std::vector<std::string>& assignments) {
  toml::table root;
  try {
    root = toml::parse_file(case_file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << case_file.string() << ":" << e.source().begin.line << ": not valid TOML: "
       << e.description();
    throw ConfigError(os.str());
  }
  for (const auto& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError("--set " + a + ": expected KEY=VALUE, e.g. --set coupling.scheme=" +
                        "\"serial-implicit\"");
    }
    const std::string key = a.substr(0, eq);
    std::string value = a.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", value}};  // a bare word: a string
    }
    const auto parts = split(key);
    toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      toml::node* n = t->get(parts[i]);
      if (!n) {
        t->insert(parts[i], toml::table{});
        n = t->get(parts[i]);
      }
      if (!n->is_table()) {
        throw ConfigError("--set " + a + ": `" + parts[i] + "` in " + case_file.string() +
                          " is not a table, so it has no key `" + parts[i + 1] + "`.");
      }
      t = n->as_table();
    }
    t->insert_or_assign(parts.back(), *parsed.get("v"));
  }
  std::ostringstream os;
  os << root << "\n";
  return os.str();
}

}  // namespace partita::launcher
