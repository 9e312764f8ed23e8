#include "run_folder.hpp"

#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/common/names.hpp"
#include "partita/common/printable.hpp"

namespace partita::launcher {

std::string random_token() {
  std::ifstream urandom("/dev/urandom", std::ios::binary);
  unsigned char bytes[16];
  if (!urandom.read(reinterpret_cast<char*>(bytes), sizeof bytes)) {
    throw Error("cannot read /dev/urandom to make the run token");
  }
  std::ostringstream os;
  for (unsigned char b : bytes) os << std::hex << std::setw(2) << std::setfill('0') << int(b);
  return os.str();
}

namespace {

// An existing --run-dir must be an empty folder of ours: one of another user's would stay theirs
// (they could read the token-bearing .env files and replace the coupler's socket).
void check_requested_folder(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  struct stat st{};
  if (::stat(dir.c_str(), &st) != 0) return;  // does not exist: created below
  const std::string shown = printable(dir.string());
  if (!S_ISDIR(st.st_mode)) {
    throw ConfigError("--run-dir " + shown + " exists and is not a folder: give a new or an " +
                      "empty folder.");
  }
  if (st.st_uid != ::geteuid()) {
    const passwd* pw = ::getpwuid(st.st_uid);
    const std::string owner = pw ? std::string(pw->pw_name) + " (uid " +
                                       std::to_string(st.st_uid) + ")"
                                 : "uid " + std::to_string(st.st_uid);
    throw ConfigError("--run-dir " + shown + " belongs to " + owner + ", not to the user " +
                      "running fsi: a run folder holds the run's token and socket and must be " +
                      "yours. Give a folder of your own (or a new path).");
  }
  if (!fs::is_empty(dir)) {
    throw Error("run folder " + shown + " exists and is not empty: a run never " +
                "writes over an earlier one. Choose another --run-dir or remove it.");
  }
}

}  // namespace

std::filesystem::path participant_file(const RunFolder& rf, const std::string& name,
                                       const std::string& suffix) {
  // parse_case checked the name; this keeps every participant file inside the run folder even
  // if a caller forgets.
  if (const std::string why = name_problem(name); !why.empty()) {
    throw Error("participant name " + printable(name, Quote::backticks) + " " + why);
  }
  return rf.dir / (name + "." + suffix);
}

RunFolder make_run_folder(const coupler::CaseSpec& spec, const std::string& case_text,
                          const std::filesystem::path& requested) {
  namespace fs = std::filesystem;
  RunFolder rf;
  if (!requested.empty()) {
    rf.dir = requested;
    check_requested_folder(rf.dir);
  } else {
    const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&now, &tm);
    std::ostringstream os;
    os << spec.name << "-" << std::put_time(&tm, "%Y%m%d-%H%M%S");
    rf.dir = spec.output / os.str();
    for (int i = 2; fs::exists(rf.dir); ++i) rf.dir = spec.output / (os.str() + "-" + std::to_string(i));
  }
  std::error_code ec;
  fs::create_directories(rf.dir, ec);
  if (ec) throw Error("cannot create run folder " + rf.dir.string() + ": " + ec.message());
  fs::permissions(rf.dir, fs::perms::owner_all, fs::perm_options::replace, ec);
  rf.dir = fs::canonical(rf.dir);
  rf.case_file = rf.dir / "case.toml";
  std::ofstream(rf.case_file) << case_text;
  for (const auto& [name, p] : spec.participants) {
    std::ofstream(participant_file(rf, name, "settings.toml")) << p.settings_toml << "\n";
  }
  rf.token = random_token();
  return rf;
}

}  // namespace partita::launcher
