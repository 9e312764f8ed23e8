// `fsi run CASE --from CHECKPOINT`, end to end as a user runs it, on the elastic tube: a new run
// from another run's checkpoint, with changed coupling settings (docs/restart.md, "Branching a
// run from a checkpoint").
//
// - With only end_time changed the branch is the uninterrupted run: its interface.h5,
//   coupling.csv (but the wall-time column) and iterations.csv rows equal, with ==, the rows of
//   windows 20 and later of a run from rest to the same end_time. No tolerance: the branch
//   restores the very doubles (participants' blobs, coupler values, predictor, IQN-ILS columns),
//   so any difference is a bug. This is what shows the acceleration's memory is restored.
// - With another acceleration kind, a convergence limit or the scheme changed, the branch runs,
//   its log says the acceleration (and, for the scheme, the predictor) starts fresh, and window
//   20 takes another number of iterations than in the source run.
// - Refusals (exit 2, the difference named): a participant's setting, window_size, an end_time
//   not after the checkpoint, other exchanged fields, a damaged checkpoint, one without
//   state_hash (format 2, before branching existed). Each leaves the source run folder exactly as
//   it was (names, sizes, mtimes, contents) and makes no new run folder.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <thread>

#include "coupler/output/checkpoint.hpp"
#include "partita/interfaces/run_folder.hpp"
#include "restart/restart_support.hpp"

using namespace partita::testing;

namespace {

const fs::path kCase = source("cases/elastic_tube_1d");

// One tube run: `sets` on the case (IQN-ILS, the case's own acceleration), into `dir`.
Shell run_case(const fs::path& dir, const std::vector<std::string>& sets,
               const fs::path& from = {}) {
  std::string cmd = "'" + binary("fsi").string() + "' run '" + kCase.string() +
                    "' --quiet --run-dir '" + dir.string() + "'";
  if (!from.empty()) cmd += " --from '" + from.string() + "'";
  for (const auto& s : sets) cmd += " --set '" + s + "'";
  return shell(cmd, dir.parent_path() / (dir.filename().string() + ".out"));
}

// A finished source run to end_time (s), checkpoints every 10 windows.
fs::path source_run(const fs::path& base, double end_time) {
  const fs::path dir = base / "source";
  const Shell r =
      run_case(dir, {"run.end_time=" + std::to_string(end_time), "run.checkpoint_interval=10"});
  EXPECT_EQ(r.code, 0) << r.output;
  return dir;
}

// The CSV rows (header excluded) whose first column, the window, is at least `from`.
std::vector<std::string> rows_from(const fs::path& csv, long from, bool drop_last_column) {
  std::vector<std::string> out;
  const auto all = lines(csv, drop_last_column);
  for (std::size_t i = 1; i < all.size(); ++i)
    if (std::stol(all[i]) >= from) out.push_back(all[i]);
  return out;
}

// coupling.csv of window w: {iterations, columns}.
std::pair<int, int> iterations_and_columns(const fs::path& run_dir, long w) {
  for (const auto& row : rows_from(run_dir / "coupling.csv", w, false)) {
    std::vector<std::string> c;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    if (std::stol(c[0]) == w) return {std::stoi(c[2]), std::stoi(c[7])};  // see the header
  }
  ADD_FAILURE() << "no row of window " << w << " in " << (run_dir / "coupling.csv").string();
  return {-1, -1};
}

void expect_in(const std::string& text, const std::vector<std::string>& says) {
  for (const auto& s : says)
    EXPECT_NE(text.find(s), std::string::npos) << "missing `" << s << "` in:\n" << text;
}

// `fsi run CASE --from ... --set ...` refused: exit 2, the messages, the source folder as it
// was, no new run folder.
void expect_branch_refused(const fs::path& source, const fs::path& from,
                           const std::vector<std::string>& sets,
                           const std::vector<std::string>& says) {
  const std::string before = folder_state(source);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a rewrite would move mtimes
  const fs::path dir = source.parent_path() / "branch";
  const Shell r = run_case(dir, sets, from);
  std::cout << "[ refused ] " << r.output;
  EXPECT_EQ(r.code, 2) << r.output;
  expect_in(r.output, says);
  expect_in(r.output, {"no run folder was made, and the checkpoint's run folder was not changed"});
  EXPECT_FALSE(fs::exists(dir)) << "a refused branch made its run folder";
  EXPECT_EQ(folder_state(source), before) << "a refused branch changed the source run folder";
}

std::string summary_text(const fs::path& run_dir) { return slurp(run_dir / "summary.json"); }

}  // namespace

