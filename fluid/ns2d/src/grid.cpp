#include "partita/ns2d/grid.hpp"

#include <cmath>
#include <numbers>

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
  }
  return "?";
}

bool BoundaryConditions::pressure_singular() const {
  for (auto k : kind) {
    if (k == BoundaryKind::outflow) return false;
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
  if (e == BoundaryKind::inflow || s == BoundaryKind::inflow || n == BoundaryKind::inflow) {
    fail("`inflow` is supported on the west side only; put the inflow at x = x0");
  }
  if (w == BoundaryKind::outflow || s == BoundaryKind::outflow || n == BoundaryKind::outflow) {
    fail("`outflow` is supported on the east side only; put the outflow at x = x0 + lx");
  }
  if (w == BoundaryKind::inflow && e != BoundaryKind::outflow) {
    fail("an `inflow` needs an `outflow` on the east side, or mass cannot leave the domain");
  }
  if (w == BoundaryKind::inflow && !inflow) fail("west is `inflow` but no inflow profile is set");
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

MacLayout::MacLayout(Grid grid, BoundaryConditions bc)
    : grid_(std::move(grid)), bc_(std::move(bc)) {
  bc_.validate();
  nux_ = bc_.periodic_x() ? grid_.nx() : grid_.nx() + 1;
  nvy_ = bc_.periodic_y() ? grid_.ny() : grid_.ny() + 1;
}

bool MacLayout::u_dirichlet(int i) const {
  if (bc_.periodic_x()) return false;
  if (i == 0) return true;  // west is wall or inflow
  if (i == grid_.nx()) return bc_[Side::east] == BoundaryKind::wall;
  return false;
}

bool MacLayout::v_dirichlet(int j) const {
  if (bc_.periodic_y()) return false;
  return j == 0 || j == grid_.ny();  // south and north are walls
}

double MacLayout::u_boundary(int i, int j, double t) const {
  if (i == 0 && bc_[Side::west] == BoundaryKind::inflow) return bc_.inflow(grid_.yc(j), t);
  return 0.0;
}

double MacLayout::v_boundary(int, int, double) const { return 0.0; }

}  // namespace partita::ns2d
