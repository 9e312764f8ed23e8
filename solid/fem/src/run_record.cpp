#include "partita/fem/run_record.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/common/version.hpp"

namespace partita::fem {

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string json_string(const std::string& s) {
  std::ostringstream os;
  os << '"';
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      os << '\\' << c;
    } else if (c == '\n') {
      os << "\\n";
    } else if (c < 0x20) {
      os << "\\u" << std::hex << std::setw(4) << std::setfill('0') << int(c) << std::dec;
    } else {
      os << c;
    }
  }
  os << '"';
  return os.str();
}

// Writes every character to two stream buffers (the terminal and solid.log).
class TeeBuf : public std::streambuf {
 public:
  TeeBuf(std::streambuf* a, std::streambuf* b) : a_(a), b_(b) {}

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return traits_type::not_eof(c);
    const auto ch = traits_type::to_char_type(c);
    const bool ok = a_->sputc(ch) != traits_type::eof();
    b_->sputc(ch);
    return ok ? c : traits_type::eof();
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    const std::streamsize k = a_->sputn(s, n);
    b_->sputn(s, n);
    return k;
  }
  int sync() override {
    const int r = a_->pubsync();
    b_->pubsync();
    return r;
  }

 private:
  std::streambuf* a_;
  std::streambuf* b_;
};

}  // namespace

std::string run_name(const std::filesystem::path& case_file) {
  const std::filesystem::path abs = std::filesystem::absolute(case_file);
  const std::string folder = abs.parent_path().filename().string();
  const std::string stem = abs.stem().string();
  if (stem == "case" && !folder.empty()) return folder;
  return folder.empty() ? stem : folder + "_" + stem;
}

std::filesystem::path make_run_folder(const std::filesystem::path& case_file,
                                      const std::filesystem::path& requested) {
  namespace fs = std::filesystem;
  fs::path dir;
  if (!requested.empty()) {
    dir = requested;
    if (fs::exists(dir) && (!fs::is_directory(dir) || !fs::is_empty(dir))) {
      throw Error("output folder " + dir.string() +
                  " exists and is not empty: a run never writes over an earlier one. Choose "
                  "another --output, remove it, or leave --output out (then the run goes to " +
                  (fs::absolute(case_file).parent_path() / "runs").string() +
                  "/<name>-<UTC time>/)");
    }
  } else {
    const auto t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::ostringstream os;
    os << run_name(case_file) << "-" << std::put_time(&tm, "%Y%m%d-%H%M%S");
    const fs::path base = fs::absolute(case_file).parent_path() / "runs";
    dir = base / os.str();
    for (int i = 2; fs::exists(dir); ++i) dir = base / (os.str() + "-" + std::to_string(i));
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FileError("cannot create the output folder " + dir.string() + ": " + ec.message());
  if (requested.empty()) fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace, ec);
  return dir;
}

RunRecord::RunRecord(const std::filesystem::path& case_file,
                     const std::filesystem::path& requested)
    : dir_(make_run_folder(case_file, requested)), start_(now_seconds()) {
  std::error_code ec;
  std::filesystem::copy_file(case_file, dir_ / "case.toml",
                             std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw Error("cannot copy " + case_file.string() + " into " + dir_.string());
  log_.open(dir_ / "solid.log");
  if (!log_) throw Error("cannot write " + (dir_ / "solid.log").string());
  out_orig_ = std::cout.rdbuf();
  err_orig_ = std::cerr.rdbuf();
  out_tee_ = std::make_unique<TeeBuf>(out_orig_, log_.rdbuf());
  err_tee_ = std::make_unique<TeeBuf>(err_orig_, log_.rdbuf());
  std::cout.rdbuf(out_tee_.get());
  std::cerr.rdbuf(err_tee_.get());
  put("program", json_string("partita-solid"));
  put("case", json_string(run_name(case_file)));
  put("case_file", json_string(std::filesystem::absolute(case_file).string()));
}

RunRecord::~RunRecord() {
  if (!finished_) {
    try {
      finish("the run ended before it finished (see solid.log)");
    } catch (...) {
      // A destructor must not throw.
    }
  }
  std::cout.flush();
  std::cerr.flush();
  std::cout.rdbuf(out_orig_);
  std::cerr.rdbuf(err_orig_);
}

void RunRecord::put(const std::string& key, std::string json) {
  for (auto& [k, v] : entries_) {
    if (k == key) {
      v = std::move(json);
      return;
    }
  }
  entries_.emplace_back(key, std::move(json));
}

void RunRecord::set(const std::string& key, const std::string& text) {
  put(key, json_string(text));
}

void RunRecord::set(const std::string& key, double value) {
  std::ostringstream os;
  os << std::setprecision(12);
  if (std::isfinite(value)) {
    os << value;
  } else {
    os << "null";  // JSON has no NaN or infinity
  }
  put(key, os.str());
}

void RunRecord::set(const std::string& key, long value) { put(key, std::to_string(value)); }

void RunRecord::finish(const std::string& error) {
  finished_ = true;
  std::ofstream os(dir_ / "summary.json");
  os << "{\n  \"status\": " << json_string(error.empty() ? "completed" : "failed")
     << ",\n  \"error\": " << json_string(error)
     << ",\n  \"partita_version\": " << json_string(std::string(version()))
     << ",\n  \"partita_revision\": " << json_string(std::string(revision()));
  for (const auto& [k, v] : entries_) os << ",\n  " << json_string(k) << ": " << v;
  std::ostringstream wall;
  wall << std::setprecision(6) << now_seconds() - start_;
  os << ",\n  \"wall_seconds\": " << wall.str() << "\n}\n";
}

}  // namespace partita::fem