// Source to window 40 with checkpoints every 10; branched from w20 with end_time 0.6: the rows of
// an uninterrupted run to 0.6, bit for bit. Then the branched run is restarted from its own
// newest checkpoint (w50, which it wrote): a restart of a branched run keeps its outputs, which
// begin at window 20, and still ends with the same rows.
TEST(Branch, OnlyEndTimeChangedContinuesBitForBit) {
  const fs::path base = fresh_dir("branch-same");
  const fs::path src = source_run(base, 0.4);
  const std::vector<std::string> sets{"run.end_time=0.6", "run.checkpoint_interval=10"};
  const fs::path whole = base / "whole";
  ASSERT_EQ(run_case(whole, sets).code, 0);

  const std::string before = folder_state(src);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const fs::path w20 = src / "checkpoints" / "w20.h5";
  const fs::path branch = base / "branch";
  const Shell r = run_case(branch, sets, w20);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(folder_state(src), before) << "the branch wrote into the source run folder";
  expect_in(r.output, {"branch: starting from " + w20.string() + " (start of window 20, t = 0.2 s)",
                       "branch: acceleration state (iqn-ils) restored",
                       "branch: predictor history restored"});

  auto expect_rows_of_whole = [&] {
    for (const std::string ds : {"/time", "/fields/pressure", "/fields/area"}) {
      const Eigen::MatrixXd x = dataset(whole, ds), y = dataset(branch, ds);
      ASSERT_EQ(x.rows(), 60) << ds;
      ASSERT_EQ(y.rows(), 40) << ds << ": interface.h5 of the branch holds windows 20 to 59 only";
      const Eigen::MatrixXd tail = x.bottomRows(40);
      EXPECT_TRUE(tail == y) << ds << ": max |difference| " << (tail - y).cwiseAbs().maxCoeff();
    }
    const auto cb = lines(branch / "coupling.csv", true);
    ASSERT_EQ(cb.size(), 41u);
    EXPECT_EQ(std::stol(cb[1]), 20) << "coupling.csv of the branch must begin at window 20";
    EXPECT_EQ(std::vector<std::string>(cb.begin() + 1, cb.end()),
              rows_from(whole / "coupling.csv", 20, true));
    EXPECT_EQ(rows_from(branch / "iterations.csv", 0, false),
              rows_from(whole / "iterations.csv", 20, false));
  };
  expect_rows_of_whole();
  const std::string s = summary_text(branch);
  const nlohmann::json summary = nlohmann::json::parse(s, nullptr, false);
  ASSERT_TRUE(summary.is_object()) << s;
  const nlohmann::json& from = summary["branched_from"];
  EXPECT_EQ(from.value("checkpoint", ""), w20.string()) << s;
  EXPECT_EQ(from.value("window", -1), 20) << s;
  EXPECT_EQ(from.value("time", -1.0), 0.2) << s;
  EXPECT_EQ(summary.value("restarted_from_window", -1), 0) << s;
  {
    H5::H5File f(w20.string(), H5F_ACC_RDONLY);
    std::string hash;
    H5::Attribute a = f.openGroup("/").openAttribute("case_hash");
    a.read(a.getStrType(), hash);
    EXPECT_EQ(from.value("case_hash", ""), hash) << s;
  }
  EXPECT_EQ(summary_number(branch, "windows"), 40) << "the branch counts its own windows";

  ASSERT_EQ(newest_checkpoint(branch), 50);
  const Shell again =
      shell("'" + binary("fsi").string() + "' run --restart '" + branch.string() + "' --quiet",
            base / "restart.out");
  ASSERT_EQ(again.code, 0) << again.output;
  expect_in(again.output, {"restart: continuing from " + (branch / "checkpoints/w50.h5").string()});
  expect_rows_of_whole();
  const std::string after = summary_text(branch);
  const nlohmann::json restarted = nlohmann::json::parse(after, nullptr, false);
  ASSERT_TRUE(restarted.is_object()) << after;
  EXPECT_EQ(restarted["branched_from"].value("window", -1), 20) << after;
  EXPECT_EQ(restarted["branched_from"].value("time", -1.0), 0.2) << after;
  EXPECT_EQ(restarted.value("restarted_from_window", -1), 50) << after;
}

