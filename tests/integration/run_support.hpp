#pragma once
// Helpers for tests that run `fsi` as a user does and read what the run left behind.
#include <H5Cpp.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace partita::testing {

namespace fs = std::filesystem;

inline fs::path binary(const std::string& name) { return fs::path(PARTITA_BINARY_DIR) / "bin" / name; }
inline fs::path source(const std::string& rel) { return fs::path(PARTITA_SOURCE_DIR) / rel; }

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh, empty folder under the system temp dir (removed by the OS, not by the test, so a
// failing test's outputs can be inspected).
inline fs::path fresh_dir(const std::string& tag) {
  std::string tmpl = (fs::temp_directory_path() / ("partita-" + tag + "-XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

struct RunResult {
  int code = -1;
  std::string output;  // stdout and stderr of fsi
  fs::path dir;        // the run folder
};

inline RunResult fsi(const std::string& command, const fs::path& case_path,
                     const std::vector<std::string>& sets, const std::string& tag) {
  RunResult r;
  const fs::path base = fresh_dir(tag);
  r.dir = base / "run";
  std::string cmd = "'" + binary("fsi").string() + "' " + command + " '" + case_path.string() + "'";
  if (command == "run") cmd += " --quiet --run-dir '" + r.dir.string() + "'";
  for (const auto& s : sets) cmd += " --set '" + s + "'";
  cmd += " > '" + (base / "fsi.out").string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = slurp(base / "fsi.out");
  return r;
}

// A numeric value of summary.json (flat keys only).
inline double summary_number(const fs::path& run_dir, const std::string& key) {
  const std::string s = slurp(run_dir / "summary.json");
  const auto k = s.find("\"" + key + "\":");
  if (k == std::string::npos) return std::nan("");
  return std::strtod(s.c_str() + k + key.size() + 3, nullptr);
}

// Rows = windows, columns = values, of /fields/<name> in interface.h5.
inline Eigen::MatrixXd interface_field(const fs::path& run_dir, const std::string& name) {
  H5::H5File f((run_dir / "interface.h5").string(), H5F_ACC_RDONLY);
  H5::DataSet ds = f.openDataSet("/fields/" + name);
  hsize_t dims[2];
  ds.getSpace().getSimpleExtentDims(dims);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(dims[0], dims[1]);
  if (dims[0] > 0) ds.read(m.data(), H5::PredType::NATIVE_DOUBLE);
  return m;
}

// Lines of `csv` written so far (header excluded), 0 if it does not exist yet.
inline int rows(const fs::path& csv) {
  std::ifstream in(csv);
  int n = -1;
  std::string line;
  while (std::getline(in, line)) ++n;
  return std::max(n, 0);
}

// pid and every descendant, children before parents (from /proc).
inline void descendants(pid_t pid, std::vector<pid_t>& out) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  pid_t c;
  while (in >> c) descendants(c, out);
  out.push_back(pid);
}

// Starts `command` (a shell command line, output discarded) and SIGKILLs it and every process it
// started once `run_dir`/coupling.csv has `kill_after` rows, then waits until they are gone.
// Returns the number of rows it had at the kill, or -1 when the run ended before it.
inline int run_and_kill(const fs::path& run_dir, const std::string& command, int kill_after) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const std::string cmd = command + " > /dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int seen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    seen = rows(run_dir / "coupling.csv");
    if (seen >= kill_after) break;
    int status;
    if (::waitpid(pid, &status, WNOHANG) == pid) return -1;  // ended before the kill
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  std::vector<pid_t> all;
  descendants(pid, all);
  for (pid_t p : all) ::kill(p, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  // The coupler and participants are reparented: wait until they are gone.
  for (pid_t p : all) {
    for (int i = 0; i < 2000 && ::kill(p, 0) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  return seen;
}

}  // namespace partita::testing
