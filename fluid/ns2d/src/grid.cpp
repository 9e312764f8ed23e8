#include "partita/ns2d/grid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "partita/common/error.hpp"

namespace partita::ns2d {

Grid Grid::uniform(int nx, int ny, double x0, double y0, double lx, double ly) {
  if (nx < 2 || ny < 2 || !(lx > 0.0) || !(ly > 0.0)) {
    throw ConfigError("ns2d grid: need at least 2 x 2 cells and positive lengths, got " +
                      std::to_string(nx) + " x " + std::to_string(ny) + " cells on " +
                      std::to_string(lx) + " x " + std::to_string(ly) + " m");
  }
  Grid g;
  g.nx_ = nx;
  g.ny_ = ny;
  g.xf_.resize(static_cast<std::size_t>(nx) + 1);
  g.yf_.resize(static_cast<std::size_t>(ny) + 1);
  for (int i = 0; i <= nx; ++i) g.xf_[static_cast<std::size_t>(i)] = x0 + lx * i / nx;
  for (int j = 0; j <= ny; ++j) g.yf_[static_cast<std::size_t>(j)] = y0 + ly * j / ny;
  return g;
}

Grid Grid::from_faces(std::vector<double> xf, std::vector<double> yf) {
  auto check = [](const std::vector<double>& f, const char* axis) {
    if (f.size() < 3) {
      throw ConfigError(std::string("ns2d grid: need at least 2 cells along ") + axis);
    }
    for (std::size_t k = 1; k < f.size(); ++k) {
      if (!(f[k] > f[k - 1])) {
        std::ostringstream os;
        os << "ns2d grid: " << axis << " face coordinates must increase strictly, but face " << k
           << " is at " << f[k] << " m after " << f[k - 1] << " m";
        throw ConfigError(os.str());
      }
    }
  };
  check(xf, "x");
  check(yf, "y");
  Grid g;
  g.nx_ = static_cast<int>(xf.size()) - 1;
  g.ny_ = static_cast<int>(yf.size()) - 1;
  g.xf_ = std::move(xf);
  g.yf_ = std::move(yf);
  return g;
}

namespace {

// Sum of n spacings h min(q^k, cap), k = 1..n.
double geometric_sum(double h, double q, double cap, int n) {
  double s = 0.0;
  double f = 1.0;
  for (int k = 1; k <= n; ++k) {
    f *= q;
    s += h * std::min(f, cap);
  }
  return s;
}

// Spacings (k = 1..n) growing away from the block that fill exactly `length` m.
std::vector<double> growing_spacings(double length, double h, double growth, double cap) {
  std::vector<double> out;
  if (length <= 1e-12 * h) return out;
  int n = 1;
  while (geometric_sum(h, growth, cap, n) < length) ++n;
  if (n * h > length) n = std::max(1, static_cast<int>(std::floor(length / h)));
  // Ratio q with geometric_sum(q) = length: the sum increases with q; bisection.
  double lo = 0.5, hi = std::max(growth, 1.0) * 2.0;
  while (geometric_sum(h, hi, cap, n) < length) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (geometric_sum(h, mid, cap, n) < length ? lo : hi) = mid;
  }
  const double q = 0.5 * (lo + hi);
  double f = 1.0;
  for (int k = 1; k <= n; ++k) {
    f *= q;
    out.push_back(h * std::min(f, cap));
  }
  // Round-off: the last spacing absorbs the remainder so the faces end on the boundary.
  double sum = 0.0;
  for (double d : out) sum += d;
  out.back() += length - sum;
  return out;
}

}  // namespace