// Another acceleration kind: Aitken's omega starts from its initial_relaxation, so window 20
// takes far more iterations than with the source's IQN-ILS memory (measured: 28 against 5).
TEST(Branch, OtherAccelerationStartsFresh) {
  const fs::path base = fresh_dir("branch-aitken");
  const fs::path src = source_run(base, 0.3);
  const fs::path branch = base / "branch";
  const Shell r = run_case(branch, {"run.end_time=0.3", "coupling.acceleration.kind=aitken"},
                           src / "checkpoints" / "w20.h5");
  ASSERT_EQ(r.code, 0) << r.output;
  expect_in(slurp(branch / "coupler.log"),
            {"branch: acceleration starts fresh (aitken; the checkpoint's run used iqn-ils): its "
             "settings differ in `coupling.acceleration.kind` ('iqn-ils' there, 'aitken' here)",
             "branch: predictor history restored"});
  const auto [it_src, col_src] = iterations_and_columns(src, 20);
  const auto [it_branch, col_branch] = iterations_and_columns(branch, 20);
  std::cout << "[ branch ] window 20: iqn-ils (source) " << it_src << " iterations, aitken "
            << it_branch << std::endl;
  EXPECT_NE(it_branch, it_src);
  EXPECT_EQ(summary_number(branch, "windows"), 10);
}

// A tighter convergence limit on both measures with the same IQN-ILS: its memory starts fresh,
// so window 20's columns are those of its own iterations only (fewer than its iterations; the
// source's window 20 used columns of 8 earlier windows: more than its iterations).
TEST(Branch, OtherConvergenceLimitStartsFresh) {
  const fs::path base = fresh_dir("branch-limit");
  const fs::path src = source_run(base, 0.3);
  const fs::path branch = base / "branch";
  const Shell r = run_case(branch,
                           {"run.end_time=0.3", "coupling.convergence.0.limit=1e-7",
                            "coupling.convergence.1.limit=1e-7"},
                           src / "checkpoints" / "w20.h5");
  ASSERT_EQ(r.code, 0) << r.output;
  expect_in(slurp(branch / "coupler.log"),
            {"branch: acceleration starts fresh (iqn-ils; the checkpoint's run used iqn-ils): its "
             "settings differ in `coupling.convergence.0.limit` (1e-05 there, 1e-07 here), "
             "`coupling.convergence.1.limit` (1e-05 there, 1e-07 here)",
             "branch: predictor history restored"});
  const auto [it_src, col_src] = iterations_and_columns(src, 20);
  const auto [it_branch, col_branch] = iterations_and_columns(branch, 20);
  std::cout << "[ branch ] window 20: limit 1e-5 (source) " << it_src << " iterations, " << col_src
            << " columns; 1e-7 (fresh) " << it_branch << " iterations, " << col_branch << " columns"
            << std::endl;
  EXPECT_NE(it_branch, it_src);
  EXPECT_GT(col_src, it_src) << "the source's window 20 should reuse earlier windows' columns";
  EXPECT_LT(col_branch, it_branch) << "a fresh IQN-ILS has only this window's columns";
}

