#pragma once
// Predictor of the iterated interface vector at the start of a window, from the converged
// values of past windows:  constant  x~^{n+1} = x^n;  linear  x~^{n+1} = 2 x^n - x^{n-1}
// (second-order extrapolation in time; falls back to constant until two windows exist).
#include <Eigen/Dense>
#include <deque>
#include <vector>

#include "coupler/config/case_spec.hpp"

namespace partita::coupler {

class Predictor {
 public:
  explicit Predictor(PredictorKind kind) : kind_(kind) {}
  void push(const Eigen::VectorXd& converged);  // after each accepted window
  Eigen::VectorXd predict() const;              // requires at least one push
  void reset() { history_.clear(); }
  // Restart: the converged vectors it predicts from, newest first (at most 2).
  std::vector<Eigen::VectorXd> history() const { return {history_.begin(), history_.end()}; }
  void restore(const std::vector<Eigen::VectorXd>& newest_first) {
    history_.assign(newest_first.begin(), newest_first.end());
    while (history_.size() > 2) history_.pop_back();
  }

 private:
  PredictorKind kind_;
  std::deque<Eigen::VectorXd> history_;  // newest first, at most 2
};

}  // namespace partita::coupler
