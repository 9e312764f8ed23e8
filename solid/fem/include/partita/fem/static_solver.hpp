#pragma once
// Static equilibrium  f_int(u) = lambda f_ext,  u = lambda u_bar on prescribed DOFs, for load
// factors lambda = k / n, k = 1..n (load stepping; a failed increment is halved and retried,
// up to max_cutbacks times in a row, and regrown after two converged ones; with augmented-
// Lagrange contact each load step repeats Newton after Uzawa updates of the contact pressures
// until the penetration is within tolerance, contact.hpp), each solved by Newton's method
//   K_ff(u^i) du = -r_f(u^i),   u^{i+1} = u^i + alpha du,
// globalized by a watchdog (non-monotone) line search: the full step alpha = 1 is taken even
// when it raises |r|. A step *passes* when |r_trial|^2 <= (1 - 2c alpha) ref^2 (c = 1e-4), ref
// the largest |r| of the last 5 passing states (checkpoints) of the load step; watched (non-
// passing) states never enter ref, so ref never grows (Grippo, Lampariello & Lucidi 1986 over
// accepted iterates). Up to watchdog_steps non-passing steps in a row are kept; then back to
// the checkpoint and one energy line search step there, alpha from R(alpha) = du . r(u + alpha
// du) (Bonet & Wood sec. 9.5.3; one interpolation, alpha in [0.1, 0.5]: never the full step
// that began the failed watch). A trial state with an inverted element halves alpha (up to
// max_backtracks times).
// Monotone tests (|r| or energy decrease at every step) were tried first: in beam bending the
// good full Newton step raises both, and they cut it (CSM1: 36 iterations instead of 7).
//
// Converged when |r_f| <= tolerance * max(|lambda f_ext,f|, |r_f at the step's start|), or
// (from the second iteration on) when |du| <= displacement_tolerance * |u|.
#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

#include "partita/common/error.hpp"
#include "partita/fem/linear_solver.hpp"
#include "partita/fem/model.hpp"

namespace partita::fem {

enum class LineSearch { none, backtracking };

struct StaticOptions {
  int load_steps = 1;
  int max_iterations = 30;                // per load step
  double tolerance = 1e-10;               // relative residual
  double displacement_tolerance = 1e-10;  // |du| / |u|, for residuals at round-off
  LineSearch line_search = LineSearch::backtracking;
  int max_backtracks = 10;
  int watchdog_steps = 5;  // non-passing full steps kept in a row (>= 1; see above)
  LinearSolverKind linear_solver = LinearSolverKind::automatic;
  // Cutback: a failed load increment is halved and retried from the last converged state, at
  // most this many times in a row (0: a failed increment is an error at once); after 2
  // converged increments in a row the increment doubles back toward 1 / load_steps.
  int max_cutbacks = 0;
};

struct StaticLoads {
  Eigen::VectorXd force;  // f_ext at lambda = 1, all DOFs (N, or N/m in 2D)
  // The prescribed displacements at lambda = 1 are the Model's prescribed().
};

struct StepReport {
  double load_factor = 0.0;
  std::vector<double> residuals;  // |r_f| per Newton iteration
  int backtracks = 0;        // reduced steps (line search, inverted trial state)
  int watchdog_reverts = 0;  // returns to the watchdog checkpoint
  int cutbacks = 0;            // halvings of the load increment before this step converged
  int multiplier_updates = 0;  // augmented-Lagrange (Uzawa) updates with a Newton solve each
};

struct StaticResult {
  Eigen::VectorXd u;  // all DOFs, m
  std::vector<StepReport> steps;
  int symbolic_analyses = 0;
  int factorizations = 0;
  LinearSolverKind linear_solver = LinearSolverKind::automatic;
};

namespace detail {
// The watchdog's acceptance rule (solve_static), separate so that it can be tested on a given
// sequence of residual norms.
class Watchdog {
 public:
  enum class Verdict { pass, watch, revert };
  static constexpr std::size_t kMemory = 5;  // checkpoints in the reference
  static constexpr double kArmijo = 1e-4;
  // steps: watchdog_steps (>= 1); r0: |r| of the first state, the first checkpoint.
  Watchdog(int steps, double r0);
  // Judges the full step to a state with |r| = r_trial (alpha: its length after halving on an
  // inverted element; usable = false for a non-finite residual or an inverted watched step).
  // pass: the state is the new checkpoint. watch: keep it, not a checkpoint. revert: go back.
  Verdict judge(double r_trial, double alpha, bool usable);
  // After a revert: the state reached from the checkpoint becomes the only checkpoint.
  void restart(double r);
  double reference() const;
  int watched() const { return watched_; }

 private:
  int steps_;
  int watched_ = 0;
  std::vector<double> checkpoints_;  // |r| of the passing states
};
}  // namespace detail

// Newton did not converge in a load step: carries the residual history.
class NewtonError : public NumericalError {
 public:
  NewtonError(const std::string& what, StepReport report)
      : NumericalError(what), report(std::move(report)) {}
  StepReport report;
};

// Called after every converged load step (for point histories).
using StepObserver = std::function<void(const StepReport&, const Eigen::VectorXd& u)>;

StaticResult solve_static(const Model& model, const StaticLoads& loads,
                          const StaticOptions& options, const StepObserver& observer = {});

}  // namespace partita::fem
