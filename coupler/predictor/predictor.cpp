#include "coupler/predictor/predictor.hpp"

#include <cassert>

namespace partita::coupler {

void Predictor::push(const Eigen::VectorXd& converged) {
  history_.push_front(converged);
  if (history_.size() > 2) history_.pop_back();
}

Eigen::VectorXd Predictor::predict() const {
  assert(!history_.empty());
  if (kind_ == PredictorKind::Linear && history_.size() == 2) {
    return 2.0 * history_[0] - history_[1];
  }
  return history_[0];
}

}  // namespace partita::coupler
