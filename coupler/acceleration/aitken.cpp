#include "aitken.hpp"

#include <cassert>
#include <cmath>

#include "support.hpp"

namespace partita::coupler {

AitkenRelaxation::AitkenRelaxation(const AitkenOptions& options) : opt_(options) {
  assert(opt_.initial_relaxation > 0.0 && opt_.initial_relaxation <= 1.0);
  assert(opt_.min_relaxation >= 0.0 && opt_.min_relaxation <= opt_.max_relaxation);
}

void AitkenRelaxation::initialize(const std::vector<FieldBlock>& blocks) {
  Acceleration::initialize(blocks);
  size_ = -1;
}

void AitkenRelaxation::start_window() {
  ++window_;
  iteration_ = 0;
  r_prev_.resize(0);
}

double AitkenRelaxation::bounded(double omega) {
  const double sign = std::signbit(omega) ? -1.0 : 1.0;
  const double magnitude = std::abs(omega);
  if (magnitude < opt_.min_relaxation) {
    ++clipped_;
    return sign * opt_.min_relaxation;
  }
  if (magnitude > opt_.max_relaxation) {
    ++clipped_;
    return sign * opt_.max_relaxation;
  }
  return omega;
}

Eigen::VectorXd AitkenRelaxation::accelerate(const Eigen::VectorXd& x_in,
                                             const Eigen::VectorXd& x_out) {
  detail::require_size(x_in, x_out, size_, name());
  if (size_ < 0) {
    size_ = x_in.size();
    resolved_ = detail::resolve_blocks(blocks_, size_, name());
  }
  detail::require_finite(x_in, x_out, resolved_, name(), window_, iteration_);
  Eigen::VectorXd r = x_out - x_in;
  if (iteration_ == 0 || r_prev_.size() == 0) {
    const bool reuse = opt_.reuse_last && std::isfinite(omega_last_window_);
    omega_ = reuse ? omega_last_window_ : opt_.initial_relaxation;
  } else {
    const Eigen::VectorXd dr = r - r_prev_;
    const double denominator = dr.squaredNorm();
    if (denominator > 0.0) omega_ = bounded(-omega_ * r_prev_.dot(dr) / denominator);
  }
  r_prev_ = r;
  ++iteration_;
  return x_in + omega_ * r;
}

void AitkenRelaxation::end_window() {
  if (std::isfinite(omega_)) omega_last_window_ = omega_;
}

SavedState AitkenRelaxation::save() const {
  return {{"omega", {omega_}},
          {"omega_last_window", {omega_last_window_}},
          {"window", {static_cast<double>(window_)}},
          {"safeguard_activations", {static_cast<double>(clipped_)}}};
}

void AitkenRelaxation::load(const SavedState& state) {
  const std::string n = name();
  omega_ = detail::saved_entry(state, "omega", 1, n)[0];
  omega_last_window_ = detail::saved_entry(state, "omega_last_window", 1, n)[0];
  window_ = static_cast<int>(detail::saved_integer(state, "window", 0, 1LL << 31, n));
  clipped_ = static_cast<int>(detail::saved_integer(state, "safeguard_activations", 0, 1LL << 31, n));
  iteration_ = 0;
  r_prev_.resize(0);
}

}  // namespace partita::coupler
