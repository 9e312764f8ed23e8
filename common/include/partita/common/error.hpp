#pragma once
// Errors a person can act on. Two kinds, kept apart on purpose:
//  - partita::Error (and subclasses): always-on checks of user input and run-time conditions;
//    the message says what was wrong and how to fix it. Programs catch it in main(), print it
//    and exit non-zero.
//  - assert(): programmer mistakes, debug builds only.
#include <stdexcept>
#include <string>

namespace partita {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A case file (or a participant's settings) is malformed. The message names the file, the key,
// the value found, the values accepted and, where it can, the nearest valid name.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// A numerical procedure failed (coupling diverged, Newton stalled, NaN produced).
class NumericalError : public Error {
 public:
  using Error::Error;
};

// Something on the wire or between processes went wrong (protocol, timeout, peer exit).
class CommunicationError : public Error {
 public:
  using Error::Error;
};

// A file or folder could not be written or read by the file system (disk full, read-only,
// an I/O error), as opposed to a file whose contents are wrong (ConfigError).
class FileError : public Error {
 public:
  using Error::Error;
};

}  // namespace partita
