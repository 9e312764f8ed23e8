#include "overrides.hpp"

#include <sstream>
#include <toml++/toml.h>

#include "partita/common/error.hpp"
#include "partita/common/input_file.hpp"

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

Overridden apply_overrides(const std::filesystem::path& case_file,
                           const std::vector<std::string>& assignments) {
  toml::table root;
  try {
    const std::string text = read_input_file(case_file, "case file");
    check_toml_depth(text, case_file.string());
    root = toml::parse(text, case_file.string());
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
    const std::string origin = "--set " + a;
    check_toml_depth(value, origin);
    try {
      parsed = toml::parse(std::string_view("v = " + value), std::string(origin));
    } catch (const toml::parse_error&) {
      // A bare word: a string, parsed as one so that it carries its origin too.
      std::ostringstream quoted;
      quoted << toml::value<std::string>(value);
      parsed = toml::parse(std::string_view("v = " + quoted.str()), std::string(origin));
    }
    const auto parts = split(key);
    toml::table* t = &root;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      toml::node* n = t->get(parts[i]);
      if (!n) {
        t->insert(parts[i], toml::table{});
        n = t->get(parts[i]);
      }
      if (n->is_array()) {
        // An array of tables ([[materials]]): the next part is the index, from 0.
        toml::array& arr = *n->as_array();
        const std::string& idx = parts[i + 1];
        const bool number = !idx.empty() && idx.find_first_not_of("0123456789") == std::string::npos;
        if (!number || i + 2 >= parts.size()) {
          throw ConfigError("--set " + a + ": `" + parts[i] + "` in " + case_file.string() +
                            " is an array (" + std::to_string(arr.size()) +
                            " elements): name an element by its index from 0 and then its key, "
                            "e.g. --set " + parts[i] + ".0.<key>=VALUE.");
        }
        const std::size_t k = std::stoul(idx);
        if (k >= arr.size() || !arr.get(k)->is_table()) {
          throw ConfigError("--set " + a + ": `" + parts[i] + "` in " + case_file.string() +
                            " has " + std::to_string(arr.size()) + " elements (indices 0 to " +
                            std::to_string(arr.size() == 0 ? 0 : arr.size() - 1) +
                            "), and its element " + idx + " is not there or not a table.");
        }
        t = arr.get(k)->as_table();
        ++i;  // the index was consumed
        continue;
      }
      if (!n->is_table()) {
        throw ConfigError("--set " + a + ": `" + parts[i] + "` in " + case_file.string() +
                          " is not a table, so it has no key `" + parts[i + 1] + "`.");
      }
      t = n->as_table();
    }
    // Moved, not copied: a toml++ node keeps its source (the --set argument) only when moved.
    t->insert_or_assign(parts.back(), std::move(*parsed.get("v")));
  }
  Overridden out;
  std::ostringstream os;
  os << root << "\n";
  out.text = os.str();
  out.root = std::make_shared<toml::table>(std::move(root));
  return out;
}

}  // namespace partita::launcher