std::vector<double> stretched_faces(double x0, double length, const Stretch& s,
                                    const std::string& axis) {
  const double x1 = x0 + length;
  auto fail = [&](const std::string& m) {
    throw ConfigError("ns2d stretched grid, " + axis + ": " + m);
  };
  if (!(s.h > 0.0)) fail("the block spacing must be positive");
  if (!(s.growth >= 1.0 && s.growth <= 1.5)) {
    fail("growth " + std::to_string(s.growth) +
         " is outside [1, 1.5]; a larger ratio makes the operators' local truncation error O(1)");
  }
  if (!(s.max_spacing >= s.h)) fail("max_spacing must be at least the block spacing");
  if (!(s.block_lo >= x0 && s.block_hi > s.block_lo && s.block_hi <= x1)) {
    std::ostringstream os;
    os << "the block [" << s.block_lo << ", " << s.block_hi << "] m must lie inside the domain ["
       << x0 << ", " << x1 << "] m with block_lo < block_hi";
    fail(os.str());
  }
  const int nb = static_cast<int>(std::ceil((s.block_hi - s.block_lo) / s.h - 1e-9));
  const double hi = s.block_lo + nb * s.h;
  if (hi > x1 + 1e-9 * s.h) {
    std::ostringstream os;
    os << "the block from " << s.block_lo << " m with " << nb << " cells of " << s.h
       << " m ends at " << hi << " m, beyond the domain end " << x1
       << " m; move block_lo down or choose a spacing that divides the block";
    fail(os.str());
  }
  const double cap = s.max_spacing / s.h;
  const auto left = growing_spacings(s.block_lo - x0, s.h, s.growth, cap);
  const auto right = growing_spacings(x1 - std::min(hi, x1), s.h, s.growth, cap);
  std::vector<double> f;
  f.push_back(x0);
  double x = x0;
  for (auto it = left.rbegin(); it != left.rend(); ++it) {
    x += *it;
    f.push_back(x);
  }
  f.back() = s.block_lo;
  if (left.empty()) f.back() = x0;
  for (int k = 1; k <= nb; ++k) f.push_back(s.block_lo + k * s.h);
  if (hi > x1) f.back() = x1;
  x = f.back();
  for (double d : right) {
    x += d;
    f.push_back(x);
  }
  if (!right.empty()) f.back() = x1;
  return f;
}

double Grid::min_hx() const {
  double m = hx(0);
  for (int i = 1; i < nx_; ++i) m = std::min(m, hx(i));
  return m;
}
double Grid::min_hy() const {
  double m = hy(0);
  for (int j = 1; j < ny_; ++j) m = std::min(m, hy(j));
  return m;
}
double Grid::max_hx() const {
  double m = hx(0);
  for (int i = 1; i < nx_; ++i) m = std::max(m, hx(i));
  return m;
}
double Grid::max_hy() const {
  double m = hy(0);
  for (int j = 1; j < ny_; ++j) m = std::max(m, hy(j));
  return m;
}

bool Grid::is_uniform() const {
  const double hx = dx();
  const double hy = dy();
  for (int i = 0; i < nx_; ++i) {
    if (std::abs(xf(i + 1) - xf(i) - hx) > 1e-12 * hx) return false;
  }
  for (int j = 0; j < ny_; ++j) {
    if (std::abs(yf(j + 1) - yf(j) - hy) > 1e-12 * hy) return false;
  }
  return true;
}

void Grid::require_uniform(const std::string& what) const {
  if (!is_uniform()) {
    throw Error("ns2d: " + what + " supports only uniformly spaced grids so far");
  }
}

std::string to_string(BoundaryKind k) {
  switch (k) {
    case BoundaryKind::periodic:
      return "periodic";
    case BoundaryKind::wall:
      return "wall";
    case BoundaryKind::inflow:
      return "inflow";
    case BoundaryKind::outflow:
      return "outflow";
    case BoundaryKind::pressure_inlet:
      return "pressure-inlet";
  }
  return "?";
}

bool BoundaryConditions::pressure_singular() const {
  for (auto k : kind) {
    if (k == BoundaryKind::outflow || k == BoundaryKind::pressure_inlet) return false;
  }
  return true;
}

