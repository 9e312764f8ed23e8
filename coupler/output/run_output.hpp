#pragma once
// What a coupled run leaves in its folder (DESIGN.md, "Outputs people expect"):
//   coupling.csv   one row per window: iterations, residuals per field, relaxation factor,
//                  quasi-Newton columns, estimated amplification factor, wall time
//   iterations.csv one row per coupling iteration: the residual history of every window
//   interface.h5   every exchanged field at the end of every window (dataset /fields/<name>,
//                  windows x values, extendable), /time, /mesh/<name>; flushed each window so a
//                  run that dies leaves a readable file
//   checkpoints/   restart checkpoints (checkpoint.hpp)
//   progress       one line per window on the launcher's pipe (PARTITA_PROGRESS_FD)
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coupler/scheme/scheme.hpp"

namespace partita::coupler {

class InterfaceHistory {
 public:
  // `meshes`: name -> (dim, coordinates) of each participant's interface points.
  InterfaceHistory(const std::filesystem::path& file,
                   const std::map<std::string, std::pair<int, std::vector<double>>>& meshes,
                   const std::map<std::string, Eigen::Index>& field_sizes);
  // Continues an existing file (a restart): keeps its first `keep_rows` rows, drops the rest.
  // The file is not opened (nor changed) until resume() or the first append(): a restart that
  // fails before its first window is accepted leaves it as it was.
  InterfaceHistory(const std::filesystem::path& file,
                   const std::map<std::string, Eigen::Index>& field_sizes, std::uint64_t keep_rows);
  ~InterfaceHistory();
  // A continued file: opens it and drops the rows after `keep_rows` (once; no-op otherwise).
  void resume();
  void append(double time, const FieldMap& fields);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class RunRecorder final : public SchemeObserver {
 public:
  struct Options {
    std::filesystem::path run_dir;
    std::vector<std::string> residual_fields;  // columns of coupling.csv, in order
    int progress_fd = -1;                      // -1: none
    std::uint64_t windows = 0;
    std::uint64_t output_interval = 1;  // interface.h5: every N-th window and the last
    // A restart from the checkpoint of this window: coupling.csv and iterations.csv keep their
    // rows of the windows before it (the rest is dropped, rewritten atomically) and grow on.
    // Nothing is cut before the restart's first window has been accepted (its on_window()):
    // until then the outputs stay exactly as the interrupted run left them.
    std::optional<std::uint64_t> resume_window;
    // Restart checkpoints go to <run_dir>/checkpoints (on_checkpoint()), with this header
    // (state_hash and the [coupling] and [participants] tables: what a branch compares).
    std::string case_hash, case_name, state_hash, coupling_toml, participants_toml;
    double window_size = 0;
  };
  RunRecorder(Options options, std::unique_ptr<InterfaceHistory> history);
  ~RunRecorder() override;
  void on_window(const WindowRecord& record, const FieldMap& fields) override;
  void log(const std::string& line) override;
  void on_checkpoint(const Checkpoint& cp) override;

 private:
  void continue_outputs();  // a restart's first accepted window: cut and reopen the outputs
  bool pending_resume_ = false;
  Options options_;
  std::unique_ptr<InterfaceHistory> history_;
  std::ofstream csv_;
  std::ofstream iterations_;
  std::ofstream log_;
};

}  // namespace partita::coupler