// Parallel instead of serial: the iterated vector holds both fields, so the predictor and the
// acceleration start fresh from the checkpoint's values (branch_state's layout), and it runs.
// The source is given as its run folder: its newest checkpoint, w30, is taken.
TEST(Branch, OtherSchemeStartsThePredictorFreshFromTheNewestCheckpoint) {
  const fs::path base = fresh_dir("branch-parallel");
  const fs::path src = source_run(base, 0.4);
  const fs::path branch = base / "branch";
  const Shell r = run_case(branch, {"run.end_time=0.4", "coupling.scheme=parallel-implicit"}, src);
  ASSERT_EQ(r.code, 0) << r.output;
  expect_in(slurp(branch / "coupler.log"),
            {"branch: starting from " + (src / "checkpoints" / "w30.h5").string(),
             "branch: acceleration starts fresh",
             "branch: predictor starts fresh from the checkpoint's values: the iterated vector "
             "differs in `coupling.scheme` ('serial-implicit' there, 'parallel-implicit' here)"});
  EXPECT_EQ(rows(branch / "coupling.csv"), 10);
  EXPECT_EQ(dataset(branch, "/time").rows(), 10);
  EXPECT_EQ(std::stol(lines(branch / "coupling.csv", false)[1]), 30);
}

TEST(BranchRefused, ParticipantSettingChanged) {
  const fs::path base = fresh_dir("branch-refuse-participant");
  const fs::path src = source_run(base, 0.3);
  const fs::path w20 = src / "checkpoints" / "w20.h5";
  expect_branch_refused(src, w20,
                        {"run.end_time=0.5", "participants.solid.settings.young_modulus=20000.0"},
                        {"cannot branch from checkpoint " + w20.string(),
                         "`participants.solid.settings.young_modulus` (10000 there, 20000 here)",
                         "every [participants.*] table must be the same"});
}

TEST(BranchRefused, WindowSizeChanged) {
  const fs::path base = fresh_dir("branch-refuse-window");
  const fs::path src = source_run(base, 0.3);
  expect_branch_refused(
      src, src / "checkpoints" / "w20.h5", {"run.end_time=0.5", "run.window_size=0.005"},
      {"its run has run.window_size = 0.01 s", "has 0.005 s", "--set run.window_size=0.01"});
}

TEST(BranchRefused, EndTimeNotAfterTheCheckpoint) {
  const fs::path base = fresh_dir("branch-refuse-end");
  const fs::path src = source_run(base, 0.3);
  expect_branch_refused(src, src / "checkpoints" / "w20.h5", {"run.end_time=0.2"},
                        {"end_time = 0.2 s is not after the checkpoint's time, t = 0.2 s (window "
                         "20)",
                         "--set run.end_time=0.4"});
}

TEST(BranchRefused, OtherExchangedFields) {
  const fs::path base = fresh_dir("branch-refuse-exchange");
  const fs::path src = source_run(base, 0.3);
  expect_branch_refused(src, src / "checkpoints" / "w20.h5",
                        {"run.end_time=0.5", "coupling.exchange.0.components=2"},
                        {"its run exchanged `pressure` (fluid -> solid, 1 component)",
                         "exchanges `pressure` (fluid -> solid, 2 components)"});
}

// A byte of the solid's blob flipped: refused by the checksum, as a restart refuses it, naming
// the next older checkpoint to branch from instead.
TEST(BranchRefused, DamagedCheckpoint) {
  const fs::path base = fresh_dir("branch-refuse-damaged");
  const fs::path src = source_run(base, 0.3);
  const fs::path w20 = src / "checkpoints" / "w20.h5";
  {
    H5::H5File f(w20.string(), H5F_ACC_RDWR);
    H5::DataSet ds = f.openDataSet("/participants/solid");
    auto blob = read_blob(ds);
    ASSERT_GT(blob.size(), 100u);
    blob[blob.size() / 2] ^= 0x10;
    ds.write(blob.data(), H5::PredType::NATIVE_UINT8);
  }
  expect_branch_refused(src, w20, {"run.end_time=0.5"},
                        {w20.string() + " cannot be used", "the state of participant `solid`",
                         "does not match its checksum",
                         "To branch from the next older checkpoint, give --from " +
                             (src / "checkpoints" / "w10.h5").string()});
}

