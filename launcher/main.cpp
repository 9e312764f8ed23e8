// fsi: run a coupled case with one command.
//   fsi run  CASE [--set KEY=VALUE]... [--run-dir DIR] [--quiet]
//   fsi run --restart RUN_DIR [--quiet]   (continue from the run's newest checkpoint)
//   fsi run CASE --from CHECKPOINT [--set KEY=VALUE]... [--run-dir DIR] [--quiet]
//       (a new run of CASE from another run's checkpoint, RUN_DIR/checkpoints/w<N>.h5, or
//       RUN_DIR for its newest; coupler/output/branch.hpp)
//   fsi check CASE [--set KEY=VALUE]...   (the case, and each participant's settings by its
//       program's --check: settings_check.hpp)
//   fsi sweep | chart | report ...   (tools/*.py, run with /usr/bin/python3; tools.hpp)
//   fsi --version
// CASE is a case folder (holding case.toml) or a case file. Exit status from the shared table
// (partita/common/exit_status.hpp): 0 success, 2 bad case, settings or command line (a
// participant's too), 3 the coupling failed numerically, 4 a participant or the coupler failed,
// 5 a file that cannot be written, 128 + N stopped by signal N (Ctrl-C 130).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "coupler/config/case_spec.hpp"
#include "coupler/output/branch.hpp"
#include "coupler/output/checkpoint.hpp"
#include "overrides.hpp"
#include "partita/common/error.hpp"
#include "partita/common/exit_status.hpp"
#include "partita/common/input_file.hpp"
#include "partita/common/printable.hpp"
#include "partita/common/version.hpp"
#include "run_folder.hpp"
#include "settings_check.hpp"
#include "supervisor.hpp"
#include "tools.hpp"

using namespace partita;
using namespace partita::launcher;
namespace fs = std::filesystem;

namespace {

volatile sig_atomic_t g_interrupted = 0;
bool g_branching = false;  // fsi run CASE --from: refusals say no run folder was made
void on_signal(int s) { g_interrupted = s; }

struct Args {
  std::string command;
  fs::path case_path;
  std::vector<std::string> sets;
  fs::path run_dir;
  fs::path restart_dir;
  fs::path from;  // --from CHECKPOINT (or a run folder: its newest checkpoint)
  bool quiet = false;
};

constexpr const char* kUsage =
    "usage: fsi run CASE [--set KEY=VALUE]... [--run-dir DIR] [--quiet]\n"
    "       fsi run --restart RUN_DIR [--quiet]\n"
    "       fsi run CASE --from RUN_DIR[/checkpoints/wN.h5] [--set KEY=VALUE]... [--run-dir DIR]\n"
    "           [--quiet]\n"
    "       fsi check CASE [--set KEY=VALUE]...\n"
    "       fsi sweep CASE --vary KEY=V1,V2,... [--vary ...] [--set ...] [--out DIR] [--jobs N]\n"
    "       fsi chart run|sweep|stability|work-precision FOLDER [options]\n"
    "       fsi report FOLDER\n"
    "       fsi --version\n"
    "CASE is a case folder holding case.toml, or a case file.\n";

Args parse_args(int argc, char** argv) {
  Args a;
  if (argc < 2) throw ConfigError(kUsage);
  a.command = argv[1];
  if (a.command == "--help" || a.command == "-h") {
    std::cout << kUsage;
    std::exit(0);
  }
  if (a.command != "run" && a.command != "check") {
    throw ConfigError("unknown command `" + a.command + "`.\n" + kUsage);
  }
  for (int i = 2; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw ConfigError(s + " needs a value.\n" + kUsage);
      return argv[++i];
    };
    if (s == "--set") {
      a.sets.push_back(value());
    } else if (s == "--run-dir") {
      a.run_dir = value();
    } else if (s == "--restart") {
      a.restart_dir = value();
    } else if (s == "--from") {
      a.from = value();
    } else if (s == "--quiet") {
      a.quiet = true;
    } else if (!s.empty() && s[0] == '-') {
      throw ConfigError("unknown option " + s + ".\n" + kUsage);
    } else if (a.case_path.empty()) {
      a.case_path = s;
    } else {
      throw ConfigError("more than one case given (" + a.case_path.string() + ", " + s + ").\n" +
                        kUsage);
    }
  }
  if (!a.restart_dir.empty()) {
    // The run folder holds the effective case: a restart continues exactly that case.
    if (!a.from.empty()) {
      throw ConfigError("--restart RUN_DIR continues a run in its own folder; --from CHECKPOINT "
                        "starts a new run from one: give one of them.\n" + std::string(kUsage));
    }
    if (a.command != "run" || !a.case_path.empty() || !a.sets.empty() || !a.run_dir.empty()) {
      throw ConfigError("--restart RUN_DIR continues the case saved in RUN_DIR/case.toml: give "
                        "no CASE, --set or --run-dir with it (to change the case, start a fresh "
                        "run).\n" + std::string(kUsage));
    }
    return a;
  }
  if (a.case_path.empty()) {
    throw ConfigError(std::string(a.from.empty() ? "no case given.\n"
                                                 : "--from CHECKPOINT needs the CASE to run from "
                                                   "it (with its --set changes).\n") +
                      kUsage);
  }
  g_branching = !a.from.empty();
  return a;
}

