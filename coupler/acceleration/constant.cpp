#include "constant.hpp"

#include <cassert>

#include "support.hpp"

namespace partita::coupler {

ConstantRelaxation::ConstantRelaxation(double omega, std::string name)
    : omega_(omega), name_(std::move(name)) {
  assert(omega > 0.0 && omega < 2.0);
  assert(name_ != "none" || omega == 1.0);
}

void ConstantRelaxation::initialize(const std::vector<FieldBlock>& blocks) {
  Acceleration::initialize(blocks);
  size_ = -1;
}

void ConstantRelaxation::start_window() {
  ++window_;
  iteration_ = 0;
}

Eigen::VectorXd ConstantRelaxation::accelerate(const Eigen::VectorXd& x_in,
                                               const Eigen::VectorXd& x_out) {
  detail::require_size(x_in, x_out, size_, name_);
  if (size_ < 0) {
    size_ = x_in.size();
    resolved_ = detail::resolve_blocks(blocks_, size_, name_);
  }
  detail::require_finite(x_in, x_out, resolved_, name_, window_, iteration_);
  ++iteration_;
  return x_in + omega_ * (x_out - x_in);
}

SavedState ConstantRelaxation::save() const {
  // Only the window count (for messages): constant relaxation has no memory.
  return {{"window", {static_cast<double>(window_)}}};
}

void ConstantRelaxation::load(const SavedState& state) {
  window_ = static_cast<int>(detail::saved_integer(state, "window", 0, 1LL << 31, name_));
  iteration_ = 0;
}

}  // namespace partita::coupler
