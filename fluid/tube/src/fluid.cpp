// Staggered finite-volume discretization of the quasi-1D tube flow; equations in fluid.hpp.
#include "partita/tube/fluid.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "partita/common/error.hpp"
#include "partita/interfaces/state.hpp"
#include "partita/tube/banded_lu.hpp"

namespace partita::tube {

double InletWaveform::operator()(double t) const {
  return mean + amplitude * std::sin(2.0 * std::numbers::pi * frequency * t);
}

namespace {

using Eigen::VectorXd;
using Triplets = std::vector<Eigen::Triplet<double>>;

// Face area Af_j as a weighted sum of cell areas: (cell, weight) pairs.
struct FaceWeights {
  int cell[2];
  double weight[2];
  int count;
};

FaceWeights face_weights(int j, int n) {
  if (j == 0) return {{0, 0}, {1.0, 0.0}, 1};
  if (j == n) return {{n - 1, 0}, {1.0, 0.0}, 1};
  return {{j - 1, j}, {0.5, 0.5}, 2};
}

double face_area(const VectorXd& area, int j, int n) {
  const FaceWeights w = face_weights(j, n);
  double a = 0.0;
  for (int k = 0; k < w.count; ++k) a += w.weight[k] * area[w.cell[k]];
  return a;
}

std::string join(const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(3);
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  return s.str();
}

}  // namespace

TubeFluid::TubeFluid(const FluidOptions& options)
    : opt_(options), n_(options.cells), dx_(options.length / options.cells) {
  if (n_ < 2 || !(opt_.length > 0.0)) {
    throw std::invalid_argument("TubeFluid: needs at least 2 cells and a positive length");
  }
  committed_.time = 0.0;
  committed_.area = VectorXd::Constant(n_, opt_.initial_area);
  committed_.velocity = VectorXd::Constant(n_ + 1, opt_.initial_velocity);
  committed_.pressure = VectorXd::Constant(n_, opt_.initial_pressure);
  committed_.outlet_pressure = opt_.outlet_pressure;
  pending_ = committed_;
}

std::vector<double> TubeFluid::cell_centres() const {
  std::vector<double> x(static_cast<std::size_t>(n_));
  for (int i = 0; i < n_; ++i) x[static_cast<std::size_t>(i)] = (i + 0.5) * dx_;
  return x;
}

Eigen::VectorXd TubeFluid::pack(const Eigen::VectorXd& velocity,
                                const Eigen::VectorXd& pressure) const {
  VectorXd x(2 * n_ + 1);
  x.head(n_ + 1) = velocity;
  x.tail(n_) = pressure;
  return x;
}

std::vector<int> TubeFluid::band_ordering() const {
  std::vector<int> order(static_cast<std::size_t>(2 * n_ + 1));
  for (int j = 0; j <= n_; ++j) order[static_cast<std::size_t>(velocity_index(j))] = 2 * j;
  for (int i = 0; i < n_; ++i) order[static_cast<std::size_t>(pressure_index(i))] = 2 * i + 1;
  return order;
}

double TubeFluid::outlet_pressure(double v_outlet) const {
  if (opt_.outlet == Outlet::fixed_pressure) return opt_.outlet_pressure;
  // W- = v - p/c constant in time at x = L.
  return committed_.outlet_pressure + opt_.outlet_wave_speed * (v_outlet - committed_.velocity[n_]);
}

double TubeFluid::outlet_pressure_slope() const {
  return opt_.outlet == Outlet::fixed_pressure ? 0.0 : opt_.outlet_wave_speed;
}

void TubeFluid::assemble(const Eigen::VectorXd& area, const Eigen::VectorXd& x, double dt,
                         Eigen::VectorXd& r, SparseMatrix* d_x, SparseMatrix* d_area) const {
  const int n = n_;
  const double t_new = committed_.time + dt;
  const VectorXd& area_old = committed_.area;
  const VectorXd& v_old = committed_.velocity;
  auto v = [&](int j) { return x[j]; };
  auto p = [&](int i) { return x[n + 1 + i]; };
  const int row_mass0 = n + 1;

  r.setZero(2 * n + 1);
  Triplets jx, ja;
  if (d_x) jx.reserve(static_cast<std::size_t>(14 * n + 8));
  if (d_area) ja.reserve(static_cast<std::size_t>(8 * n + 8));

  // d(row)/d(Af_j) * s, distributed over the cells that make up face j.
  auto add_face_area = [&](int row, int j, double s) {
    if (!d_area) return;
    const FaceWeights w = face_weights(j, n);
    for (int k = 0; k < w.count; ++k) ja.emplace_back(row, w.cell[k], s * w.weight[k]);
  };
  auto add_x = [&](int row, int col, double value) {
    if (d_x) jx.emplace_back(row, col, value);
  };
  // Adds sign * F_i (momentum flux at cell centre i) to `row`.
  auto add_flux = [&](int row, int i, double sign) {
    const double af_l = face_area(area, i, n), af_r = face_area(area, i + 1, n);
    const double qc = 0.5 * (af_l * v(i) + af_r * v(i + 1));
    const bool left = qc >= 0.0;
    const double vu = left ? v(i) : v(i + 1);
    r[row] += sign * qc * vu;
    add_x(row, velocity_index(i), sign * (0.5 * af_l * vu + (left ? qc : 0.0)));
    add_x(row, velocity_index(i + 1), sign * (0.5 * af_r * vu + (left ? 0.0 : qc)));
    add_face_area(row, i, sign * 0.5 * v(i) * vu);
    add_face_area(row, i + 1, sign * 0.5 * v(i + 1) * vu);
  };

  // Inlet: v_0 = v_in(t^{n+1}).
  r[0] = v(0) - opt_.inlet(t_new);
  add_x(0, velocity_index(0), 1.0);

  // Momentum on interior faces.
  for (int j = 1; j < n; ++j) {
    const double af = face_area(area, j, n), af_old = face_area(area_old, j, n);
    const double dp = p(j) - p(j - 1);
    r[j] = dx_ * (af * v(j) - af_old * v_old[j]) / dt + af * dp;
    add_x(j, velocity_index(j), dx_ * af / dt);
    add_x(j, pressure_index(j), af);
    add_x(j, pressure_index(j - 1), -af);
    add_face_area(j, j, dx_ * v(j) / dt + dp);
    add_flux(j, j, 1.0);
    add_flux(j, j - 1, -1.0);
  }

  // Outlet half cell [x_{N-1}, L].
  {
    const double af = face_area(area, n, n), af_old = face_area(area_old, n, n);
    const double vn = v(n), pl = outlet_pressure(vn);
    r[n] = 0.5 * dx_ * (af * vn - af_old * v_old[n]) / dt + af * vn * vn + af * (pl - p(n - 1));
    add_x(n, velocity_index(n), 0.5 * dx_ * af / dt + 2.0 * af * vn + af * outlet_pressure_slope());
    add_x(n, pressure_index(n - 1), -af);
    add_face_area(n, n, 0.5 * dx_ * vn / dt + vn * vn + pl - p(n - 1));
    add_flux(n, n - 1, -1.0);
  }

  // Mass in every cell.
  for (int i = 0; i < n; ++i) {
    const int row = row_mass0 + i;
    const double af_l = face_area(area, i, n), af_r = face_area(area, i + 1, n);
    r[row] = dx_ * (area[i] - area_old[i]) / dt + af_r * v(i + 1) - af_l * v(i);
    add_x(row, velocity_index(i + 1), af_r);
    add_x(row, velocity_index(i), -af_l);
    if (d_area) ja.emplace_back(row, i, dx_ / dt);
    add_face_area(row, i + 1, v(i + 1));
    add_face_area(row, i, -v(i));
  }

  if (d_x) {
    d_x->resize(2 * n + 1, 2 * n + 1);
    d_x->setFromTriplets(jx.begin(), jx.end());
  }
  if (d_area) {
    d_area->resize(2 * n + 1, n);
    d_area->setFromTriplets(ja.begin(), ja.end());
  }
}

double TubeFluid::residual_norm(const Eigen::VectorXd& r, const Eigen::VectorXd& area,
                                const Eigen::VectorXd& x, double dt) const {
  const double v_ref = std::max(x.head(n_ + 1).cwiseAbs().maxCoeff(),
                                std::abs(opt_.inlet.mean) + std::abs(opt_.inlet.amplitude));
  const double a_ref = area.maxCoeff();
  const double u = v_ref + dx_ / dt;  // m/s
  double norm = std::abs(r[0]) / u;
  for (int j = 1; j <= n_; ++j) norm = std::max(norm, std::abs(r[j]) / (a_ref * u * u));
  for (int i = 0; i < n_; ++i) norm = std::max(norm, std::abs(r[n_ + 1 + i]) / (a_ref * u));
  return norm;
}

const Eigen::VectorXd& TubeFluid::solve_window(const Eigen::VectorXd& area_new, double dt) {
  const double t0 = committed_.time;
  auto where = [&] {
    std::ostringstream s;
    s << "tube fluid, window [" << t0 << ", " << t0 + dt << "] s";
    return s.str();
  };
  if (area_new.size() != n_) {
    throw Error(where() + ": received " + std::to_string(area_new.size()) + " area values for " +
                std::to_string(n_) + " cells.");
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw Error(where() + ": the window size must be positive and finite.");
  }
  for (int i = 0; i < n_; ++i) {
    if (!(area_new[i] > 0.0) || !std::isfinite(area_new[i])) {
      std::ostringstream s;
      s << where() << ": the area at cell " << i << " (x = " << (i + 0.5) * dx_ << " m) is "
        << area_new[i]
        << " m^2; it must be positive and finite. Likely cause: the coupling iteration "
           "diverges (plain Gauss-Seidel on this tube needs relaxation, see "
           "docs/tube_stability.md).";
      throw NumericalError(s.str());
    }
  }

  const State& start = has_pending_ ? pending_ : committed_;
  VectorXd x = pack(start.velocity, start.pressure);
  VectorXd r, step;
  SparseMatrix jac;
  BandedLU lu;
  const std::vector<int> order = band_ordering();
  history_.clear();
  for (int it = 0;; ++it) {
    assemble(area_new, x, dt, r, &jac, nullptr);
    const double norm = residual_norm(r, area_new, x, dt);
    history_.push_back(norm);
    if (!std::isfinite(norm)) {
      throw NumericalError(where() + ": Newton produced a non-finite residual; scaled residuals: " +
                           join(history_) + ".");
    }
    if (norm <= opt_.newton_tolerance) break;
    if (it == opt_.newton_max_iterations) {
      throw NumericalError(where() + ": Newton did not reach the tolerance " +
                           std::to_string(opt_.newton_tolerance) + " in " + std::to_string(it) +
                           " iterations; scaled residuals: " + join(history_) +
                           ". Likely cause: a window too large for the area change, or a "
                           "tolerance below round-off.");
    }
    if (!lu.factorize(jac, order)) {
      throw NumericalError(
          where() + ": the Newton Jacobian is singular; scaled residuals: " + join(history_) + ".");
    }
    step = lu.solve(-r);
    x += step;
  }
  pending_.time = t0 + dt;
  pending_.area = area_new;
  pending_.velocity = x.head(n_ + 1);
  pending_.pressure = x.tail(n_);
  pending_.outlet_pressure = outlet_pressure(x[n_]);
  has_pending_ = true;
  return pending_.pressure;
}

void TubeFluid::commit() {
  if (!has_pending_) throw std::logic_error("TubeFluid::commit() without a solve_window()");
  committed_ = pending_;
  has_pending_ = false;
}

void TubeFluid::restore(const State& s) {
  if (s.area.size() != n_ || s.velocity.size() != n_ + 1 || s.pressure.size() != n_) {
    throw std::invalid_argument("TubeFluid::restore: state of a different grid");
  }
  committed_ = s;
  pending_ = s;
  has_pending_ = false;
}

namespace {
constexpr const char* kFluidStateFormat = "partita-tube-fluid state 1";
std::span<const double> span_of(const Eigen::VectorXd& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}
std::span<double> span_of(Eigen::VectorXd& v) { return {v.data(), static_cast<std::size_t>(v.size())}; }
}  // namespace

std::vector<std::uint8_t> TubeFluid::save_state(std::uint64_t window) const {
  StateWriter w;
  w.put(std::string(kFluidStateFormat));
  w.put(window);
  w.put(committed_.time);
  w.put(span_of(committed_.area));
  w.put(span_of(committed_.velocity));
  w.put(span_of(committed_.pressure));
  w.put(committed_.outlet_pressure);
  return w.bytes();
}

void TubeFluid::load_state(std::span<const std::uint8_t> blob, std::uint64_t window) {
  const std::string what = "tube fluid restart state";
  StateReader r(blob, what);
  const std::string format = r.get_string();
  if (format != kFluidStateFormat)
    throw Error(what + ": written as `" + format + "`, expected `" + kFluidStateFormat +
                "` (a checkpoint of another participant program or version)");
  const std::uint64_t saved = r.get_u64();
  if (saved != window)
    throw Error(what + ": saved at the start of window " + std::to_string(saved) +
                ", but the coupler restarts at window " + std::to_string(window) +
                " (a checkpoint file mixed up with another?)");
  State s;
  s.time = r.get_double();
  s.area.resize(n_);
  s.velocity.resize(n_ + 1);
  s.pressure.resize(n_);
  r.get_doubles(span_of(s.area));  // a run with another `cells` is refused here, naming sizes
  r.get_doubles(span_of(s.velocity));
  r.get_doubles(span_of(s.pressure));
  s.outlet_pressure = r.get_double();
  r.expect_end();
  restore(s);
}

}  // namespace partita::tube
