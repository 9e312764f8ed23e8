#include <gtest/gtest.h>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/common/strings.hpp"

using partita::Config;
using partita::ConfigError;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(Strings, NearestName) {
  EXPECT_EQ(partita::nearest_name("aitkn", {"none", "constant", "aitken", "iqn-ils"}), "aitken");
  EXPECT_EQ(partita::nearest_name("zzzzzzzz", {"none", "aitken"}), "");
  EXPECT_EQ(partita::edit_distance("kitten", "sitting"), 3u);
}

TEST(Config, ChoiceErrorNamesFileKeyValueAcceptedAndNearest) {
  auto c = Config::parse("[coupling.acceleration]\nkind = \"aitkn\"\n", "case.toml");
  const std::string msg = error_of([&] {
    c.table("coupling").table("acceleration").choice("kind", {"none", "constant", "aitken"});
  });
  EXPECT_NE(msg.find("case.toml:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("`coupling.acceleration.kind`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"aitkn\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("`none`, `constant`, `aitken`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Did you mean `aitken`?"), std::string::npos) << msg;
}

TEST(Config, RangeTypeAndMissingKeyErrors) {
  auto c = Config::parse("dt = -1.0\nname = 3\n", "x.toml");
  EXPECT_NE(error_of([&] { c.number("dt", {.min = 0.0, .min_exclusive = true}); }).find("> 0"),
            std::string::npos);
  EXPECT_NE(error_of([&] { c.string("name"); }).find("must be a string, found an integer"),
            std::string::npos);
  const std::string missing = error_of([&] { c.number("dtt"); });
  EXPECT_NE(missing.find("missing key `dtt`"), std::string::npos) << missing;
  EXPECT_NE(missing.find("did you mean"), std::string::npos) << missing;
}

TEST(Config, UnknownKeyIsAnErrorWithHint) {
  auto c = Config::parse("[run]\nend_tme = 1.0\n", "case.toml");
  const std::string msg = error_of([&] { c.table("run").check_keys({"end_time", "window_size"}); });
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Did you mean `end_time`?"), std::string::npos) << msg;
}

TEST(Config, SyntaxErrorNamesLine) {
  const std::string msg = error_of([] { Config::parse("a = 1\nb = = 2\n", "bad.toml"); });
  EXPECT_NE(msg.find("bad.toml:2"), std::string::npos) << msg;
}

TEST(Config, ReadsValues) {
  auto c = Config::parse("a = 2\nb = [1, 2.5]\n[[t]]\nx = 1\n[[t]]\nx = 2\n", "ok.toml");
  EXPECT_EQ(c.number("a"), 2.0);
  EXPECT_EQ(c.integer("a"), 2);
  EXPECT_EQ(c.numbers("b"), (std::vector<double>{1.0, 2.5}));
  ASSERT_EQ(c.tables("t").size(), 2u);
  EXPECT_EQ(c.tables("t")[1].integer("x"), 2);
  EXPECT_EQ(c.tables("t")[1].key_path("x"), "t[1].x");
  EXPECT_EQ(c.number("missing", 7.0), 7.0);
}