fs::path case_file_of(const fs::path& p) {
  if (fs::is_directory(p)) {
    if (!fs::exists(p / "case.toml")) {
      throw ConfigError(p.string() + " is a folder without a case.toml: give a case folder " +
                        "(e.g. cases/elastic_tube_1d) or a case file.");
    }
    return fs::absolute(p / "case.toml");
  }
  if (!fs::exists(p)) {
    throw ConfigError(p.string() + ": no such case folder or file. Cases live in cases/<name>/.");
  }
  return fs::absolute(p);
}

// A top-level value of summary.json (the coupler's, or fsi's for a vanished coupler), read with
// nlohmann/json: a string as it is, a number with 6 significant digits, "" when the file, the
// key or valid JSON is missing (a summary cut short by a full disk).
std::string summary_value(const fs::path& file, const std::string& key) {
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains(key)) return "";
  const auto& v = j.at(key);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number()) {
    std::ostringstream os;
    os << std::setprecision(6) << v.get<double>();
    return os.str();
  }
  return v.is_null() ? "" : v.dump();
}

class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(::isatty(STDOUT_FILENO)) {}
  void line(const std::string& s) {
    std::istringstream is(s);
    std::string tag;
    is >> tag;
    if (tag == "log") {
      clear();
      std::cout << printable(s.substr(4)) << std::endl;  // may quote a peer's text
      return;
    }
    if (tag == "warn") {  // the coupler's warnings reach the terminal even with --quiet
      clear();
      std::cerr << "fsi: " << printable(s.substr(5)) << std::endl;
      return;
    }
    if (tag != "window" || quiet_) return;
    std::uint64_t w = 0, n = 0;
    double t = 0, res = 0;
    int it = 0, conv = 1;
    is >> w >> n >> t >> it >> res >> conv;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    // A restarted run starts at a later window: the rate is of the windows this process ran.
    if (!first_) first_ = w;
    const double done = static_cast<double>(w - *first_ + 1);
    const double remaining = w ? elapsed * static_cast<double>(n - w) / done : 0;
    std::ostringstream os;
    os << "[window " << w << "/" << n << "] t = " << std::setprecision(4) << t << " s  iterations "
       << it << (conv ? "" : " (not converged)") << "  residual " << std::setprecision(2)
       << std::scientific << res << std::defaultfloat << std::setprecision(3) << "  elapsed "
       << elapsed << " s  remaining ~" << remaining << " s";
    if (tty_) {
      std::cout << "\r" << os.str() << "\033[K" << std::flush;
      shown_ = true;
    } else if (n < 20 || w % std::max<std::uint64_t>(1, n / 10) == 0 || w == n) {
      std::cout << os.str() << std::endl;
    }
  }
  void clear() {
    if (shown_) std::cout << "\r\033[K" << std::flush;
    shown_ = false;
  }

 private:
  bool quiet_, tty_, shown_ = false;
  std::optional<std::uint64_t> first_;  // the first window reported
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// A restart: the run folder, its effective case (paths resolving against the original case
// folder, recorded in RUN_DIR/case_dir), and the checkpoint to continue from, all checked before
// anything is written into the folder.
struct Restart {
  fs::path dir, case_dir, checkpoint;
};

