// Table-driven: malformed case files. Each row breaks one thing in the tube case and names the
// text the error must contain: the file, the key, and what to do about it.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "coupler/config/case_spec.hpp"
#include "partita/common/error.hpp"

using namespace partita;
using namespace partita::coupler;

namespace {

std::string tube_case() {
  std::ifstream in(std::string(PARTITA_SOURCE_DIR) + "/cases/elastic_tube_1d/case.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Row {
  const char* what;
  std::string (*mutate)(std::string);
  std::vector<const char*> expected;  // substrings of the error message
};

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "the tube case no longer contains: " << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

const Row kRows[] = {
    {"missing [run] table", [](std::string s) { return replace(s, "[run]", "[runn]"); },
     {"`runn`", "unknown key", "Did you mean `run`?"}},
    {"missing window_size",
     [](std::string s) { return replace(s, "window_size = 0.01", "windowsize = 0.01"); },
     {"unknown key", "`run.windowsize`", "Did you mean `window_size`?"}},
    {"wrong type", [](std::string s) { return replace(s, "end_time = 1.0", "end_time = \"1\""); },
     {"`run.end_time` = \"1\"", "must be a number, found a string"}},
    {"negative window",
     [](std::string s) { return replace(s, "window_size = 0.01", "window_size = -0.01"); },
     {"`run.window_size` = -0.01", "out of range", "> 0"}},
    {"end time not a whole number of windows",
     [](std::string s) { return replace(s, "end_time = 1.0", "end_time = 1.005"); },
     {"`run.end_time`", "whole number of windows", "Change end_time or window_size"}},
    {"negative checkpoint interval",
     [](std::string s) {
       return replace(s, "end_time = 1.0", "end_time = 1.0\ncheckpoint_interval = -5");
     },
     {"`run.checkpoint_interval` = -5", "out of range"}},
    {"fractional checkpoint interval",
     [](std::string s) {
       return replace(s, "end_time = 1.0", "end_time = 1.0\ncheckpoint_interval = 2.5");
     },
     {"`run.checkpoint_interval` = 2.5"}},
    {"misspelt checkpoint interval",
     [](std::string s) {
       return replace(s, "end_time = 1.0", "end_time = 1.0\ncheckpoint_intervall = 5");
     },
     {"`run.checkpoint_intervall`", "Did you mean `checkpoint_interval`?"}},
    {"unknown scheme",
     [](std::string s) {
       return replace(s, "scheme = \"serial-implicit\"", "scheme = \"serial-implict\"");
     },
     {"`coupling.scheme` = \"serial-implict\"", "Accepted values", "Did you mean `serial-implicit`?"}},
    {"unknown participant in exchange",
     [](std::string s) { return replace(s, "from = \"fluid\"", "from = \"fluit\""); },
     {"`coupling.exchange[0].from` = \"fluit\"", "Did you mean `fluid`?"}},
    {"same participant first and second",
     [](std::string s) { return replace(s, "second = \"fluid\"", "second = \"solid\""); },
     {"`coupling.second`", "must differ from `coupling.first`"}},
    {"convergence on a field nobody exchanges",
     [](std::string s) { return replace(s, "field = \"area\"\nkind", "field = \"areas\"\nkind"); },
     {"`coupling.convergence[1].field` = \"areas\"", "Did you mean `area`?"}},
    {"zero tolerance",
     [](std::string s) { return replace(s, "limit = 1e-5", "limit = 0.0"); },
     {"`coupling.convergence[0].limit`", "out of range"}},
    {"unknown acceleration",
     [](std::string s) { return replace(s, "kind = \"iqn-ils\"", "kind = \"iqn-iis\""); },
     {"`coupling.acceleration.kind` = \"iqn-iis\"", "Did you mean `iqn-ils`?"}},
    {"acceleration key of another kind",
     [](std::string s) { return replace(s, "initial_relaxation = 0.01\nmax_columns", "initial_relaxation = 0.01\nrelaxation = 0.5\nmax_columns"); },
     {"`coupling.acceleration.iqn-ils.relaxation`", "is a key of kind = `constant`"}},
    {"unknown IQN-IMVJ restart mode, in the table of a kind not in use",
     [](std::string s) { return replace(s, "restart = \"svd\"", "restart = \"rs-svd\""); },
     {"`coupling.acceleration.iqn-imvj.restart` = \"rs-svd\"",
      "Accepted values: `none`, `zero`, `svd`"}},
    {"IQN-IMVJ chunk out of range",
     [](std::string s) { return replace(s, "restart = \"svd\"", "restart = \"svd\"\nchunk = 0"); },
     {"`coupling.acceleration.iqn-imvj.chunk` = 0", "[1, 10000]"}},
    {"relaxation out of range",
     [](std::string s) { return replace(s, "relaxation = 0.02", "relaxation = 2.5"); },
     {"`coupling.acceleration.constant.relaxation` = 2.5", "out of range"}},
    {"no exchanges",
     [](std::string s) {
       s = replace(s, "[[coupling.exchange]]\nfield = \"pressure\"", "[coupling.x1]\nfield = \"pressure\"");
       return replace(s, "[[coupling.exchange]]\nfield = \"area\"", "[coupling.x2]\nfield = \"area\"");
     },
     {"unknown key", "`coupling.x1`"}},
    {"three participants",
     [](std::string s) { return replace(s, "[participants.solid]", "[participants.extra]\nprogram = \"x\"\nmesh = \"m\"\n[participants.solid]"); },
     {"exactly two participants", "`extra`"}},
    {"participant without program",
     [](std::string s) { return replace(s, "program = \"partita-tube-solid\"\n", ""); },
     {"missing key `participants.solid.program`"}},
    {"bad TOML", [](std::string s) { return replace(s, "cells = 100", "cells = = 100"); },
     {"case.toml:", "not valid TOML"}},
    // Names become file names (<run>/<participant>.log, <output>/<run.name>-<time>/): a name
    // that could leave its folder is refused with the key and the rule.
    {"participant name with a path",
     [](std::string s) {
       s = replace(s, "[participants.fluid]", "[participants.\"../x/fluid\"]");
       return replace(s, "[participants.fluid.settings]", "[participants.\"../x/fluid\".settings]");
     },
     {"participant `../x/fluid` (a key of [participants]) starts with `.`",
      "A-Z a-z 0-9 _ -"}},
    {"participant name with a control character",
     [](std::string s) {
       s = replace(s, "[participants.fluid]", "[participants.\"fl\\u001b[2Juid\"]");
       return replace(s, "[participants.fluid.settings]", "[participants.\"fl\\u001b[2Juid\".settings]");
     },
     {"participant `fl\\x1b[2Juid`", "contains `\\x1b`"}},
    {"run name escaping runs/",
     [](std::string s) { return replace(s, "name = \"elastic_tube_1d\"", "name = \"../../escaped\""); },
     {"`run.name` = \"../../escaped\"", "starts with `.`", "A-Z a-z 0-9 _ -"}},
    {"run name with a slash",
     [](std::string s) { return replace(s, "name = \"elastic_tube_1d\"", "name = \"a/b\""); },
     {"`run.name` = \"a/b\"", "contains `/`"}},
    {"run name too long",
     [](std::string s) {
       return replace(s, "name = \"elastic_tube_1d\"", "name = \"" + std::string(65, 'n') + "\"");
     },
     {"`run.name`", "has 65 characters (at most 64)"}},
    {"mesh name with a path",
     [](std::string s) { return replace(s, "mesh = \"tube\"", "mesh = \"../tube\""); },
     {"`participants.fluid.mesh` = \"../tube\"", "starts with `.`"}},
    {"field name with a space",
     [](std::string s) { return replace(s, "field = \"pressure\"", "field = \"pres sure\""); },
     {"`coupling.exchange[0].field` = \"pres sure\"", "contains ` `"}},
    // 1e12 windows of 1e-12 s: refused with the count, the limit and the key that raises it.
    {"window_size giving 1e12 windows",
     [](std::string s) { return replace(s, "window_size = 0.01", "window_size = 1e-12"); },
     {"`run.end_time` = 1: gives 1e+12 windows of window_size = 1e-12 s", "at most 1e+08",
      "`run.max_windows`"}},
    {"max_windows below the case's windows",
     [](std::string s) { return replace(s, "end_time = 1.0", "end_time = 1.0\nmax_windows = 50"); },
     {"gives 100 windows", "at most 50 (`run.max_windows`"}},
};

}  // namespace

TEST(CaseErrors, EveryMalformedCaseNamesFileKeyAndFix) {
  const std::string base = tube_case();
  ASSERT_NO_THROW(parse_case(Config::parse(base, "case.toml")));
  for (const auto& row : kRows) {
    const std::string text = row.mutate(base);
    try {
      parse_case(Config::parse(text, "case.toml"));
      ADD_FAILURE() << row.what << ": accepted";
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("case.toml"), std::string::npos) << row.what << ": " << msg;
      for (const char* piece : row.expected) {
        EXPECT_NE(msg.find(piece), std::string::npos)
            << row.what << ": expected `" << piece << "` in: " << msg;
      }
    }
  }
}

