// Inputs a careless or hostile user can point a program at: the file checks before parsing
// (input_file.hpp), the name rule for anything that becomes a file name (names.hpp), and the
// escaping of text from outside before it reaches a terminal or a log (printable.hpp).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/common/input_file.hpp"
#include "partita/common/names.hpp"
#include "partita/common/printable.hpp"

using namespace partita;
namespace fs = std::filesystem;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

struct TempDir {
  fs::path dir;
  TempDir() {
    char tmpl[] = "/tmp/partita-limits-XXXXXX";
    dir = ::mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(dir); }
};

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

}  // namespace

TEST(InputFile, FifoDeviceAndFolderAreRefusedWithoutReading) {
  TempDir t;
  const fs::path fifo = t.dir / "case.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Without O_NONBLOCK this open would wait for a writer forever (the test would time out).
  std::string msg = error_of([&] { Config::load(fifo); });
  EXPECT_NE(msg.find("a FIFO (named pipe), not a case file"), std::string::npos) << msg;
  msg = error_of([&] { Config::load("/dev/zero"); });
  EXPECT_NE(msg.find("/dev/zero is a character device"), std::string::npos) << msg;
  msg = error_of([&] { Config::load("/dev/urandom"); });
  EXPECT_NE(msg.find("character device"), std::string::npos) << msg;
  msg = error_of([&] { read_input_file(t.dir, "settings file"); });
  EXPECT_NE(msg.find("is a folder, not a settings file"), std::string::npos) << msg;
}

// A participant's settings (PARTITA_SETTINGS) go through the same checks: partita-solid and
// partita-fluid2d read them with Config::load_settings.
TEST(InputFile, SettingsFilesAreCheckedTheSameWay) {
  ::setenv("PARTITA_SETTINGS", "/dev/zero", 1);
  const std::string msg = error_of([] { Config::load_settings(); });
  ::unsetenv("PARTITA_SETTINGS");
  EXPECT_NE(msg.find("/dev/zero is a character device, not a settings file"), std::string::npos)
      << msg;
}

TEST(InputFile, LargerThanOneMiBIsRefusedWithItsSize) {
  TempDir t;
  const fs::path big = t.dir / "case.toml";
  std::ofstream(big) << "# " << std::string(kMaxInputFileBytes, 'x') << "\n";
  const std::string msg = error_of([&] { Config::load(big); });
  EXPECT_NE(msg.find(std::to_string(kMaxInputFileBytes + 3) + " bytes; at most 1048576"),
            std::string::npos)
      << msg;
  // Exactly at the limit is read.
  std::ofstream(big, std::ios::trunc) << "# " << std::string(kMaxInputFileBytes - 3, 'x') << "\n";
  EXPECT_EQ(fs::file_size(big), kMaxInputFileBytes);
  EXPECT_NO_THROW(Config::load(big));
}

TEST(InputFile, DeepDottedHeaderIsRefusedBeforeTheParserRecurses) {
  // 200,000 levels (400 kB, under the size limit): toml++ overflowed its stack on this.
  TempDir t;
  const fs::path file = t.dir / "case.toml";
  std::ofstream(file) << "[a" << repeat(".a", 199999) << "]\nx = 1\n";
  const std::string msg = error_of([&] { Config::load(file); });
  EXPECT_NE(msg.find("nested 200001 levels deep"), std::string::npos) << msg;  // + `x`
  EXPECT_NE(msg.find("at most 64"), std::string::npos) << msg;
}

TEST(InputFile, DepthCountsHeadersKeysInlineTablesAndArraysButNotStrings) {
  EXPECT_EQ(toml_depth(""), 0);
  EXPECT_EQ(toml_depth("[run]\nname = \"x\"\n"), 2);
  EXPECT_EQ(toml_depth("[a.b.c]\nd.e = 1\n"), 5);
  EXPECT_EQ(toml_depth("[[coupling.exchange]]\nfield = \"p\"\n"), 4);
  EXPECT_EQ(toml_depth("a = [[1, 2], [3]]\n"), 3);
  EXPECT_EQ(toml_depth("a = { b = { c = 1 }, d.e.f = 2 }\n"), 4);
  EXPECT_EQ(toml_depth("a = \"[[[[{{{{.....\"\nb = '''\n[[[[[[\n'''\n"), 1);
  EXPECT_EQ(toml_depth("\"a.b.c\" = 1 # [[[[.\n"), 1);
  // Each kind of nesting over the limit is refused by Config::parse.
  const std::vector<std::string> deep{
      "x = " + repeat("[", 100) + repeat("]", 100) + "\n",
      "x = " + repeat("{a = ", 100) + "1" + repeat("}", 100) + "\n",
      "a" + repeat(".a", 99) + " = 1\n",
      "[[a" + repeat(".a", 99) + "]]\n",
  };
  for (const auto& text : deep) {
    const std::string msg = error_of([&] { Config::parse(text, "deep.toml"); });
    EXPECT_NE(msg.find("deep.toml: tables or arrays nested"), std::string::npos) << msg;
  }
  // At the limit a file still parses.
  EXPECT_NO_THROW(Config::parse("x = " + repeat("[", 63) + repeat("]", 63) + "\n", "ok.toml"));
}

