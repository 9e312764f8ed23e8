#pragma once
// One table of exit statuses for every Partita program: fsi, partita-coupler, partita-solid,
// partita-fluid2d and the tube programs (docs/architecture.md, "Exit statuses"). A script can
// tell a case to fix (2) from a computation that failed (3), a process that failed or vanished
// (4), a file system that refused a read or write (5) and a machine out of memory (6), whichever
// program it started. main() catches what a run throws and returns exit_status::of(it).
#include <filesystem>
#include <ios>
#include <new>

#include "partita/common/error.hpp"

namespace partita::exit_status {

inline constexpr int kSuccess = 0;
inline constexpr int kFailed = 1;         // any other failure; the message says which
inline constexpr int kBadInput = 2;       // case file, settings, command line, checkpoint
inline constexpr int kNumerical = 3;      // the computation failed: divergence, NaN, a stalled Newton
inline constexpr int kCommunication = 4;  // another process failed, left or timed out
inline constexpr int kFiles = 5;          // a file or folder could not be read or written
inline constexpr int kOutOfMemory = 6;    // an allocation failed
inline constexpr int kSignalBase = 128;   // 128 + N: stopped by signal N (SIGINT 130, SIGTERM 143)

// The status for an exception that ended a program.
inline int of(const std::exception& e) {
  if (dynamic_cast<const ConfigError*>(&e)) return kBadInput;
  if (dynamic_cast<const NumericalError*>(&e)) return kNumerical;
  if (dynamic_cast<const CommunicationError*>(&e)) return kCommunication;
  if (dynamic_cast<const FileError*>(&e) ||
      dynamic_cast<const std::filesystem::filesystem_error*>(&e) ||
      dynamic_cast<const std::ios_base::failure*>(&e))
    return kFiles;
  if (dynamic_cast<const std::bad_alloc*>(&e)) return kOutOfMemory;
  return kFailed;
}

}  // namespace partita::exit_status