// The limit is a default, not a wall: run.max_windows lets a long run through.
TEST(CaseErrors, MaxWindowsRaisesTheWindowLimit) {
  std::string text = replace(tube_case(), "window_size = 0.01", "window_size = 1e-9");
  EXPECT_THROW(parse_case(Config::parse(text, "case.toml")), ConfigError);
  text = replace(text, "end_time = 1.0", "end_time = 1.0\nmax_windows = 1e9");
  EXPECT_EQ(parse_case(Config::parse(text, "case.toml")).windows, 1000000000u);
}

// A case folder whose name is not a valid run name needs run.name (the default).
TEST(CaseErrors, CaseFolderNameAsDefaultRunNameIsChecked) {
  const std::string text = replace(tube_case(), "name = \"elastic_tube_1d\"\n", "");
  EXPECT_EQ(parse_case(Config::parse(text, "/cases/tube_2/case.toml")).name, "tube_2");
  try {
    parse_case(Config::parse(text, "/cases/my tube/case.toml"));
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("the case folder's name `my tube`, its default, contains "
                                         "` `: give `run.name`"),
              std::string::npos)
        << e.what();
  }
}

TEST(CaseErrors, TransportValuesAreChecked) {
  const std::string text = tube_case() + "\n[transport]\nkind = \"tpc\"\n";
  try {
    parse_case(Config::parse(text, "case.toml"));
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("Did you mean `tcp`?"), std::string::npos) << e.what();
  }
  try {
    parse_case(Config::parse(tube_case() + "\n[transport]\nport = 70000\n", "case.toml"));
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("`transport.port` = 70000"), std::string::npos) << e.what();
  }
}

