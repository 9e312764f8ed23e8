#include "run_folder.hpp"

#include <sys/stat.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>

#include "partita/common/error.hpp"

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

RunFolder make_run_folder(const coupler::CaseSpec& spec, const std::string& case_text,
                          const std::filesystem::path& requested) {
  namespace fs = std::filesystem;
  RunFolder rf;
  if (!requested.empty()) {
    rf.dir = requested;
    if (fs::exists(rf.dir) && !fs::is_empty(rf.dir)) {
      throw Error("run folder " + rf.dir.string() + " exists and is not empty: a run never " +
                  "writes over an earlier one. Choose another --run-dir or remove it.");
    }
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
    std::ofstream(rf.dir / (name + ".settings.toml")) << p.settings_toml << "\n";
  }
  rf.token = random_token();
  return rf;
}

}  // namespace partita::launcher
