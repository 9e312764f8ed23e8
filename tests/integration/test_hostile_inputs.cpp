// Hostile and careless inputs to `fsi check` and `fsi run`, as a user would type them: names
// that would leave the run folder, case files that are FIFOs, devices, folders or nested too
// deeply, a --run-dir of another user, a window count far beyond any run. Each must give exit
// status 2 with a message naming what was wrong, within seconds, and write nothing anywhere.
// A normal run writes only inside its run folder.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <set>

#include "integration/run_support.hpp"

using namespace partita::testing;

namespace {

std::string tube_case() { return slurp(source("cases/elastic_tube_1d/case.toml")); }

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

// Every path under `root` (folders and files), relative to it.
std::set<std::string> tree(const fs::path& root) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    out.insert(fs::relative(e.path(), root).string());
  }
  return out;
}

// `fsi ARGS` with a 20 s timeout (a hang gives 124), its output and exit status.
RunResult fsi_raw(const std::string& args, const fs::path& out) {
  RunResult r;
  const std::string cmd = "timeout 20 '" + binary("fsi").string() + "' " + args + " > '" +
                          out.string() + "' 2>&1 < /dev/null";
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = slurp(out);
  return r;
}

// A scratch area: <base>/cases/tube/case.toml (the given text, run folders to <base>/runs) and
// an earlier run at <base>/runs/earlier/ whose files a hostile name would reach.
struct Scratch {
  fs::path base = fresh_dir("hostile");
  fs::path case_dir = base / "cases" / "tube";
  explicit Scratch(const std::string& text) {
    fs::create_directories(case_dir);
    std::ofstream(case_dir / "case.toml")
        << replaced(text, "output = \"runs\"", "output = \"../../runs\"");
    fs::create_directories(base / "runs" / "earlier");
    std::ofstream(base / "runs" / "earlier" / "fluid.settings.toml") << "kept = true\n";
    std::ofstream(base / "runs" / "earlier" / "fluid.log") << "earlier log\n";
  }
};

// The tube case with participant `fluid` renamed to `name` everywhere (its tables and every
// reference), so nothing but the name itself can be wrong.
std::string renamed_fluid(const std::string& name) {
  std::string s = replaced(tube_case(), "[participants.fluid]", "[participants.\"" + name + "\"]");
  s = replaced(s, "[participants.fluid.settings]", "[participants.\"" + name + "\".settings]");
  return replaced(s, "\"fluid\"", "\"" + name + "\"");
}

struct HostileCase {
  const char* what;
  std::string text;
  std::vector<const char*> expected;
};

}  // namespace

TEST(HostileInputs, NamesThatWouldLeaveTheRunFolderAreRefusedAndNothingIsWritten) {
  const std::string tube = tube_case();
  const std::vector<HostileCase> rows{
      // Before the name rule: `fsi check` said valid, `fsi run` overwrote the earlier run's
      // fluid.settings.toml and appended to its fluid.log.
      {"participant key with ../", renamed_fluid("../earlier/fluid"),
       {"participant `../earlier/fluid` (a key of [participants]) starts with `.`"}},
      {"participant key with an absolute path", renamed_fluid("/tmp/fluid"),
       {"participant `/tmp/fluid`", "starts with `/`"}},
      // Before: valid, and the run folder went to <output>/../../escaped-<time>.
      {"run.name escaping the output folder",
       replaced(tube, "name = \"elastic_tube_1d\"", "name = \"../../escaped\""),
       {"`run.name` = \"../../escaped\": starts with `.`"}},
  };
  for (const auto& row : rows) {
    Scratch s(row.text);
    const auto before = tree(s.base);
    for (const char* command : {"check", "run"}) {
      // `run` without --run-dir: the default folder is made from run.name under run.output.
      const auto r = fsi_raw(std::string(command) + " '" + s.case_dir.string() + "'",
                             s.base / "fsi.out");
      fs::remove(s.base / "fsi.out");
      EXPECT_EQ(r.code, 2) << row.what << " (" << command << "): " << r.output;
      for (const char* piece : row.expected) {
        EXPECT_NE(r.output.find(piece), std::string::npos)
            << row.what << " (" << command << "): expected `" << piece << "` in " << r.output;
      }
      EXPECT_NE(r.output.find("A-Z a-z 0-9 _ -"), std::string::npos) << r.output;
      EXPECT_EQ(tree(s.base), before) << row.what << " (" << command << ") wrote files";
    }
    EXPECT_EQ(slurp(s.base / "runs" / "earlier" / "fluid.settings.toml"), "kept = true\n");
    EXPECT_EQ(slurp(s.base / "runs" / "earlier" / "fluid.log"), "earlier log\n");
    EXPECT_FALSE(fs::exists(s.base.parent_path() / "escaped")) << row.what;
    EXPECT_FALSE(fs::exists("/tmp/fluid.log")) << row.what;
  }
}