// `--set coupling.scheme=serial-explicit` on the tube case: accepted; each key only implicit
// schemes use is reported unused in one note naming it and why, and the run makes one pass per
// window. The other way, an explicit case's stability_probe and explicit_divergence under an
// implicit scheme are reported the same way.
TEST(CaseErrors, SwitchingSchemeFamilyReportsTheOtherFamilysKeysUnused) {
  struct Row {
    const char* scheme;
    std::string extra;  // added to [coupling]
    std::vector<std::string> notes;
  };
  const std::vector<Row> rows{
      {"serial-explicit", "", {"`coupling.max_iterations`", "`coupling.on_max_iterations`", "`coupling.acceleration`"}},
      {"parallel-explicit", "min_iterations = 2\ndivergence_limit = 1e4\n",
       {"`coupling.max_iterations`", "`coupling.min_iterations`", "`coupling.on_max_iterations`",
        "`coupling.divergence_limit`", "`coupling.acceleration`"}},
      {"serial-implicit", "stability_probe = 3\nexplicit_divergence = \"warn\"\n",
       {"`coupling.explicit_divergence`", "`coupling.stability_probe`"}},
  };
  for (const auto& row : rows) {
    SCOPED_TRACE(row.scheme);
    const std::string text = replace(tube_case(), "scheme = \"serial-implicit\"",
                                     "scheme = \"" + std::string(row.scheme) + "\"\n" + row.extra);
    const CaseSpec spec = parse_case(Config::parse(text, "case.toml"));
    ASSERT_EQ(spec.notes.size(), row.notes.size()) << ::testing::PrintToString(spec.notes);
    for (std::size_t i = 0; i < row.notes.size(); ++i) {
      EXPECT_NE(spec.notes[i].find(row.notes[i] + " "), std::string::npos) << spec.notes[i];
      EXPECT_NE(spec.notes[i].find("is not used: " + std::string(row.scheme)), std::string::npos)
          << spec.notes[i];
    }
    const bool implicit = std::string(row.scheme).find("implicit") != std::string::npos;
    EXPECT_EQ(spec.max_iterations, implicit ? 100 : 1);
    EXPECT_EQ(spec.stability_probe, implicit ? 0 : 3);
  }
}
