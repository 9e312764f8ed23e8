#pragma once
// `fsi run CASE --from CHECKPOINT` (docs/restart.md, "Branching a run from a checkpoint"): a new
// run of CASE, in a new run folder, whose initial state is a checkpoint another run (the
// source) wrote. The physical state must be the source's (run.window_size and every
// [participants.*] table: state_hash()); end_time, output_interval, checkpoint_interval and the
// whole [coupling] table may differ. The coupler's memory (acceleration, predictor) carries over
// only where the settings that shaped it are the source's.
//
// Call order: the launcher calls check_branch() before it makes the run folder (every refusal is
// a CheckpointError, and nothing has been written), then write_branch_record() into the new
// folder and starts the coupler with `--from <checkpoint>`. The coupler calls check_branch()
// again (the same checks), makes its scheme, logs describe_branch() and restores
// branch_state(branch, spec, scheme.state()). summary.json and a later `fsi run --restart` of
// the branched run read branch_record(): its outputs begin at the branch's window.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "coupler/output/checkpoint.hpp"

namespace partita::coupler {

struct Branch {
  std::filesystem::path file;  // the checkpoint (absolute)
  CheckpointHeader header;
  Checkpoint checkpoint;
  // What of the coupler's memory carries over; the interface values always do. When a part does
  // not, its reason names the [coupling] settings that differ from the source's.
  bool keep_acceleration =
      false;                    // the acceleration's saved state (IQN columns, Aitken omega, ...)
  bool keep_predictor = false;  // the predictor's history and the iterated vector's scaling
  std::string acceleration_reason, predictor_reason;
};

// `from`: a checkpoint file, or a run folder (its newest checkpoint, as --restart takes). Checks,
// in order: the checkpoint verifies as for a restart (verified_checkpoint: file, format,
// checksums, protocol); it records a state_hash (format 3); that equals CASE's; CASE's end_time
// is after the checkpoint's time; CASE has the checkpoint's participants and exchanges the
// fields the source exchanged (field, from, to, components). Each refusal is a CheckpointError
// naming what differs and how to fix it.
Branch check_branch(const std::filesystem::path& from, const CaseSpec& spec);

// What is restored and what starts fresh, and why: lines for the coupler's log.
std::vector<std::string> describe_branch(const Branch& b, const CaseSpec& spec);

// The scheme state for CouplingScheme::restore(): the checkpoint's values and window; its
// acceleration memory when kept, else `fresh`'s (CouplingScheme::state() of the new run's
// scheme before run(): its acceleration as made); its predictor history and scaling when kept,
// else a history of the checkpoint's values alone and the scaling of those (as a fresh run
// starts from its initial values); the counters zero (summary.json counts this run's windows).
SchemeState branch_state(const Branch& b, const CaseSpec& spec, const SchemeState& fresh);

// <run>/branched_from.toml, written by the launcher into the branched run's folder.
struct BranchRecord {
  std::filesystem::path checkpoint;
  std::string case_hash;  // of the source run's case
  std::uint64_t window = 0;
  double time = 0;  // s
};
void write_branch_record(const std::filesystem::path& run_dir, const Branch& b);
std::optional<BranchRecord> branch_record(const std::filesystem::path& run_dir);
// The window a run's outputs begin with: the branch's window, or 0.
std::uint64_t first_window_of(const std::filesystem::path& run_dir);

}  // namespace partita::coupler
