#pragma once
// The run folder of a standalone partita-solid run, laid out as `fsi run` lays out a coupled
// one (launcher/run_folder.cpp, README "Running cases"):
//
//   <case dir>/runs/<name>-<YYYYmmdd-HHMMSS>/   (owner-only; or the folder --output names)
//     case.toml      the case file as read
//     solid.log      everything the program printed (stdout and stderr), as fsi's <name>.log
//     points.csv     point histories (static: per load step; dynamic: per output time)
//     fields.h5/.xmf fields for ParaView, when [output] fields is set
//     summary.json   status ("completed" or "failed"), the error, sizes, iterations, wall time
//
// <name> is the case folder's name for a file called case.toml (cases/turek_hron_csm1/case.toml
// -> turek_hron_csm1), else <folder>_<file stem>. As with fsi, a run never writes over an
// earlier one: a named folder that exists and is not empty is an error.
#include <filesystem>
#include <fstream>
#include <memory>
#include <streambuf>
#include <string>
#include <utility>
#include <vector>

namespace partita::fem {

std::string run_name(const std::filesystem::path& case_file);

// Creates the folder: `requested` if not empty, else <case dir>/runs/<name>-<UTC time>[-k].
std::filesystem::path make_run_folder(const std::filesystem::path& case_file,
                                      const std::filesystem::path& requested);

class RunRecord {
 public:
  // Makes the folder, copies the case file, tees std::cout and std::cerr into solid.log.
  RunRecord(const std::filesystem::path& case_file, const std::filesystem::path& requested);
  ~RunRecord();  // writes summary.json if finish() was not called (status "failed")
  RunRecord(const RunRecord&) = delete;
  RunRecord& operator=(const RunRecord&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  // A summary.json entry, in the order given (a later set of the same key replaces it).
  void set(const std::string& key, const std::string& text);  // a JSON string
  void set(const std::string& key, double value);
  void set(const std::string& key, long value);
  // Writes summary.json: status "completed" when error is empty, else "failed" with it.
  void finish(const std::string& error = "");

 private:
  void put(const std::string& key, std::string json);
  std::filesystem::path dir_;
  std::ofstream log_;
  std::unique_ptr<std::streambuf> out_tee_, err_tee_;
  std::streambuf* out_orig_ = nullptr;
  std::streambuf* err_orig_ = nullptr;
  std::vector<std::pair<std::string, std::string>> entries_;
  bool finished_ = false;
  double start_ = 0.0;
};

}  // namespace partita::fem
