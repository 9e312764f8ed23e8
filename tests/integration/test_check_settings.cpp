// `fsi check` reads each participant's settings with the participant's own program
// (`PROGRAM --check SETTINGS`, partita/common/settings_check.hpp), and `--set` errors cite the
// `--set` argument. On the tube case (partita-tube-fluid, partita-tube-solid): a misspelled
// or ill-typed setting, in the case file or through --set, is refused with exit status 2 and a
// message naming the key and where it came from, and no run folder is made. The fluid2d and
// solid programs are checked the same way in tests/fsi/test_check_settings_fsi.cpp.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "integration/run_support.hpp"

using namespace partita::testing;

namespace {

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

struct CheckRow {
  const char* what;
  std::string from, to;           // an edit of the case file ("" = none)
  std::vector<std::string> sets;  // --set arguments
  int code;
  std::vector<std::string> expected;  // in fsi's output
};

}  // namespace

TEST(CheckSettings, FsiCheckReadsEveryParticipantsSettingsAndCitesTheSetArgument) {
  const std::string tube = slurp(source("cases/elastic_tube_1d/case.toml"));
  const std::vector<CheckRow> rows{
      {"valid case",
       "",
       "",
       {},
       0,
       {"valid (serial-implicit",
        "participant `fluid`: settings valid (partita-tube-fluid --check)",
        "participant `solid`: settings valid (partita-tube-solid --check)"}},
      {"fluid key misspelled in the file",
       "outlet_wave_speed =",
       "outlet_wave_sped =",
       {},
       2,
       {"participant `fluid` (partita-tube-fluid --check) refuses its settings",
        "[participants.fluid.settings]", "`outlet_wave_sped`",
        "Did you mean `outlet_wave_speed`?"}},
      {"solid key misspelled in the file",
       "young_modulus =",
       "young_modulis =",
       {},
       2,
       {"participant `solid` (partita-tube-solid --check)", "`young_modulis`",
        "Did you mean `young_modulus`?"}},
      {"solid value out of range in the file",
       "wall_thickness = 1.0",
       "wall_thickness = -1.0",
       {},
       2,
       {"participant `solid`", "`wall_thickness` = -1"}},
      {"fluid value of the wrong type by --set",
       "",
       "",
       {"participants.fluid.settings.cells=abc"},
       2,
       {"--set participants.fluid.settings.cells=abc: `cells` = \"abc\"", "whole number"}},
      {"unknown fluid key by --set",
       "",
       "",
       {"participants.fluid.settings.celss=100"},
       2,
       {"--set participants.fluid.settings.celss=100: `celss`", "Did you mean `cells`?"}},
      {"a case key of the wrong type by --set",
       "",
       "",
       {"coupling.max_iterations=many"},
       2,
       {"--set coupling.max_iterations=many: `coupling.max_iterations` = \"many\""}},
      {"the tube switched to serial-explicit by --set",
       "",
       "",
       {"coupling.scheme=serial-explicit"},
       0,
       {"valid (serial-explicit", "note: `coupling.max_iterations` is not used: serial-explicit",
        "note: `coupling.acceleration` (kind = \"iqn-ils\") is not used"}},
      {"a case key out of range by --set",
       "",
       "",
       {"run.window_size=-0.01"},
       2,
       {"--set run.window_size=-0.01: `run.window_size` = -0.01"}},
  };
  for (const auto& row : rows) {
    SCOPED_TRACE(row.what);
    const fs::path base = fresh_dir("check-settings");
    fs::create_directories(base / "case");
    std::ofstream(base / "case" / "case.toml")
        << (row.from.empty() ? tube : replaced(tube, row.from, row.to));
    const auto r = fsi("check", base / "case", row.sets, "check-settings-run");
    EXPECT_EQ(r.code, row.code) << r.output;
    for (const auto& e : row.expected)
      EXPECT_NE(r.output.find(e), std::string::npos) << e << "\n" << r.output;
    // No line of the re-serialized case is cited for a --set value.
    if (!row.sets.empty() && row.code != 0) {
      EXPECT_EQ(r.output.find("case.toml:"), std::string::npos) << r.output;
    }
    EXPECT_FALSE(fs::exists(base / "case" / "runs")) << "fsi check made a run folder";
  }
}

