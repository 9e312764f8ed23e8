#pragma once
// The participant library: what a solver links to in order to take part in a coupled run.
//
// Call order (the coupler drives; every call blocks until the coupler answers):
//   1. Participant p(Participant::from_environment("fluid"));   // endpoint, token from launcher
//   2. p.add_mesh("tube", 1, coords);                           // each interface point set
//   3. p.write("pressure", p0);                                 // initial values of written fields
//   4. p.declare_restartable();  p.initialize();                // handshake; first data arrives
//      if (p.restarted()) deserialize(p.restored_state());       // continue from a checkpoint
//   5. while (p.ongoing()) {
//        if (p.requires_saving_state()) p.save_state(serialize());  // restart (state.hpp)
//        if (p.requires_writing_checkpoint()) save_state();
//        p.read("area", a);  solve(p.window_size(), a);  p.write("pressure", p);
//        p.advance(p.window_size());                          // exchange; blocks for coupler
//        if (p.requires_reading_checkpoint()) restore_state();   // iterate the window again
//        else if (p.window_complete()) commit_and_output();
//      }
//   6. p.finalize();
// Errors (coupler refused us, protocol violation, timeout, the coupler aborted the run) throw
// partita::CommunicationError with the coupler's explanation; user errors (unknown field name,
// wrong size, calls out of order) throw partita::Error naming the field, the sizes and the
// accepted names. report_error() tells the coupler that this participant failed so the run stops
// at once with that reason; it works at any point, also before initialize(). A Participant
// destroyed between initialize() and finalize() (an exception unwinding) reports that itself.
//
// Semantics fixed by PROTOCOL.md: every advance() sends every written field (the last values
// given to write(), so a field not rewritten is resent unchanged); dt must equal window_size();
// read() returns the values of the last Step; add_mesh() and the initial write() calls come
// before initialize(), whose Welcome is what write() names and sizes are checked against.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "partita/interfaces/wire.hpp"

namespace partita {

class Participant {
 public:
  struct Options {
    std::string name;              // as in the case file's [participants.<name>]
    std::string endpoint;          // ZeroMQ endpoint of the coupler, e.g. ipc:///run/coupler.sock
    std::string token;             // the run's token; the coupler refuses anyone without it
    // How long to wait for the coupler before giving up, s (PARTITA_TIMEOUT; PROTOCOL.md
    // section 8 states the default, tests/coupler/test_protocol_defaults.cpp checks it).
    static constexpr double kDefaultTimeoutSeconds = 600;
    double timeout_seconds = kDefaultTimeoutSeconds;
    std::size_t max_message_bytes = wire::kDefaultMaxMessageBytes;
  };
  // Reads PARTITA_ENDPOINT, PARTITA_TOKEN and PARTITA_TIMEOUT (set by `fsi run`); throws a clear
  // error naming the variable when one is missing.
  static Options from_environment(const std::string& name);

  explicit Participant(Options options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  void add_mesh(const std::string& name, int dim, std::span<const double> coords);
  // Optional, after add_mesh(name) and before initialize(): the mesh's cells, so the coupler can
  // project onto them (mapping "nearest-projection"): segments (2 indices each) for a 2D mesh,
  // triangles (3) for a 3D one, indices into the mesh's points from 0.
  void set_mesh_cells(const std::string& name, int vertices_per_cell,
                      std::span<const std::uint32_t> indices);
  void initialize();

  bool ongoing() const;
  bool window_complete() const;  // the last window was accepted: commit it
  bool requires_writing_checkpoint() const;
  bool requires_reading_checkpoint() const;
  double window_size() const;  // s
  double time() const;         // s, start of the window being solved
  std::uint64_t window() const;
  std::uint32_t iteration() const;

  // Field names are those of the case file; sizes are checked against the declared mesh.
  void write(const std::string& field, std::span<const double> values);
  void read(const std::string& field, std::span<double> out) const;
  std::span<const double> read(const std::string& field) const;
  const std::vector<wire::FieldSpec>& reads() const;
  const std::vector<wire::FieldSpec>& writes() const;

  // Restart support (protocol 2). Call before initialize(): this program can save and restore its
  // state. Without it the coupler refuses a case with run.checkpoint_interval > 0, naming us.
  void declare_restartable();
  // The coupler wants a restart checkpoint: call save_state() before the next advance(), with the
  // state at the START of window window() (call it at the top of the loop, next to
  // requires_writing_checkpoint()).
  bool requires_saving_state() const;
  void save_state(std::span<const std::uint8_t> blob);
  // After initialize(): this run continues from a checkpoint; restore restored_state() before
  // solving window window().
  bool restarted() const;
  std::span<const std::uint8_t> restored_state() const;

  void advance(double dt);
  void finalize();
  void report_error(const std::string& what) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The main() of a participant program, with the error handling every one needs: connects as
// `name` from the environment `fsi run` sets, runs `body`, and on any exception prints it as
// "<program>: <what>" to stderr, tells the coupler (so the run stops at once with that reason)
// and returns its exit status (partita/common/exit_status.hpp: 2 for bad settings, 3 for a
// numerical failure, ...). A partita::Error is a user error; anything else is reported as an
// internal error. The participant is created first, so a bad settings file reaches the coupler too.
int run_participant(const std::string& name, const std::string& program,
                    const std::function<int(Participant&)>& body);

}  // namespace partita