void BoundaryConditions::validate() const {
  const auto w = (*this)[Side::west];
  const auto e = (*this)[Side::east];
  const auto s = (*this)[Side::south];
  const auto n = (*this)[Side::north];
  auto fail = [](const std::string& m) { throw ConfigError("ns2d boundary conditions: " + m); };
  if ((w == BoundaryKind::periodic) != (e == BoundaryKind::periodic)) {
    fail("west and east must both be `periodic` or neither (west = `" + to_string(w) +
         "`, east = `" + to_string(e) + "`)");
  }
  if ((s == BoundaryKind::periodic) != (n == BoundaryKind::periodic)) {
    fail("south and north must both be `periodic` or neither (south = `" + to_string(s) +
         "`, north = `" + to_string(n) + "`)");
  }
  if (w == BoundaryKind::outflow || s == BoundaryKind::outflow || n == BoundaryKind::outflow) {
    fail("`outflow` is supported on the east side only; put the outflow at x = x0 + lx");
  }
  if (e == BoundaryKind::pressure_inlet || s == BoundaryKind::pressure_inlet ||
      n == BoundaryKind::pressure_inlet) {
    fail("`pressure-inlet` is supported on the west side only; put the inlet at x = x0");
  }
  if (w == BoundaryKind::pressure_inlet &&
      std::none_of(kind.begin(), kind.end(), [](BoundaryKind k) {
        return k == BoundaryKind::outflow || k == BoundaryKind::inflow;
      })) {
    fail("a `pressure-inlet` needs an `outflow` or an `inflow` on another side, or no fluid can "
         "pass");
  }
  if (w == BoundaryKind::pressure_inlet && !std::isfinite(inlet_pressure)) {
    fail("the pressure inlet's pressure must be finite");
  }
  const char* names[4] = {"west", "east", "south", "north"};
  for (std::size_t k = 0; k < 4; ++k) {
    if (kind[k] != BoundaryKind::inflow) continue;
    if (e != BoundaryKind::outflow && w != BoundaryKind::pressure_inlet) {
      fail(std::string("an `inflow` (") + names[k] + ") needs an `outflow` on the east side or a "
           "`pressure-inlet` on the west, or mass cannot leave the domain");
    }
    if (!profile(static_cast<Side>(k))) {
      fail(std::string(names[k]) + " is `inflow` but no inflow profile is set");
    }
  }
}

std::function<double(double, double)> parabolic_inflow(double ubar, double s0, double h,
                                                       double ramp) {
  return [=](double s, double t) {
    const double r = s - s0;
    double f = 1.0;
    if (ramp > 0.0 && t < ramp) f = 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp));
    return f * 1.5 * ubar * 4.0 * r * (h - r) / (h * h);
  };
}

std::function<double(double, double)> uniform_inflow(double ubar, double ramp) {
  return [=](double, double t) {
    double f = 1.0;
    if (ramp > 0.0 && t < ramp) f = 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp));
    return f * ubar;
  };
}

MacLayout::MacLayout(Grid grid, BoundaryConditions bc)
    : grid_(std::move(grid)), bc_(std::move(bc)) {
  bc_.validate();
  nux_ = bc_.periodic_x() ? grid_.nx() : grid_.nx() + 1;
  nvy_ = bc_.periodic_y() ? grid_.ny() : grid_.ny() + 1;
}

bool MacLayout::u_dirichlet(int i) const {
  if (bc_.periodic_x()) return false;
  if (i == 0) return !bc_.pressure_inlet();  // west is wall or inflow, or a free inlet face
  if (i == grid_.nx()) return bc_[Side::east] != BoundaryKind::outflow;  // wall or inflow
  return false;
}

bool MacLayout::v_dirichlet(int j) const {
  if (bc_.periodic_y()) return false;
  return j == 0 || j == grid_.ny();  // south and north are walls
}

double MacLayout::u_boundary(int i, int j, double t) const {
  if (i == 0 && bc_[Side::west] == BoundaryKind::inflow) {
    return bc_.profile(Side::west)(grid_.yc(j), t);
  }
  if (i == grid_.nx() && bc_[Side::east] == BoundaryKind::inflow) {
    return -bc_.profile(Side::east)(grid_.yc(j), t);  // inward is -x
  }
  return 0.0;
}

double MacLayout::v_boundary(int i, int j, double t) const {
  if (j == 0 && bc_[Side::south] == BoundaryKind::inflow) {
    return bc_.profile(Side::south)(grid_.xc(i), t);
  }
  if (j == grid_.ny() && bc_[Side::north] == BoundaryKind::inflow) {
    return -bc_.profile(Side::north)(grid_.xc(i), t);  // inward is -y
  }
  return 0.0;
}

}  // namespace partita::ns2d
