#pragma once
// The case file, validated: what `fsi run` and the coupler process both read. Participants read
// only their own [participants.<name>.settings] table (handed to them as a file).
//
//   [run]          name, window_size (s), end_time (s), output (folder, relative to the case),
//                  max_windows (end_time / window_size may not exceed it; default 1e8),
//                  output_interval (windows between rows of interface.h5),
//                  checkpoint_interval (windows between restart checkpoints; 0 = none)
//   [transport]    kind = "ipc" | "tcp", address, port, join_timeout (s), response_timeout (s)
//   [participants.<name>]  program, args, mesh, launch = "fsi" | "external", settings = {...}
//   [coupling]     scheme, first, second, max_iterations, min_iterations, on_max_iterations,
//                  divergence_limit, predictor, stability_probe, explicit_divergence
//   [[coupling.exchange]]     field, from, to, components, mapping, constraint,
//                             support_radius, polynomial (docs/mapping.md)
//   [[coupling.convergence]]  field, kind = "relative" | "absolute", limit
//   [coupling.acceleration]   kind, ... (see coupler/acceleration/README.md)
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "partita/common/config.hpp"

namespace partita::coupler {

// Windows a case may have unless `run.max_windows` allows more (docs/architecture.md, "Names
// and limits").
inline constexpr double kDefaultMaxWindows = 1e8;

enum class SchemeKind { SerialExplicit, ParallelExplicit, SerialImplicit, ParallelImplicit };
enum class PredictorKind { Constant, Linear };
enum class ConvergenceKind { Relative, Absolute };
enum class OnMaxIterations { Continue, Stop };
enum class TransportKind { Ipc, Tcp };

bool is_implicit(SchemeKind k);
bool is_serial(SchemeKind k);
std::string to_string(SchemeKind k);

struct ParticipantSpec {
  std::string name;
  std::string program;  // name of a Partita program, or a path (relative to the case folder)
  // launch = "external": fsi does not start it; it is started by hand (on another host) with
  // the variables fsi writes to <run>/<name>.env, and joins within transport.join_timeout.
  bool external = false;
  std::vector<std::string> args;
  std::string mesh;           // the interface point set it declares
  std::string settings_toml;  // its [participants.<name>.settings] table, as TOML text
};

// How a field goes from its writer's interface points to its reader's (coupler/mapping/).
// Empty method: no mapping, the two participants must declare the same points.
struct MappingSpec {
  std::string method;                      // mapping::method_names(), or "" (identical points)
  std::string constraint = "consistent";   // "consistent" | "conservative"
  double support_radius = 0.0;             // m, rbf-wendland-c2; 0: automatic
  bool polynomial = true;                  // RBF: with the linear polynomial
  bool operator==(const MappingSpec&) const = default;
};

struct ExchangeSpec {
  std::string field;
  std::string from, to;
  std::uint32_t components = 1;
  MappingSpec mapping;
};

struct ConvergenceSpec {
  std::string field;
  ConvergenceKind kind = ConvergenceKind::Relative;
  double limit = 1e-5;
};

struct CaseSpec {
  std::filesystem::path file;  // the case.toml
  Config root;
  std::string name;
  double window_size = 0;  // s
  double end_time = 0;     // s
  std::uint64_t windows = 0;
  std::filesystem::path output;
  std::uint64_t output_interval = 1;  // interface.h5 gets every N-th window (and the last)
  // Restart checkpoints (docs/restart.md): every N-th window's start goes to
  // <run>/checkpoints/w<window>.h5; 0 = none.
  std::uint64_t checkpoint_interval = 0;

  TransportKind transport = TransportKind::Ipc;
  std::string address = "127.0.0.1";
  int port = 0;
  // Defaults of transport.join_timeout and transport.response_timeout, s: PROTOCOL.md section 8
  // states them, and tests/coupler/test_protocol_defaults.cpp holds the two to each other.
  static constexpr double kDefaultJoinTimeout = 30;
  static constexpr double kDefaultResponseTimeout = 120;
  double join_timeout = kDefaultJoinTimeout;          // s
  double response_timeout = kDefaultResponseTimeout;  // s

  std::map<std::string, ParticipantSpec> participants;
  SchemeKind scheme = SchemeKind::SerialImplicit;
  std::string first, second;
  int max_iterations = 50;
  int min_iterations = 1;
  OnMaxIterations on_max_iterations = OnMaxIterations::Stop;
  double divergence_limit = 1e3;  // growth of the residual within a window that means divergence
  PredictorKind predictor = PredictorKind::Linear;
  int stability_probe = 3;  // extra Gauss-Seidel iterations in window 0 of explicit schemes
  // Explicit schemes: what the added-mass divergence watch does when it fires (scheme.cpp,
  // watch_explicit): stop the run (default) or warn once and go on (to study the divergence).
  bool stop_on_explicit_divergence = true;
  std::vector<ExchangeSpec> exchanges;
  std::vector<ConvergenceSpec> convergence;
  std::optional<Config> acceleration;
  std::vector<std::string> notes;  // things the run should say about the case (logged)
};

// `path` is a case.toml or a folder holding one. Every error is a ConfigError that names the
// file, the key, the value found and what is accepted. Names that become file names (run.name,
// participant keys, meshes, fields) must pass name_problem() (partita/common/names.hpp).
CaseSpec load_case(const std::filesystem::path& path);
CaseSpec parse_case(const Config& root);

// A hash (16 hex digits, FNV-1a 64) of what decides a run's results: run.window_size, end_time
// and output_interval, the whole [coupling] table and every [participants.<name>] table. A
// restart checkpoint records it, so one from another case (or an edited one) is refused. Not in
// it: names, output folder, transport, checkpoint_interval (these may change on a restart).
std::string coupling_hash(const CaseSpec& spec);

// A hash (16 hex digits, FNV-1a 64) of only what decides the physical state a checkpoint holds:
// run.window_size and every [participants.<name>] table (programs, meshes, settings). A
// checkpoint records it (`state_hash`), and `fsi run CASE --from CHECKPOINT` starts a new run
// from it only if CASE has the same (docs/restart.md, "Branching a run from a checkpoint"):
// end_time, output_interval, checkpoint_interval and the [coupling] table may differ.
std::string state_hash(const CaseSpec& spec);

}  // namespace partita::coupler