TEST(Names, TheRuleAndWhatBreaksIt) {
  EXPECT_EQ(name_problem("fluid"), "");
  EXPECT_EQ(name_problem("Solid_2-b"), "");
  EXPECT_EQ(name_problem("7up"), "");
  EXPECT_EQ(name_problem(std::string(64, 'a')), "");
  EXPECT_EQ(name_problem(std::string(65, 'a')), "has 65 characters (at most 64)");
  EXPECT_EQ(name_problem(""), "is empty");
  EXPECT_EQ(name_problem("../x/fluid"), "starts with `.`");
  EXPECT_EQ(name_problem("a/b"), "contains `/`");
  EXPECT_EQ(name_problem("-rf"), "starts with `-`");
  EXPECT_EQ(name_problem("a b"), "contains ` `");
  EXPECT_EQ(name_problem("a\x1b[2J"), "contains `\\x1b`");
  EXPECT_EQ(name_problem("flüid"), "contains `\\xc3`");
}

TEST(Names, FileNamesMayHaveDotsButNoFolders) {
  EXPECT_EQ(file_name_problem("points.csv"), "");
  EXPECT_EQ(file_name_problem("../points.csv"), "starts with `.`");
  EXPECT_EQ(file_name_problem("a/../../b"), "contains `/`");
  EXPECT_EQ(file_name_problem(".hidden"), "starts with `.`");
  EXPECT_EQ(name_problem("points.csv"), "contains `.`");
  const auto c = Config::parse("points_csv = \"../../x.csv\"\n", "s.toml");
  EXPECT_NE(error_of([&] { c.file_name("points_csv", "p.csv"); })
                .find("`points_csv` = \"../../x.csv\": starts with `.`: a file name here"),
            std::string::npos);
}

TEST(Names, ConfigNameNamesTheKeyAndTheRule) {
  const auto c = Config::parse("[run]\nname = \"../../escaped\"\n", "case.toml");
  const std::string msg = error_of([&] { c.table("run").name("name"); });
  EXPECT_NE(msg.find("case.toml:2: `run.name` = \"../../escaped\": starts with `.`"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("A-Z a-z 0-9 _ -"), std::string::npos) << msg;
  EXPECT_EQ(c.table("run").name("other", "fallback"), "fallback");
}

TEST(Printable, AnsiSequencesAndControlCodesBecomeVisibleEscapes) {
  // Clear screen, a window title (OSC ... BEL), a colour, a fake progress line.
  const std::string hostile =
      "\x1b[2J\x1b]0;owned\x07\x1b[31mred\r[window 9/9] done\nfsi: completed\x7f";
  const std::string out = printable(hostile);
  EXPECT_EQ(out,
            "\\x1b[2J\\x1b]0;owned\\x07\\x1b[31mred\\r[window 9/9] done\\nfsi: completed\\x7f");
  for (unsigned char c : out) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << int(c);
  // C1 controls: CSI as UTF-8 (U+009B) and as a raw byte; other UTF-8 passes.
  EXPECT_EQ(printable("\xc2\x9b" "2J"), "\\xc2\\x9b2J");
  EXPECT_EQ(printable("\x9b" "2J"), "\\x9b2J");
  EXPECT_EQ(printable("Lamé λ"), "Lamé λ");
  EXPECT_EQ(printable("tab\there \\ back"), "tab\\there \\ back");
  EXPECT_EQ(printable(printable(hostile)), out);  // the hub escapes, then fsi: no change
  EXPECT_EQ(printable("x", Quote::backticks), "`x`");
}

TEST(Printable, ConfigErrorsEscapeValuesFromTheFile) {
  const auto c = Config::parse("kind = \"\\u001b[2Jaitken\"\n", "case.toml");
  const std::string msg = error_of([&] { c.choice("kind", {"aitken"}); });
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
  EXPECT_NE(msg.find("\\x1b[2Jaitken"), std::string::npos) << msg;
}