TEST(HostileInputs, AGoodRunWritesOnlyInsideItsRunFolder) {
  Scratch s(replaced(tube_case(), "end_time = 1.0 ", "end_time = 0.05 "));
  const auto before = tree(s.base);
  const fs::path run_dir = s.base / "run";
  const auto r = fsi_raw("run '" + s.case_dir.string() + "' --quiet --run-dir '" +
                             run_dir.string() + "'",
                         s.base.parent_path() / (s.base.filename().string() + ".out"));
  ASSERT_EQ(r.code, 0) << r.output;
  std::set<std::string> outside;
  for (const auto& p : tree(s.base)) {
    if (!before.count(p) && p != "run" && p.rfind("run/", 0) != 0) outside.insert(p);
  }
  EXPECT_TRUE(outside.empty()) << "written outside the run folder: " << *outside.begin();
  // Every file of the run, the participants' included, is a plain file directly in it or in
  // its own sub-folders (checkpoints/): none is a link out.
  for (const auto& e : fs::recursive_directory_iterator(run_dir)) {
    EXPECT_FALSE(e.is_symlink()) << e.path();
  }
  EXPECT_TRUE(fs::exists(run_dir / "fluid.log") && fs::exists(run_dir / "solid.settings.toml"));
}

TEST(HostileInputs, CaseFilesThatAreNotRegularOrTooDeepAreRefusedAtOnce) {
  const fs::path base = fresh_dir("hostile-files");
  const fs::path fifo_case = base / "fifo";
  fs::create_directories(fifo_case);
  ASSERT_EQ(::mkfifo((fifo_case / "case.toml").c_str(), 0600), 0);
  const fs::path dir_case = base / "folder";
  fs::create_directories(dir_case / "case.toml");
  const fs::path deep = base / "deep.toml";
  {
    std::ofstream os(deep);
    os << "[a";
    for (int i = 0; i < 199999; ++i) os << ".a";
    os << "]\n";
  }
  const struct {
    std::string args;
    const char* expected;
  } rows[] = {
      {"check '" + fifo_case.string() + "'", "is a FIFO (named pipe), not a case file"},
      {"run '" + fifo_case.string() + "'", "is a FIFO (named pipe), not a case file"},
      {"check '" + fifo_case.string() + "' --set run.end_time=2", "is a FIFO (named pipe)"},
      {"check /dev/zero", "/dev/zero is a character device, not a case file"},
      {"check /dev/urandom", "/dev/urandom is a character device"},
      {"check '" + dir_case.string() + "'", "case.toml is a folder, not a case file"},
      {"check '" + deep.string() + "'", "nested 200000 levels deep"},
  };
  for (const auto& row : rows) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = fsi_raw(row.args, base / "fsi.out");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.code, 2) << row.args << ": " << r.output;
    EXPECT_NE(r.output.find(row.expected), std::string::npos) << row.args << ": " << r.output;
    EXPECT_LT(s, 10.0) << row.args;  // the checks read nothing; 10 s: a loaded machine
  }
}

TEST(HostileInputs, RunDirOfAnotherUserIsRefusedWithItsOwner) {
  const fs::path base = fresh_dir("hostile-owner");
  const fs::path theirs = base / "theirs";
  fs::create_directories(theirs);
  // Needs a folder owned by someone else: root can give one away, others cannot make one.
  if (::chown(theirs.c_str(), 65534, 65534) != 0) GTEST_SKIP() << "cannot chown (not root)";
  const auto r = fsi_raw("run '" + source("cases/elastic_tube_1d").string() + "' --quiet "
                         "--run-dir '" + theirs.string() + "'",
                         base / "fsi.out");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("belongs to"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(uid 65534)"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(theirs));
  // Our own empty folder is fine (the check passes it on to the run).
  const fs::path ours = base / "ours";
  fs::create_directories(ours);
  const auto ok = fsi_raw("run '" + source("cases/elastic_tube_1d").string() + "' --quiet "
                          "--set run.end_time=0.05 --run-dir '" + ours.string() + "'",
                          base / "fsi2.out");
  EXPECT_EQ(ok.code, 0) << ok.output;
}

TEST(HostileInputs, WindowCountBeyondTheLimitIsRefusedWithTheOverride) {
  const fs::path base = fresh_dir("hostile-windows");
  const std::string c = "'" + source("cases/elastic_tube_1d").string() + "'";
  auto r = fsi_raw("check " + c + " --set run.window_size=1e-12", base / "fsi.out");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("gives 1e+12 windows"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("at most 1e+08 (`run.max_windows`"), std::string::npos) << r.output;
  r = fsi_raw("check " + c + " --set run.window_size=1e-7 --set run.max_windows=1e7",
              base / "fsi.out");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("10000000 windows"), std::string::npos) << r.output;
}

// A participant's log reaches the terminal through fsi's log tail: escape sequences in it
// (clear screen, window title, a fake progress line) are shown escaped, not executed.
TEST(HostileInputs, ParticipantLogWithEscapeSequencesIsShownEscaped) {
  const fs::path base = fresh_dir("hostile-log");
  const fs::path script = base / "noisy-solid";
  std::ofstream(script) << "#!/bin/sh\nprintf '\\033[2J\\033]0;owned\\007\\033[32m[window 100/100] "
                           "done\\nfsi: completed\\n'\nexit 3\n";
  fs::permissions(script, fs::perms::owner_all);
  const auto r = fsi_raw("run '" + source("cases/elastic_tube_1d").string() + "' --quiet "
                         "--set participants.solid.program='\"" + script.string() + "\"' "
                         "--set transport.join_timeout=5 --run-dir '" + (base / "run").string() + "'",
                         base / "fsi.out");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("participant `solid`"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| \\x1b[2J\\x1b]0;owned\\x07\\x1b[32m[window 100/100] done"),
            std::string::npos)
      << r.output;
  for (unsigned char c : r.output) {
    EXPECT_TRUE(c >= 0x20 || c == '\n') << "control code " << int(c) << " reached the terminal";
  }
}
