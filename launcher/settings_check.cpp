#include "settings_check.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <regex>

#include "partita/common/error.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/common/printable.hpp"
#include "supervisor.hpp"

namespace partita::launcher {

namespace fs = std::filesystem;

const std::vector<std::string>& programs_with_check() {
  static const std::vector<std::string> names{"partita-fluid2d", "partita-solid",
                                              "partita-tube-fluid", "partita-tube-solid"};
  return names;
}

namespace {

// A private folder for the settings files, removed on every way out.
struct TempFolder {
  fs::path dir;
  TempFolder() {
    char tmpl[] = "/tmp/partita-check-XXXXXX";
    if (!::mkdtemp(tmpl)) throw Error("cannot create a folder in /tmp for `fsi check`");
    dir = tmpl;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

// The `--set` argument whose key is `key` or a table holding it (the last one wins, as in
// apply_overrides), or "".
std::string set_of(const std::string& key, const std::vector<std::string>& sets) {
  std::string found;
  for (const auto& a : sets) {
    const std::string k = a.substr(0, a.find('='));
    if (key == k || key.rfind(k + ".", 0) == 0) found = a;
  }
  return found;
}

}  // namespace

std::string locate_settings_error(const std::string& message, const std::string& settings_file,
                                  const std::string& name, const fs::path& case_file,
                                  const std::vector<std::string>& sets) {
  // The key the message names: the first `a.b.c` after the file's location (Config::where). A
  // key of an array of tables reads `materials[0].density`; --set names it materials.0.density.
  std::string located = "`" + case_file.string() + "` [participants." + name + ".settings]";
  const std::regex key_re("`([A-Za-z0-9_.\\[\\]-]+)`");
  if (std::smatch m; std::regex_search(message, m, key_re)) {
    const std::string key = std::regex_replace(m[1].str(), std::regex("\\[([0-9]+)\\]"), ".$1");
    if (const std::string a = set_of("participants." + name + ".settings." + key, sets); !a.empty())
      located = "--set " + printable(a);
  }
  std::string out = message;
  const std::regex loc_re(
      std::regex_replace(settings_file, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
      "(:[0-9]+(:[0-9]+)?)?");
  return std::regex_replace(out, loc_re, located);
}

std::vector<std::string> check_participant_settings(const coupler::CaseSpec& spec,
                                                    const std::map<std::string, fs::path>& programs,
                                                    const fs::path& case_dir,
                                                    const fs::path& case_file,
                                                    const std::vector<std::string>& sets) {
  std::vector<std::string> lines;
  std::optional<TempFolder> tmp;
  for (const auto& [name, p] : spec.participants) {
    const auto prog = programs.find(name);
    const std::string base = prog == programs.end() ? "" : prog->second.filename().string();
    bool known = false;
    for (const auto& n : programs_with_check()) known = known || n == base;
    if (!known) {
      lines.push_back(
          "participant `" + name + "`: settings not checked (" +
          (p.external ? std::string("started by hand") : printable(p.program) + " has no --check") +
          "; they are read when it runs)");
      continue;
    }
    if (!tmp) tmp.emplace();
    const fs::path settings = tmp->dir / (name + ".settings.toml");
    {
      std::ofstream os(settings);
      os << p.settings_toml << "\n";
      if (!os.flush()) throw FileError("cannot write " + settings.string() + " for `fsi check`");
    }
    const fs::path log = tmp->dir / (name + ".check.log");
    std::vector<Child> child{spawn({.name = name,
                                    .program = prog->second,
                                    .args = {"--check", settings.string()},
                                    .env = {{"PARTITA_CASE_DIR", case_dir.string()},
                                            {"PARTITA_ENDPOINT", ""},
                                            {"PARTITA_SETTINGS", ""}},
                                    .log = log,
                                    .cwd = tmp->dir})};
    // Reading settings is quick; a solid's mesh may take a few seconds to build.
    constexpr double kCheckSeconds = 120;
    if (!wait_all(child, kCheckSeconds)) {
      stop_all(child, 2.0);
      throw Error("participant `" + name + "`: " + base + " --check did not finish within " +
                  std::to_string(static_cast<int>(kCheckSeconds)) + " s");
    }
    const int st = child[0].status;
    if (exited_ok(st)) {
      lines.push_back("participant `" + name + "`: settings valid (" + base + " --check)");
      continue;
    }
    std::ifstream in(log);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    while (!text.empty() && text.back() == '\n') text.pop_back();
    if (text.rfind(base + ": ", 0) == 0) text.erase(0, base.size() + 2);  // named below
    const std::string what =
        "participant `" + name + "` (" + base + " --check) refuses its " + "settings: " +
        printable_lines(locate_settings_error(text, settings.string(), name, case_file, sets));
    if (WIFEXITED(st) && WEXITSTATUS(st) == exit_status::kBadInput) throw ConfigError(what);
    throw Error(what + " (" + describe_status(st) + ")");
  }
  return lines;
}

}  // namespace partita::launcher
