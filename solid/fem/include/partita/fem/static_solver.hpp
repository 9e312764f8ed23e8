#pragma once
// Static equilibrium  f_int(u) = lambda f_ext,  u = lambda u_bar on prescribed DOFs, for load
// factors lambda = k / n, k = 1..n (load stepping), each solved by Newton's method
//   K_ff(u^i) du = -r_f(u^i),   u^{i+1} = u^i + alpha du,
// globalized by a watchdog (non-monotone) line search: full steps alpha = 1 as long as |r|
// falls sufficiently below its value at the last checkpoint within watchdog_steps steps;
// otherwise back to the checkpoint and one energy line search step there, alpha from
// R(alpha) = du . r(u + alpha du) (Bonet & Wood sec. 9.5.3; one interpolation, alpha in
// [0.1, 1]). A trial state with an inverted element halves alpha (up to max_backtracks times).
// Monotone tests (|r| or energy decrease at every step) were tried first: in beam bending the
// good full Newton step raises both, and they cut it (CSM1: 36 iterations instead of 7).
//
// Converged when |r_f| <= tolerance * max(|lambda f_ext,f|, |r_f at the step's start|), or
// (from the second iteration on) when |du| <= displacement_tolerance * |u|.
#include <Eigen/Core>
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
  int watchdog_steps = 5;  // full steps allowed without sufficient decrease of |r| (see .cpp)
  LinearSolverKind linear_solver = LinearSolverKind::automatic;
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
};

struct StaticResult {
  Eigen::VectorXd u;  // all DOFs, m
  std::vector<StepReport> steps;
  int symbolic_analyses = 0;
  int factorizations = 0;
  LinearSolverKind linear_solver = LinearSolverKind::automatic;
};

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
