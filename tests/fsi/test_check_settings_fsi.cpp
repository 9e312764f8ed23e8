// `fsi check` on cases/turek_hron_fsi1 reads the fluid's settings with `partita-fluid2d --check`
// and the solid's with `partita-solid --check` (which also builds the solid's mesh, as a run
// does): a misspelled or ill-typed setting of either, in the file or through --set, gives exit
// status 2 and a message naming the participant, the key and where it came from (the --set
// argument, or the case's [participants.X.settings] table), and no run folder. The tube
// programs' --check: tests/integration/test_check_settings.cpp.
#include <gtest/gtest.h>

#include "integration/run_support.hpp"

using namespace partita::testing;

TEST(CheckSettingsFsi, FluidAndSolidSettingsAreReadByTheirProgramsBeforeAnyRunFolder) {
  struct Row {
    const char* what;
    std::string from, to;  // an edit of the case file ("" = none)
    std::vector<std::string> sets;
    int code;
    std::vector<std::string> expected;
  };
  const std::string fsi1 = slurp(source("cases/turek_hron_fsi1/case.toml"));
  const std::vector<Row> rows{
      {"valid case",
       "",
       "",
       {},
       0,
       {"participant `fluid`: settings valid (partita-fluid2d --check)",
        "participant `solid`: settings valid (partita-solid --check)"}},
      {"fluid key misspelled in the file",
       "kinematic_viscosity =",
       "kinematic_viscosty =",
       {},
       2,
       {"participant `fluid` (partita-fluid2d --check) refuses its settings",
        "[participants.fluid.settings]", "`fluid.kinematic_viscosty`"}},
      {"solid key misspelled in the file",
       "poisson_ratio =",
       "poison_ratio =",
       {},
       2,
       {"participant `solid` (partita-solid --check)", "[participants.solid.settings]",
        "`materials[0].poison_ratio`", "Did you mean `poisson_ratio`?"}},
      {"fluid value of the wrong type by --set",
       "",
       "",
       {"participants.fluid.settings.grid.spacing=abc"},
       2,
       {"--set participants.fluid.settings.grid.spacing=abc: `grid.spacing` = \"abc\""}},
      {"solid choice misspelled by --set",
       "",
       "",
       {"participants.solid.settings.participant.mode=ifm"},
       2,
       {"--set participants.solid.settings.participant.mode=ifm: `participant.mode` = \"ifm\"",
        "Did you mean `ifem`?"}},
      {"an element of an array of tables by --set",
       "",
       "",
       {"participants.solid.settings.materials.0.densty=1000"},
       2,
       {"--set participants.solid.settings.materials.0.densty=1000: `materials[0].densty`"}},
  };
  for (const auto& row : rows) {
    SCOPED_TRACE(row.what);
    const fs::path base = fresh_dir("check-fsi");
    fs::create_directories(base / "case");
    // The case's files (flag.geo) beside the edited case.toml.
    for (const auto& e : fs::directory_iterator(source("cases/turek_hron_fsi1")))
      if (e.is_regular_file()) fs::copy_file(e.path(), base / "case" / e.path().filename());
    std::string text = fsi1;
    if (!row.from.empty()) {
      const auto at = text.find(row.from);
      ASSERT_NE(at, std::string::npos) << row.from;
      text.replace(at, row.from.size(), row.to);
    }
    std::ofstream(base / "case" / "case.toml", std::ios::trunc) << text;
    const auto r = fsi("check", base / "case", row.sets, "check-fsi-run");
    EXPECT_EQ(r.code, row.code) << r.output;
    for (const auto& e : row.expected)
      EXPECT_NE(r.output.find(e), std::string::npos) << e << "\n" << r.output;
    EXPECT_FALSE(fs::exists(base / "case" / "runs")) << "fsi check made a run folder";
  }
}