// A checkpoint as runs before branching wrote them (format 2: no state_hash, coupling_toml,
// participants_toml; the coupler's checksum of its datasets alone, recomputed here with the
// coupler's own function): refused for --from, saying to use a newer run's; a restart of its run
// still works.
TEST(BranchRefused, CheckpointWithoutStateHash) {
  const fs::path base = fresh_dir("branch-refuse-old");
  const fs::path src = source_run(base, 0.3);
  const fs::path w20 = src / "checkpoints" / "w20.h5";
  {
    partita::coupler::CheckpointHeader h;
    const auto cp = partita::coupler::read_checkpoint(w20, h);
    H5::H5File f(w20.string(), H5F_ACC_RDWR);
    H5::Group root = f.openGroup("/");
    for (const char* a : {"state_hash", "coupling_toml", "participants_toml", "scheme_fnv1a64"})
      root.removeAttr(a);
    const long long format = 2;
    root.openAttribute("format").write(H5::PredType::NATIVE_LLONG, &format);
    const std::string sum =
        partita::coupler::checksum_text(partita::coupler::scheme_checksum(cp.scheme));
    H5::StrType t(H5::PredType::C_S1, sum.size());
    root.createAttribute("scheme_fnv1a64", t, H5::DataSpace(H5S_SCALAR)).write(t, sum.c_str());
    // Format 2's blob checksums are of the blobs alone.
    H5::Group parts = f.openGroup("/participants");
    for (const auto& [name, blob] : cp.participants) {
      H5::DataSet ds = parts.openDataSet(name);
      ds.removeAttr("fnv1a64");
      const std::string own = partita::coupler::checksum_text(
          partita::coupler::fnv1a64(blob.data(), blob.size()));
      H5::StrType bt(H5::PredType::C_S1, own.size());
      ds.createAttribute("fnv1a64", bt, H5::DataSpace(H5S_SCALAR)).write(bt, own.c_str());
    }
  }
  fs::remove(src / "checkpoints" / "w10.h5");  // so that --restart below takes w20
  expect_branch_refused(
      src, w20, {"run.end_time=0.5"},
      {"no `state_hash`", "checkpoint format 2", "`fsi run --restart` of its run still works",
       "use a checkpoint of a newer run"});
  const Shell r =
      shell("'" + binary("fsi").string() + "' run --restart '" + src.string() + "' --quiet",
            base / "restart.out");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(summary_number(src, "restarted_from_window"), 20);
}

// The participants' own per-window CSVs (partita-fluid2d's forces.csv, partita-solid's
// points.csv) when a branch restarts them into a fresh run folder: nothing to keep, the header
// alone, then the rows from the branch's window on. In their own folder (a restart) the rows
// before the window are kept.
TEST(Branch, ParticipantWindowCsvInAFreshFolder) {
  const fs::path dir = fresh_dir("branch-csv");
  std::ofstream out;
  partita::open_window_csv(out, dir / "solid.points.csv", "window,time,ux", true, 20, 12);
  out << "20,0.21,1.5\n";
  out.close();
  EXPECT_EQ(slurp(dir / "solid.points.csv"), "window,time,ux\n20,0.21,1.5\n");
  std::ofstream again;
  partita::open_window_csv(again, dir / "solid.points.csv", "window,time,ux", true, 21, 12);
  again.close();
  EXPECT_EQ(slurp(dir / "solid.points.csv"), "window,time,ux\n20,0.21,1.5\n");
}
