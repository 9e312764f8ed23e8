#pragma once
// Child processes of a run: started with their own log file and environment, each in its own
// process group (so the terminal's Ctrl-C reaches only the launcher, which then stops them in
// order), watched with waitpid, stopped with SIGTERM then SIGKILL.
#include <sys/types.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace partita::launcher {

struct ProcessSpec {
  std::string name;  // for messages: "coupler", "fluid", ...
  std::filesystem::path program;
  std::vector<std::string> args;
  std::map<std::string, std::string> env;  // added to the launcher's environment
  std::filesystem::path log;               // stdout and stderr go here
  std::filesystem::path cwd;
  int inherit_fd = -1;  // a descriptor the child keeps (the progress pipe)
};

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  int status = 0;  // waitpid status once exited
  std::filesystem::path log;
};

Child spawn(const ProcessSpec& spec);
// Non-blocking: updates `running` and `status` of children that have exited.
void reap(std::vector<Child>& children);
// Up to `seconds` for every running child to exit by itself (no signal); true if none runs.
bool wait_all(std::vector<Child>& children, double seconds);
// SIGTERM to each running child, up to `grace_seconds` for them to exit, then SIGKILL.
void stop_all(std::vector<Child>& children, double grace_seconds);
// "exited with status 3", "was killed by signal 11 (Segmentation fault)".
std::string describe_status(int status);
bool exited_ok(int status);
// A summary.json for a coupler that ended without writing one (SIGKILL, a crash, or an exit
// before its summary): status "killed" (by a signal) or "failed", the process, its signal or
// exit status and the windows coupling.csv holds, all marked written_by = "fsi". Returns the
// error text it wrote.
std::string write_vanished_summary(const std::filesystem::path& run_dir, const Child& coupler);
// The last `n` lines of a log file, indented, for error messages.
std::string log_tail(const std::filesystem::path& file, int n);

// Finds a program: a path (relative to `case_dir`) if it contains '/', else the folder of the
// fsi binary, then $PATH. Throws a ConfigError naming `key` and where it looked.
std::filesystem::path find_program(const std::string& program, const std::filesystem::path& case_dir,
                                   const std::string& key, const std::filesystem::path& case_file);

}  // namespace partita::launcher
