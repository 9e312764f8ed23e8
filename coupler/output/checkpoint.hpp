#pragma once
// Restart checkpoints in the run folder (docs/restart.md):
//   <run>/checkpoints/w<window>.h5   the coupler's state and every participant's state blob at
//                                    the start of window <window>; written to w<window>.h5.tmp,
//                                    synced, read back and verified, then renamed, so a file
//                                    with the final name is complete (a killed or failed write
//                                    leaves at most a .tmp, never read, never renamed).
// HDF5 layout (format 4):
//   /  attributes  format (int), protocol (int, wire::kVersion), case_hash (string, the
//                  case's coupling_hash()), case_name (string), window (u64), time (f64, s),
//                  acceleration (string kind, "" for none), state_hash (string, the case's
//                  state_hash()), coupling_toml and participants_toml (strings: the case's
//                  [coupling] and [participants] tables, what a branch compares its own with),
//                  scheme_fnv1a64 (string, 16 hex digits: checkpoint_checksum() of everything
//                  below but /participants, of the three attributes before it and, from format
//                  4, of case_hash, case_name, window and time)
//   /values/<field>            f64[n]  latest accepted interface values
//   /predictor/<i>             f64[n]  converged iterated vectors, newest first (i = 0, 1)
//   /scheme/scale              f64[n]  per-entry scaling of the iterated vector
//   /totals/<counter>          f64[1]  windows, iterations, windows_not_converged, ...
//   /acceleration/<entry>      f64[k]  Acceleration::save()
//   /participants/<name>       u8[k]   the participant's opaque state blob, with attribute
//                                      fnv1a64 (string, 16 hex digits: participant_checksum(),
//                                      of the blob and, from format 4, of the participant's
//                                      name, the case_hash and the window)
// Both checksums are verified by read_checkpoint(), so a blob or a coupler dataset changed
// after it was written (disk, copy, edit), a blob moved in from another case's or window's
// checkpoint, or an edited window are refused by name before anything is restarted; so is a
// file whose name w<N>.h5 is not its window (a renamed checkpoint).
#include <filesystem>
#include <optional>
#include <string>

#include "coupler/config/case_spec.hpp"
#include "coupler/scheme/scheme.hpp"

namespace partita::coupler {

// 4: the header (case_hash, case_name, window, time) under the coupler's checksum, and each
// blob's checksum tied to its participant, case and window.
// 3: state_hash, coupling_toml and participants_toml, for `fsi run CASE --from` (branch.hpp).
// 2 (the checksums; format 1 had none) and 3 are still read (with their weaker checksums, and
// the file name checked against the window): they restart; 2 cannot be branched from.
inline constexpr int kCheckpointFormat = 4;
inline constexpr int kOldestCheckpointFormat = 2;

// 64-bit FNV-1a of n bytes, continuing from `h` (the FNV offset basis for a fresh hash).
std::uint64_t fnv1a64(const void* data, std::size_t n,
                      std::uint64_t h = 14695981039346656037ull);
// "%016x" of a checksum, as stored.
std::string checksum_text(std::uint64_t h);
// The checksum of a scheme state as a checkpoint stores it: the acceleration kind, every
// /values, /predictor, /scheme and /acceleration entry (name, length, the doubles' bytes, in
// name order) and the /totals counters, in that order.
std::uint64_t scheme_checksum(const SchemeState& s);

struct CheckpointHeader {
  int format = kCheckpointFormat;
  int protocol = 0;
  std::string case_hash;
  std::string case_name;
  std::uint64_t window = 0;
  double time = 0;
  // Format 3 (empty in a format-2 file): the writing case's state_hash() and its [coupling] and
  // [participants] tables as TOML text.
  std::string state_hash, coupling_toml, participants_toml;
};

// The stored scheme_fnv1a64: scheme_checksum() for format 2; for format 3 it goes on with
// state_hash, coupling_toml and participants_toml (each as its length and bytes); format 4 then
// adds case_hash, case_name (length and bytes), window (u64) and time (f64).
std::uint64_t checkpoint_checksum(const CheckpointHeader& h, const SchemeState& s);
// The stored fnv1a64 of participant `name`'s blob: fnv1a64() of the blob up to format 3; from
// format 4 of case_hash, the window (u64), the name (each string as length and bytes) and then
// the blob, so a blob is valid only in the checkpoint it was written for.
std::uint64_t participant_checksum(const CheckpointHeader& h, const std::string& name,
                                   const std::vector<std::uint8_t>& blob);

// A checkpoint that cannot be used; what() names the file and says why and what to do.
class CheckpointError : public Error {
 public:
  using Error::Error;
};

// Writes dir/w<window>.h5 atomically: built in memory by HDF5, written to w<window>.h5.tmp by
// write() and fsync(), read back and verified (read_checkpoint()), renamed, the folder synced. Returns its path. A write, sync or
// verification that fails removes the .tmp and throws FileError (the disk full, say): nothing
// under the final name.
std::filesystem::path write_checkpoint(const std::filesystem::path& dir,
                                       const CheckpointHeader& header, const Checkpoint& cp);

// Reads a whole checkpoint. Throws CheckpointError naming the file when HDF5 cannot open it
// (truncated, not HDF5) or an attribute or dataset is missing or malformed.
Checkpoint read_checkpoint(const std::filesystem::path& file, CheckpointHeader& header);

// read_checkpoint() and the checks a restart and a branch both need: the protocol is this
// build's; a failure to read names the next older checkpoint beside it, if any, and how to use
// it for `use`. Throws CheckpointError.
enum class CheckpointUse { Restart, Branch };
Checkpoint verified_checkpoint(const std::filesystem::path& file, CheckpointHeader& header,
                               CheckpointUse use);

// The newest checkpoints/w<N>.h5 of a run folder (by N; .tmp files are ignored), or nothing.
std::optional<std::filesystem::path> latest_checkpoint(const std::filesystem::path& run_dir);

// Everything a restart checks before anything is written: the newest checkpoint exists, reads
// completely, has this format and protocol version, was written by this case (hash), names
// this case's participants; and the run's outputs (coupling.csv, iterations.csv, interface.h5)
// hold at least the rows up to its window (from the run's first window: a branched run's
// outputs begin at the window it was branched at, branch.hpp). Returns the checkpoint file;
// throws CheckpointError.
std::filesystem::path check_restart(const std::filesystem::path& run_dir, const CaseSpec& spec);

// The number of interface.h5 rows the windows first_window .. window-1 wrote
// (run.output_interval; first_window > 0 for a run branched from a checkpoint of that window).
std::uint64_t interface_rows_before(const CaseSpec& spec, std::uint64_t window,
                                    std::uint64_t first_window = 0);

}  // namespace partita::coupler