Restart restart_of(const fs::path& requested) {
  Restart r;
  std::error_code ec;
  if (!fs::is_directory(requested, ec)) {
    throw ConfigError("--restart " + requested.string() + ": no such run folder (give the folder " +
                      "`fsi run` printed, e.g. cases/elastic_tube_1d/runs/elastic_tube_1d-...).");
  }
  r.dir = fs::canonical(requested);
  // The coupler of a run holds a lock on its folder while it runs (partita-coupler's main()).
  {
    const int fd = ::open(r.dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
      const bool busy = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
      ::close(fd);  // releases it: the coupler about to start takes it
      if (busy) {
        throw ConfigError("--restart " + r.dir.string() + ": the run in this folder is still "
                          "going (its coupler holds the folder's lock). Stop it first (Ctrl-C in "
                          "its terminal, or kill its fsi), then restart it.");
      }
    }
  }
  if (!fs::is_regular_file(r.dir / "case.toml") || !fs::is_regular_file(r.dir / "case_dir")) {
    throw ConfigError("--restart " + r.dir.string() + ": not a run folder of this fsi (it lacks " +
                      (fs::is_regular_file(r.dir / "case.toml") ? "case_dir" : "case.toml") +
                      ", which `fsi run` writes into every run folder).");
  }
  std::ifstream in(r.dir / "case_dir");
  std::string line;
  std::getline(in, line);
  r.case_dir = line;
  if (r.case_dir.empty() || !fs::is_directory(r.case_dir, ec)) {
    throw ConfigError("--restart " + r.dir.string() + ": the case folder it was run from, `" +
                      line + "` (recorded in " + (r.dir / "case_dir").string() +
                      "), is gone; participants resolve their files against it.");
  }
  return r;
}

