#pragma once
// Aitken dynamic relaxation (Kuttler & Wall 2008, doi:10.1007/s00466-008-0255-5):
//
//   x^{k+1} = x^k + omega_k r^k,   r^k = H(x^k) - x^k,
//   omega_0 = initial_relaxation (or the last window's final omega, see reuse_last),
//   omega_k = -omega_{k-1} (r^{k-1})^T (r^k - r^{k-1}) / |r^k - r^{k-1}|^2,   k >= 1.
//
// Why it works. Since x^k - x^{k-1} = omega_{k-1} r^{k-1}, on a linear map H(x) = A x + b with
// B = I - A:  r^k - r^{k-1} = -omega_{k-1} B r^{k-1}, and the update reduces to
//   omega_k = (r^{k-1})^T B r^{k-1} / |B r^{k-1}|^2,
// the step length that minimizes |r^{k-1} - omega B r^{k-1}| (a one-dimensional minimal-residual
// step, applied one iteration late). In one dimension B = 1 - a is a number and omega_k = 1/(1-a)
// exactly: Aitken is the secant method, and x^2 is the fixed point for any x^0 (two calls).
//
// Safeguard. For a non-normal or indefinite B the quotient above can be ~0 (r^{k-1} nearly
// B-orthogonal to itself) or negative. A near-zero omega_k makes x^{k+1} ~ x^k, hence
// r^{k+1} ~ r^k and omega_{k+1} ~ omega_k ~ 0: the iteration stalls for good. A huge omega (the
// denominator |r^k - r^{k-1}|^2 dominated by solver noise near convergence) throws the iterate
// away. So |omega_k| is bounded into [min_relaxation, max_relaxation], keeping its sign. The
// cost: (i) a map whose stable relaxation is below min_relaxation (|1 - lambda| > 2 /
// min_relaxation, an extreme added-mass ratio) can no longer be stabilized; (ii) a slowly
// contracting map with lambda in (1 - 1/max_relaxation, 1) loses the exact secant step and
// converges linearly with rate 1 - max_relaxation (1 - lambda); (iii) a clipped step is not the
// minimal-residual step, so an iteration or two can be lost when the bound is active.
// When r^k = r^{k-1} exactly (the secant is 0/0) omega_{k-1} is kept.
#include <limits>
#include <string>

#include "acceleration.hpp"

namespace partita::coupler {

struct AitkenOptions {
  double initial_relaxation = 0.5;
  // Bounds on |omega_k|; min = 0 and max = infinity give the unsafeguarded method of the paper
  // (tests only: the case-file reader requires min > 0).
  double min_relaxation = 1e-3;
  double max_relaxation = 2.0;
  // Start each window with the previous window's final omega instead of initial_relaxation.
  bool reuse_last = false;
};

class AitkenRelaxation final : public Acceleration {
 public:
  explicit AitkenRelaxation(const AitkenOptions& options);
  void initialize(const std::vector<FieldBlock>& blocks) override;
  void start_window() override;
  Eigen::VectorXd accelerate(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out) override;
  void end_window() override;
  double relaxation() const override { return omega_; }
  std::string name() const override { return "aitken"; }
  // omega (reported until the next accelerate()), the last window's final omega (reuse_last),
  // the window and safeguard counters.
  SavedState save() const override;
  void load(const SavedState& state) override;
  // How often the safeguard changed omega since the start (for logs and tests).
  int safeguard_activations() const { return clipped_; }

 private:
  double bounded(double omega);

  AitkenOptions opt_;
  std::vector<FieldBlock> resolved_;
  Eigen::Index size_ = -1;
  Eigen::VectorXd r_prev_;
  double omega_ = std::numeric_limits<double>::quiet_NaN();
  double omega_last_window_ = std::numeric_limits<double>::quiet_NaN();
  int window_ = 0;
  int iteration_ = 0;
  int clipped_ = 0;
};

}  // namespace partita::coupler
