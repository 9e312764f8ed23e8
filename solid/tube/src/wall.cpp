// Tube law and thin ring; equations in wall.hpp.
#include "partita/tube/wall.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "partita/common/error.hpp"
#include "partita/interfaces/state.hpp"

namespace partita::tube {

using Eigen::VectorXd;

double TubeLawOptions::wave_speed_squared() const {
  return young_modulus * wall_thickness / (2.0 * fluid_density * r0);
}

double RingOptions::natural_frequency() const {
  return std::sqrt(young_modulus / (wall_density * r0 * r0));
}

TubeLaw::TubeLaw(const TubeLawOptions& options, int cells)
    : opt_(options),
      a0_(std::numbers::pi * options.r0 * options.r0),
      c2_(options.wave_speed_squared()),
      committed_(VectorXd::Constant(cells, a0_)),
      pending_(committed_) {
  if (!(2.0 * c2_ > opt_.p0)) {
    throw std::invalid_argument("TubeLaw: p0 must lie below 2 c^2");
  }
}

double TubeLaw::area_of(double p, int cell) const {
  if (!(p < 2.0 * c2_)) {
    std::ostringstream s;
    s << "pressure exceeds the tube law's range: p = " << p << " m^2/s^2";
    if (cell >= 0) s << " at cell " << cell;
    s << " is not below 2 c^2 = " << 2.0 * c2_
      << " m^2/s^2 (c^2 = E h / (2 rho r0)), where the law's area is unbounded. Likely cause: "
         "the coupling iteration diverges (relax it, see docs/tube_stability.md) or the wall is "
         "too soft for this flow (raise young_modulus or wall_thickness).";
    throw NumericalError(s.str());
  }
  const double ratio = (opt_.p0 - 2.0 * c2_) / (p - 2.0 * c2_);
  return a0_ * ratio * ratio;
}

double TubeLaw::slope_of(double p, int cell) const {
  return 2.0 * area_of(p, cell) / (2.0 * c2_ - p);
}

const Eigen::VectorXd& TubeLaw::solve_window(const Eigen::VectorXd& pressure, double) {
  if (pressure.size() != committed_.size()) {
    throw Error("tube law: received " + std::to_string(pressure.size()) + " pressure values for " +
                std::to_string(committed_.size()) + " cells.");
  }
  for (int i = 0; i < pressure.size(); ++i) pending_[i] = area_of(pressure[i], i);
  return pending_;
}

Ring::Ring(const RingOptions& options, int cells) : opt_(options) {
  committed_.radius = VectorXd::Constant(cells, opt_.r0);
  committed_.velocity = VectorXd::Zero(cells);
  pending_ = checkpoint_ = committed_;
  area_ = std::numbers::pi * committed_.radius.array().square();
  pending_area_ = area_;
}

void Ring::set_state(const State& s) {
  if (s.radius.size() != cells() || s.velocity.size() != cells()) {
    throw std::invalid_argument("Ring::set_state: state of a different grid");
  }
  committed_ = pending_ = checkpoint_ = s;
  area_ = std::numbers::pi * committed_.radius.array().square();
}

const Eigen::VectorXd& Ring::solve_window(const Eigen::VectorXd& pressure, double dt) {
  if (pressure.size() != cells()) {
    throw Error("ring wall: received " + std::to_string(pressure.size()) + " pressure values for " +
                std::to_string(cells()) + " cells.");
  }
  const double m = opt_.wall_density * opt_.wall_thickness;                         // kg/m^2
  const double k = opt_.young_modulus * opt_.wall_thickness / (opt_.r0 * opt_.r0);  // Pa/m
  // (m/dt^2 + k) r^{n+1} = m (r^n/dt^2 + w^n/dt) + k r0 + rho_f (p - p0)
  for (int i = 0; i < cells(); ++i) {
    const double r_old = committed_.radius[i], w_old = committed_.velocity[i];
    const double load = opt_.fluid_density * (pressure[i] - opt_.p0);
    const double r =
        (m * (r_old / (dt * dt) + w_old / dt) + k * opt_.r0 + load) / (m / (dt * dt) + k);
    if (!(r > 0.0) || !std::isfinite(r)) {
      std::ostringstream s;
      s << "ring wall: the radius at cell " << i << " became " << r
        << " m under p = " << pressure[i]
        << " m^2/s^2; the wall has collapsed. Likely cause: the coupling "
        << "iteration diverges (relax it, see docs/tube_stability.md).";
      throw NumericalError(s.str());
    }
    pending_.radius[i] = r;
    pending_.velocity[i] = (r - r_old) / dt;
    pending_area_[i] = std::numbers::pi * r * r;
  }
  return pending_area_;
}

void Ring::commit() {
  committed_ = pending_;
  area_ = pending_area_;
}

std::unique_ptr<WallModel> make_wall(const WallSettings& s) {
  if (s.kind == WallKind::ring) return std::make_unique<Ring>(s.ring, s.cells);
  return std::make_unique<TubeLaw>(s.tube_law, s.cells);
}

namespace {
std::span<const double> span_of(const VectorXd& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}
std::span<double> span_of(VectorXd& v) { return {v.data(), static_cast<std::size_t>(v.size())}; }
}  // namespace

std::vector<std::uint8_t> WallModel::save_state(std::uint64_t window) const {
  StateWriter w;
  w.put(std::string(state_format()));
  w.put(window);
  write_state(w);
  return w.bytes();
}

void WallModel::load_state(std::span<const std::uint8_t> blob, std::uint64_t window) {
  const std::string what = "tube wall restart state";
  StateReader r(blob, what);
  const std::string format = r.get_string();
  if (format != state_format())
    throw Error(what + ": written as `" + format + "`, expected `" + state_format() +
                "` (a checkpoint of another wall model, participant program or version)");
  const std::uint64_t saved = r.get_u64();
  if (saved != window)
    throw Error(what + ": saved at the start of window " + std::to_string(saved) +
                ", but the coupler restarts at window " + std::to_string(window) +
                " (a checkpoint file mixed up with another?)");
  read_state(r);
  r.expect_end();
}

// The tube law has no memory: the committed area is saved so area() is restored too.
void TubeLaw::write_state(StateWriter& w) const { w.put(span_of(committed_)); }
void TubeLaw::read_state(StateReader& r) {
  VectorXd a(committed_.size());
  r.get_doubles(span_of(a));
  committed_ = a;
  pending_ = a;
}

// The area is saved, not recomputed from the radius: pi r^2 evaluated as in set_state() can
// differ in the last bit from the (pi r) r of solve_window(), and bitwise is the contract.
void Ring::write_state(StateWriter& w) const {
  w.put(span_of(committed_.radius));
  w.put(span_of(committed_.velocity));
  w.put(span_of(area_));
}
void Ring::read_state(StateReader& r) {
  State s;
  s.radius.resize(cells());
  s.velocity.resize(cells());
  VectorXd a(cells());
  r.get_doubles(span_of(s.radius));
  r.get_doubles(span_of(s.velocity));
  r.get_doubles(span_of(a));
  committed_ = pending_ = checkpoint_ = s;
  area_ = pending_area_ = a;
}

}  // namespace partita::tube