int run(const Args& args) {
  std::optional<Restart> restart;
  if (!args.restart_dir.empty()) restart = restart_of(args.restart_dir);
  const fs::path case_file = restart ? restart->dir / "case.toml" : case_file_of(args.case_path);
  const fs::path case_dir = restart ? restart->case_dir : case_file.parent_path();
  // With --set: the case as changed, each value set citing its --set argument in errors.
  std::optional<Overridden> overridden;
  if (!args.sets.empty()) overridden = apply_overrides(case_file, args.sets);
  const std::string text = overridden ? overridden->text : read_input_file(case_file, "case file");
  const Config root = restart      ? Config::load(case_file, case_dir)
                      : overridden ? Config::adopt(overridden->root, case_file, case_dir)
                                   : Config::load(case_file);
  const coupler::CaseSpec spec = coupler::parse_case(root);
  if (restart) restart->checkpoint = coupler::check_restart(restart->dir, spec);
  // A branch: every check before the new run folder is made (and the source's is only read).
  std::optional<coupler::Branch> branch;
  if (!args.from.empty()) branch = coupler::check_branch(args.from, spec);
  std::map<std::string, fs::path> programs;
  for (const auto& [name, p] : spec.participants) {
    if (p.external) continue;
    programs[name] = find_program(p.program, case_dir,
                                  "participants." + name + ".program", case_file);
  }
  const fs::path coupler_bin = find_program("partita-coupler", {}, "(coupler)", case_file);
  if (args.command == "check") {
    // Each participant's settings, read by its own program (settings_check.hpp).
    const auto checked = check_participant_settings(spec, programs, case_dir, case_file, args.sets);
    std::cout << case_file.string() << ": valid (" << coupler::to_string(spec.scheme) << ", "
              << spec.windows << " windows of " << spec.window_size << " s)\n";
    if (branch) {
      for (const auto& line : coupler::describe_branch(*branch, spec)) std::cout << line << "\n";
    }
    for (const auto& line : checked) std::cout << line << "\n";
    for (const auto& note : spec.notes) std::cout << printable(note) << "\n";
    return 0;
  }

  // Everything is checked: only now is anything written (a fresh folder, or the restarted one's
  // logs and outputs).
  const RunFolder rf = restart ? RunFolder{restart->dir, case_file, random_token()}
                               : make_run_folder(spec, text, args.run_dir);
  if (!restart) std::ofstream(rf.dir / "case_dir") << case_dir.string() << "\n";
  if (branch) coupler::write_branch_record(rf.dir, *branch);
  std::vector<std::string> coupler_args{rf.case_file.string(), rf.dir.string()};
  if (restart) {
    coupler_args.push_back("--restart");
    coupler_args.push_back(restart->checkpoint.string());
  } else if (branch) {
    coupler_args.push_back("--from");
    coupler_args.push_back(branch->file.string());
  }
  std::string endpoint;
  fs::path socket_dir;  // a private folder in /tmp when the run folder's path is too long
  struct RemoveOnExit {
    fs::path& dir;
    ~RemoveOnExit() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } remove_socket_dir{socket_dir};
  if (spec.transport == coupler::TransportKind::Tcp) {
    endpoint = "tcp://" + spec.address + ":" + (spec.port ? std::to_string(spec.port) : "*");
  } else {
    fs::path sock = rf.dir / "coupler.sock";
    if (sock.string().size() > 100) {  // sun_path holds 108 bytes
      char tmpl[] = "/tmp/partita-XXXXXX";
      if (!::mkdtemp(tmpl)) throw Error("cannot create a folder for the coupler socket in /tmp");
      sock = fs::path(tmpl) / "coupler.sock";
      socket_dir = tmpl;
    }
    endpoint = "ipc://" + sock.string();
  }
  if (!args.quiet) {
    std::cout << "fsi: run folder " << rf.dir.string() << std::endl;
    if (restart) std::cout << "fsi: restarting from " << restart->checkpoint.string() << std::endl;
    if (branch) {
      std::cout << "fsi: branching from " << branch->file.string() << " (window "
                << branch->header.window << ", t = " << branch->header.time << " s)" << std::endl;
    }
  }

  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  int pipefd[2];
  if (::pipe2(pipefd, O_CLOEXEC) != 0) throw Error("cannot create the progress pipe");
  std::vector<Child> children;
  children.push_back(spawn({.name = "coupler",
                            .program = coupler_bin,
                            .args = coupler_args,
                            .env = {{"PARTITA_TOKEN", rf.token},
                                    {"PARTITA_ENDPOINT", endpoint},
                                    {"PARTITA_PROGRESS_FD", std::to_string(pipefd[1])}},
                            .log = rf.dir / "coupler.log",
                            .cwd = rf.dir,
                            .inherit_fd = pipefd[1]}));
  ::close(pipefd[1]);

  Progress progress(args.quiet);
  std::string buffer;
  bool participants_started = false;
  auto start_participants = [&](const std::string& ep) {
    for (const auto& [name, p] : spec.participants) {
      const std::map<std::string, std::string> env{
          {"PARTITA_TOKEN", rf.token},
          {"PARTITA_ENDPOINT", ep},
          {"PARTITA_NAME", name},
          {"PARTITA_SETTINGS", participant_file(rf, name, "settings.toml").string()},
          {"PARTITA_CASE_DIR", case_dir.string()},
          {"PARTITA_RUN_DIR", rf.dir.string()},
          {"PARTITA_TIMEOUT", std::to_string(spec.response_timeout + 30)}};
      if (p.external) {
        // Started by hand, maybe on another host: everything it needs, owner-only (the token).
        const fs::path file = participant_file(rf, name, "env");
        {
          std::ofstream os(file);
          for (const auto& [k, v] : env) os << k << "=" << v << "\n";
        }
        fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write,
                        fs::perm_options::replace);
        progress.clear();
        std::cerr << "fsi: waiting up to " << spec.join_timeout << " s for participant `" << name
                  << "`: start " << (p.program.empty() ? "it" : p.program)
                  << " with the environment in " << file.string() << " (e.g. env $(cat "
                  << file.string() << ") PROGRAM)" << std::endl;
        continue;
      }
      children.push_back(spawn({.name = name,
                                .program = programs.at(name),
                                .args = p.args,
                                .env = env,
                                .log = participant_file(rf, name, "log"),
                                .cwd = rf.dir}));
    }
    participants_started = true;
  };

  // A participant that exits 0 while the coupler still runs is fine if the coupler follows
  // within a grace period (it is finishing); otherwise it left early.
  std::optional<std::chrono::steady_clock::time_point> early_exit_deadline;
  bool finishing = false;  // the coupler has sent the last Step and is saying goodbye
  std::string failure;
  int code = 0;
  bool pipe_open = true;
  while (true) {
    if (g_interrupted) {
      progress.clear();
      std::cerr << "fsi: interrupted: stopping the coupler and participants" << std::endl;
      stop_all(children, 5.0);
      std::cerr << "fsi: stopped; output so far is in " << rf.dir.string() << std::endl;
      return exit_status::kSignalBase + g_interrupted;
    }
    if (pipe_open) {
      pollfd pfd{pipefd[0], POLLIN, 0};
      const int r = ::poll(&pfd, 1, 100);
      if (r > 0) {
        char buf[4096];
        const ssize_t n = ::read(pipefd[0], buf, sizeof buf);
        if (n <= 0) {
          pipe_open = false;
        } else {
          buffer.append(buf, static_cast<std::size_t>(n));
          std::size_t nl;
          while ((nl = buffer.find('\n')) != std::string::npos) {
            const std::string l = buffer.substr(0, nl);
            buffer.erase(0, nl + 1);
            if (l.rfind("endpoint ", 0) == 0 && !participants_started) {
              try {
                start_participants(l.substr(9));
              } catch (const std::exception& e) {
                // One that cannot start leaves none running: the others would wait for it.
                stop_all(children, 5.0);
                std::cerr << "fsi: run failed: " << e.what() << "\nfsi: output so far is in "
                          << rf.dir.string() << std::endl;
                return exit_status::kCommunication;
              }
            } else if (l == "finishing") {
              finishing = true;  // participants now leave one by one, as they should
            } else {
              progress.line(l);
            }
          }
        }
      }
    } else {
      ::usleep(50000);
    }
    reap(children);
    const Child& coupler = children[0];
    if (!coupler.running && pipe_open) continue;  // drain its last lines first (EOF follows)
    if (!coupler.running) {
      progress.clear();
      if (!exited_ok(coupler.status)) {
        // The coupler's abort reaches the participants at once; a participant whose own refusal
        // stopped the run may still be writing its account to its log. A moment to exit by
        // themselves (they normally do within milliseconds) before stop_all's SIGTERM, which
        // could cut that account off (seen: the solid's message missing from solid.log).
        wait_all(children, 2.0);
        // A coupler killed by a signal (SIGKILL, the OOM killer, a crash) wrote no summary of
        // this run: fsi writes one (a restart's folder may still hold the last run's), and one
        // for a coupler that exited without any.
        std::error_code ec;
        const bool no_summary = WIFSIGNALED(coupler.status) ||
                                !fs::exists(rf.dir / "summary.json", ec) ||
                                fs::file_size(rf.dir / "summary.json", ec) == 0;
        const std::string err = no_summary
                                    ? write_vanished_summary(rf.dir, coupler)
                                    : summary_value(rf.dir / "summary.json", "error");
        failure = "the coupler " + describe_status(coupler.status) +
                  (err.empty() ? "" : ": " + printable_lines(err)) + "\n  coupler log (" +
                  (rf.dir / "coupler.log").string() + "):\n" + log_tail(rf.dir / "coupler.log", 8);
        // The coupler's own status says what failed (the shared table); a communication failure
        // because a participant refused its settings (it exits 2) is a case error.
        const int cs = WIFEXITED(coupler.status) ? WEXITSTATUS(coupler.status) : -1;
        code = cs == exit_status::kBadInput || cs == exit_status::kNumerical ||
                       cs == exit_status::kFiles || cs == exit_status::kOutOfMemory
                   ? cs
                   : exit_status::kCommunication;
        // Participants that failed first are the likely cause: show them too.
        for (std::size_t i = 1; i < children.size(); ++i) {
          if (!children[i].running && !exited_ok(children[i].status)) {
            if (code == exit_status::kCommunication && WIFEXITED(children[i].status) &&
                WEXITSTATUS(children[i].status) == exit_status::kBadInput)
              code = exit_status::kBadInput;
            failure += "  participant `" + children[i].name + "` " +
                       describe_status(children[i].status) + "; last lines of its log:\n" +
                       log_tail(children[i].log, 8);
          }
        }
      }
      break;
    }
    for (std::size_t i = 1; i < children.size(); ++i) {
      const Child& c = children[i];
      if (c.running) continue;
      if (finishing && exited_ok(c.status)) continue;  // a normal goodbye
      // Either way the coupler normally follows within moments (it is told, or times out):
      // its account names the cause, so it gets a short grace period to give it.
      if (!early_exit_deadline) {
        early_exit_deadline = std::chrono::steady_clock::now() +
                              std::chrono::seconds(exited_ok(c.status) ? 5 : 3);
      } else if (std::chrono::steady_clock::now() > *early_exit_deadline) {
        failure = "participant `" + c.name + "` " +
                  (exited_ok(c.status) ? std::string("exited (status 0) before the coupler ended the run")
                                       : describe_status(c.status) + " before the run ended") +
                  "; last lines of its log (" + c.log.string() + "):\n" + log_tail(c.log, 12);
        code = 4;
        break;
      }
    }
    if (!failure.empty()) break;
  }
  // Participants get a moment to finish after a successful coupler; anything left is stopped.
  if (failure.empty()) {
    wait_all(children, 10.0);
    for (std::size_t i = 1; i < children.size(); ++i) {
      if (!children[i].running && !exited_ok(children[i].status)) {
        failure = "participant `" + children[i].name + "` " + describe_status(children[i].status) +
                  " at the end of the run; last lines of its log:\n" + log_tail(children[i].log, 12);
        code = 4;
      }
    }
  }
  stop_all(children, 5.0);
  if (!failure.empty()) {
    // A full disk cuts logs and summary.json short (or leaves them empty): say so, it explains
    // the empty logs above.
    std::error_code ec;
    const auto space = fs::space(rf.dir, ec);
    if (!ec && space.available < (std::uintmax_t{1} << 20))
      failure += "  the file system of the run folder is full (" +
                 std::to_string(space.available) +
                 " bytes free): logs and summary.json may be cut short or empty. Free space, "
                 "then `fsi run --restart` continues from the last checkpoint.\n";
    std::cerr << "fsi: run failed: " << failure << "fsi: output so far is in " << rf.dir.string()
              << std::endl;
    return code;
  }
  const fs::path summary = rf.dir / "summary.json";
  if (!args.quiet) {
    std::cout << "fsi: completed " << summary_value(summary, "windows") << " windows, mean "
              << summary_value(summary, "mean_iterations") << " iterations per window, wall time "
              << summary_value(summary, "wall_seconds") << " s\n"
              << "fsi: results in " << rf.dir.string() << std::endl;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (print_version_if_asked(argc, argv, "fsi")) return 0;
  if (argc >= 2) {
    const std::string c = argv[1];
    if (c == "sweep" || c == "chart" || c == "report") return exec_tool(c, argc, argv);
  }
  try {
    return run(parse_args(argc, argv));
  } catch (const ConfigError& e) {
    std::cerr << "fsi: error: " << e.what() << std::endl;
    return exit_status::kBadInput;
  } catch (const coupler::CheckpointError& e) {
    // Raised only before anything is written (check_restart, check_branch): say so, it is what
    // users fear.
    std::cerr << "fsi: error: " << e.what()
              << (g_branching ? "\nfsi: no run folder was made, and the checkpoint's run folder "
                                "was not changed."
                              : "\nfsi: nothing in the run folder was changed.")
              << std::endl;
    return exit_status::kBadInput;
  } catch (const std::exception& e) {  // a folder that cannot be made is 5, and so on
    std::cerr << "fsi: error: " << e.what() << std::endl;
    return exit_status::of(e);
  }
}
