#include "supervisor.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cerrno>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "partita/common/error.hpp"
#include "partita/common/printable.hpp"

extern char** environ;

namespace partita::launcher {

Child spawn(const ProcessSpec& spec) {
  // Everything the child needs is prepared before fork: after it only async-signal-safe calls.
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    const std::string key = kv.substr(0, kv.find('='));
    if (!spec.env.count(key)) env_strings.push_back(kv);
  }
  for (const auto& [k, v] : spec.env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_strings{spec.program.string()};
  argv_strings.insert(argv_strings.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  const int log_fd = ::open(spec.log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (log_fd < 0) throw Error("cannot open log " + spec.log.string() + ": " + std::strerror(errno));
  // A pipe tells the parent whether exec worked: it closes on exec (CLOEXEC), or carries errno.
  int status_pipe[2];
  if (::pipe2(status_pipe, O_CLOEXEC) != 0) throw Error("pipe2 failed");
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw Error("fork failed for " + spec.name + ": " + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    // Children live in their own process groups (Ctrl-C reaches only the launcher), so a
    // launcher killed outright (SIGKILL, OOM) would leave them running on: they get SIGTERM
    // then, which the coupler answers like Ctrl-C (summary.json says "interrupted").
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) _exit(127);  // the launcher died before prctl took effect
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) {
      ::dup2(devnull, STDIN_FILENO);
      ::close(devnull);
    }
    if (spec.inherit_fd >= 0) {
      const int flags = ::fcntl(spec.inherit_fd, F_GETFD);
      ::fcntl(spec.inherit_fd, F_SETFD, flags & ~FD_CLOEXEC);
    }
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    signal(SIGPIPE, SIG_DFL);
    if (!spec.cwd.empty() && ::chdir(spec.cwd.c_str()) != 0) {
      const int err = errno;
      [[maybe_unused]] auto n = ::write(status_pipe[1], &err, sizeof err);
      _exit(127);
    }
    ::execve(argv[0], argv.data(), envp.data());
    const int err = errno;
    [[maybe_unused]] auto n = ::write(status_pipe[1], &err, sizeof err);
    _exit(127);
  }
  ::close(log_fd);
  ::close(status_pipe[1]);
  int err = 0;
  const auto n = ::read(status_pipe[0], &err, sizeof err);
  ::close(status_pipe[0]);
  if (n == static_cast<ssize_t>(sizeof err)) {
    ::waitpid(pid, nullptr, 0);
    throw Error("cannot start " + spec.name + " (" + spec.program.string() +
                "): " + std::strerror(err));
  }
  return Child{spec.name, pid, true, 0, spec.log};
}

void reap(std::vector<Child>& children) {
  for (auto& c : children) {
    if (!c.running) continue;
    int status = 0;
    const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.running = false;
      c.status = status;
    }
  }
}

bool wait_all(std::vector<Child>& children, double seconds) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (true) {
    reap(children);
    bool any = false;
    for (const auto& c : children) any = any || c.running;
    if (!any) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void stop_all(std::vector<Child>& children, double grace_seconds) {
  for (auto& c : children) {
    if (c.running) ::kill(-c.pid, SIGTERM);  // the whole group: a wrapper script's children too
  }
  if (wait_all(children, grace_seconds)) return;
  for (auto& c : children) {
    if (c.running) {
      ::kill(-c.pid, SIGKILL);
      ::waitpid(c.pid, &c.status, 0);
      c.running = false;
    }
  }
}

bool exited_ok(int status) { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  }
  return "ended with wait status " + std::to_string(status);
}

std::string write_vanished_summary(const std::filesystem::path& run_dir, const Child& coupler) {
  // Windows the run completed: rows of coupling.csv (header excluded).
  std::uint64_t windows = 0;
  {
    std::ifstream in(run_dir / "coupling.csv");
    std::string line;
    if (std::getline(in, line))
      while (std::getline(in, line)) windows += line.empty() ? 0 : 1;
  }
  const bool killed = WIFSIGNALED(coupler.status);
  std::string error =
      "no summary.json from the " + coupler.name + ", which " + describe_status(coupler.status) +
      "; fsi wrote this one. The run folder holds the output of the " + std::to_string(windows) +
      " windows completed (coupling.csv); a run with checkpoints continues with `fsi run "
      "--restart`.";
  nlohmann::ordered_json j;
  j["status"] = killed ? "killed" : "failed";
  j["error"] = error;
  j["process"] = coupler.name;
  j["pid"] = coupler.pid;
  j["signal"] = killed ? WTERMSIG(coupler.status) : 0;
  j["signal_name"] = killed ? sigabbrev_np(WTERMSIG(coupler.status)) : "";
  j["exit_status"] = WIFEXITED(coupler.status) ? WEXITSTATUS(coupler.status) : -1;
  j["windows"] = windows;
  j["written_by"] = "fsi";
  std::ofstream os(run_dir / "summary.json", std::ios::trunc);
  os << j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
  os.close();
  if (os.fail())  // the disk that stopped the coupler's summary stops this one too
    error = "no summary.json from the " + coupler.name + ", which " +
            describe_status(coupler.status) + ", and fsi could not write one either (" +
            std::strerror(errno) + ")";
  return error;
}

std::string log_tail(const std::filesystem::path& file, int n) {
  std::ifstream in(file);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > n) lines.pop_front();
  }
  std::ostringstream os;
  if (lines.empty()) os << "    (log is empty)\n";
  // A participant's log is its own text (and may quote a peer's): escaped for the terminal.
  for (const auto& l : lines) os << "    | " << printable(l) << "\n";
  return os.str();
}

std::filesystem::path find_program(const std::string& program, const std::filesystem::path& case_dir,
                                   const std::string& key, const std::filesystem::path& case_file) {
  namespace fs = std::filesystem;
  auto runnable = [](const fs::path& p) { return fs::is_regular_file(p) && ::access(p.c_str(), X_OK) == 0; };
  std::vector<fs::path> tried;
  if (program.find('/') != std::string::npos) {
    fs::path p = program;
    if (p.is_relative()) p = case_dir / p;
    // Absolute, but symbolic links kept: a venv's bin/python is a link to the system python,
    // and only when started by the link's name does Python use the venv.
    if (runnable(p)) return fs::absolute(p).lexically_normal();
    tried.push_back(p);
  } else {
    const fs::path self = fs::read_symlink("/proc/self/exe").parent_path();
    tried.push_back(self / program);
    if (runnable(tried.back())) return tried.back();
    if (const char* path = std::getenv("PATH")) {
      std::stringstream ss(path);
      std::string dir;
      while (std::getline(ss, dir, ':')) {
        if (dir.empty()) continue;
        const fs::path p = fs::path(dir) / program;
        if (runnable(p)) return p;
      }
      tried.push_back("$PATH");
    }
  }
  std::string where;
  for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t.string();
  throw ConfigError(case_file.string() + ": `" + key + "` = \"" + program +
                    "\": no executable program found (looked in " + where +
                    "). Give a Partita program name (partita-tube-fluid, partita-tube-solid, ...) " +
                    "or a path relative to the case folder, and make it executable.");
}

}  // namespace partita::launcher