// The programs' --check on its own: exit 0 on the case's settings, 2 naming the key otherwise,
// and a usage error (2) without the file.
TEST(CheckSettings, TubeProgramsCheckTheirSettingsWithoutConnecting) {
  struct Row {
    const char* program;
    std::string settings;
    int code;
    const char* expected;
  };
  // The tube case's settings tables (cases/elastic_tube_1d/case.toml).
  const std::string fluid =
      "length = 10.0\ncells = 100\ninlet_velocity_mean = 10.0\ninlet_velocity_amplitude = 3.0\n"
      "inlet_velocity_frequency = 5.0\noutlet = \"non-reflecting\"\noutlet_wave_speed = 94.1396\n"
      "initial_area = 1.0\ninitial_velocity = 10.0\ninitial_pressure = 0.0\n";
  const std::string solid =
      "model = \"tube-law\"\nlength = 10.0\ncells = 100\nr0 = 0.5641895835477563\n"
      "young_modulus = 10000.0\nwall_thickness = 1.0\nfluid_density = 1.0\np0 = 0.0\n";
  const std::vector<Row> rows{
      {"partita-tube-fluid", fluid, 0, "settings valid"},
      {"partita-tube-fluid", fluid + "cels = 100\n", 2, "`cels`"},
      {"partita-tube-fluid", "length = \"ten\"\n", 2, "`length` = \"ten\""},
      {"partita-tube-solid", solid, 0, "settings valid"},
      {"partita-tube-solid", "model = \"tube-lw\"\n", 2, "Did you mean `tube-law`?"},
  };

  for (const auto& row : rows) {
    SCOPED_TRACE(std::string(row.program) + ": " + row.settings);
    const fs::path base = fresh_dir("check-program");
    std::ofstream(base / "s.toml") << row.settings;
    const std::string cmd =
        "PARTITA_ENDPOINT=ipc:///nonexistent timeout 20 '" + binary(row.program).string() +
        "' --check '" + (base / "s.toml").string() + "' > '" + (base / "out").string() + "' 2>&1";
    const int st = std::system(cmd.c_str());
    const std::string out = slurp(base / "out");
    EXPECT_EQ(WIFEXITED(st) ? WEXITSTATUS(st) : -1, row.code) << out;
    EXPECT_NE(out.find(row.expected), std::string::npos) << out;
  }
  const int st = std::system(
      ("'" + binary("partita-tube-fluid").string() + "' --check > /dev/null 2>&1").c_str());
  EXPECT_EQ(WIFEXITED(st) ? WEXITSTATUS(st) : -1, 2);
}

// summary.json is written and read with nlohmann/json: a refusal whose text holds quotes (the
// participant's `model` = "tube-lw") is a valid JSON string there, read back whole by fsi (its
// "run failed" line) and by any JSON reader. Before, the coupler's writer escaped by hand and
// fsi found values by string search.
TEST(CheckSettings, SummaryJsonHoldsAQuotedRefusalAsValidJson) {
  const auto r = fsi("run", source("cases/elastic_tube_1d"),
                     {"participants.solid.settings.model=\"tube-lw\""}, "summary-json");
  EXPECT_EQ(r.code, 2) << r.output;
  std::ifstream in(r.dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(j.is_object()) << slurp(r.dir / "summary.json");
  EXPECT_EQ(j.at("status").get<std::string>(), "failed");
  const std::string error = j.at("error").get<std::string>();
  EXPECT_NE(error.find("`model` = \"tube-lw\": is not accepted"), std::string::npos) << error;
  EXPECT_NE(r.output.find("the coupler exited with status 4: " + error), std::string::npos)
      << r.output;
}
