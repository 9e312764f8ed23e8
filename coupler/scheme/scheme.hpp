#pragma once
// Coupling schemes: the time-window loop of the coupler (DESIGN.md, "one time window").
//
//   serial (block Gauss-Seidel, Dirichlet-Neumann): first solves with x~, second with first's
//     output; the iterated vector x is what the second participant writes.
//   parallel (block Jacobi): both solve at once from x~; x stacks both participants' outputs.
//   explicit: one pass per window, no checkpoints (window 0 may run a stability probe).
//   implicit: iterate the window until every convergence measure holds, accelerating x.
//
// Call order: CouplingScheme s(spec, links, sizes, acceleration, observer); s.run(initial);
// then s.finish(links) posts the final Step (no kOngoing) to each participant.
// Failures throw NumericalError ("coupling diverged", max iterations with on_max_iterations =
// "stop") or CommunicationError (a participant sent the wrong fields) with diagnostics.
#include <Eigen/Dense>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coupler/acceleration/acceleration.hpp"
#include "coupler/config/case_spec.hpp"
#include "coupler/convergence/convergence.hpp"
#include "coupler/predictor/predictor.hpp"
#include "coupler/scheme/link.hpp"

namespace partita::coupler {

using FieldMap = std::map<std::string, Eigen::VectorXd>;

struct WindowRecord {
  std::uint64_t window = 0;
  double time = 0;  // s, end of the window
  int iterations = 0;
  bool converged = true;
  std::vector<FieldResidual> residuals;  // of the last iteration
  std::vector<double> residual_history;  // relative residual of the iterated vector, per iteration
  std::vector<std::vector<FieldResidual>> field_history;  // every measure, per iteration
  double relaxation = 1;
  int columns = 0;
  double amplification = 0;  // estimated |dominant eigenvalue| of the fixed-point map; 0: none
  double wall_seconds = 0;
};

struct ParticipantTotals {
  double compute_seconds = 0;
  std::uint64_t solves = 0;
};

struct SchemeTotals {
  std::uint64_t windows = 0, iterations = 0, windows_not_converged = 0;
  int max_iterations_in_a_window = 0;
  double probe_amplification = 0;  // from the stability probe (explicit schemes), 0 if none
  std::map<std::string, ParticipantTotals> participants;
};

// Everything the scheme carries from one window to the next, taken at the start of window
// `window` (windows 0 .. window-1 accepted): what a restart checkpoint holds for the coupler.
// Restored into a scheme of the same case, the run continues exactly as it would have.
struct SchemeState {
  std::uint64_t window = 0;
  FieldMap values;                         // latest accepted value of every exchanged field
  std::vector<Eigen::VectorXd> predictor;  // converged iterated vectors, newest first
  Eigen::VectorXd scale;                   // per entry of the iterated vector (amplification)
  std::string acceleration_kind;           // "" without acceleration
  SavedState acceleration;
  // Counters of the accepted windows (timings are not carried over: they are per process).
  std::uint64_t windows = 0, iterations = 0, windows_not_converged = 0;
  int max_iterations_in_a_window = 0;
  double probe_amplification = 0;
};

// A restart checkpoint: the scheme's state and each participant's opaque state blob, all at the
// start of the same window.
struct Checkpoint {
  SchemeState scheme;
  std::map<std::string, std::vector<std::uint8_t>> participants;
};

class SchemeObserver {
 public:
  virtual ~SchemeObserver() = default;
  virtual void on_window(const WindowRecord& record, const FieldMap& fields) = 0;
  virtual void log(const std::string& line) = 0;
  // A checkpoint is complete (called after on_window() of the window it starts, once that window
  // has been accepted). Default: ignored.
  virtual void on_checkpoint(const Checkpoint&) {}
};

class CouplingScheme {
 public:
  // `sizes`: number of values (points * components) of every exchanged field.
  CouplingScheme(const CaseSpec& spec, std::map<std::string, Link*> links,
                 std::map<std::string, Eigen::Index> sizes, std::unique_ptr<Acceleration> acc,
                 SchemeObserver& observer);
  // `initial`: each participant's initial values of the fields it writes.
  // Restart (call before run(), which then ignores `initial` and continues with window
  // state.window). Throws partita::Error when the state does not fit this case.
  void restore(const SchemeState& state);
  SchemeState state() const;  // between windows only
  void run(const FieldMap& initial);
  void finish();  // the final Step (no kOngoing) to every participant
  const SchemeTotals& totals() const { return totals_; }
  const FieldMap& values() const { return values_; }

 private:
  FieldMap pass(std::uint64_t window, std::uint32_t iteration, bool checkpointing,
                const Eigen::VectorXd& x);
  void post_to(const std::string& who, std::uint64_t window, std::uint32_t iteration,
               bool checkpointing, const FieldMap& reads);
  FieldMap collect_from(const std::string& who, std::uint64_t window, std::uint32_t iteration);
  Eigen::VectorXd pack(const FieldMap& m) const;
  FieldMap unpack(const Eigen::VectorXd& x) const;
  double amplification(const Eigen::VectorXd& dx, const Eigen::VectorXd& dh) const;
  void run_explicit_window(std::uint64_t n);
  void run_implicit_window(std::uint64_t n);
  void probe_stability();
  void accept(std::uint64_t n, WindowRecord& rec, const FieldMap& out, const Eigen::VectorXd& x);
  void begin_checkpoint(std::uint64_t n);
  [[noreturn]] void diverged(const std::string& what, const WindowRecord& rec) const;

  const CaseSpec& spec_;
  std::map<std::string, Link*> links_;
  std::map<std::string, Eigen::Index> sizes_;
  std::unique_ptr<Acceleration> acc_;
  SchemeObserver& observer_;
  ConvergenceMonitor monitor_;
  Predictor predictor_;
  std::vector<FieldBlock> blocks_;  // layout of the iterated vector
  Eigen::VectorXd scale_;           // per entry: 1 / norm of its block (for amplification)
  FieldMap values_;                 // latest accepted value of every exchanged field
  SchemeTotals totals_;
  // Restart checkpoints: the state at the start of the window being run and the participants'
  // blobs collected in its first pass (spec.checkpoint_interval > 0).
  bool saving_ = false;
  std::optional<Checkpoint> pending_;
  std::uint64_t first_window_ = 0;  // the window run() starts with (> 0 after restore())
  bool restored_ = false;
  bool probed_ = false;   // window 0 was iterated by the stability probe
  int probe_passes_ = 0;  // passes the probe made (the explicit pass follows them)
  // Explicit schemes: the added-mass divergence watch (watch_explicit, scheme.cpp). The last two
  // accepted interface vectors and, per window, the scaled first difference and the ratio of the
  // second difference to it. Not checkpointed: a restarted run watches from its first window.
  void watch_explicit(std::uint64_t n, const Eigen::VectorXd& x);
  Eigen::VectorXd watch_prev_, watch_prev2_;
  std::vector<std::array<double, 2>> watch_;  // per window: second difference, its ratio to the first
  bool watch_fired_ = false;  // explicit_divergence = "warn": said once
};

}  // namespace partita::coupler
