#pragma once
// Staggered (MAC) Cartesian grid for 2D incompressible flow (Harlow & Welch 1965,
// doi:10.1063/1.1761178).
//
//   cell (i,j), i = 0..nx-1, j = 0..ny-1: pressure p(i,j) at its centre (xc_i, yc_j)
//   x-face (i,j), i = 0..nx:               u(i,j) at (xf_i, yc_j)
//   y-face (i,j), j = 0..ny:               v(i,j) at (xc_i, yf_j)
//
// The grid is a tensor product: face coordinates xf (nx+1 values) and yf (ny+1 values) are
// stored, uniform or not. `stretched_faces` + `Grid::from_faces` build the grid used for bodies:
// a uniform block of spacing h around the body, geometric growth outside (docs/fluid_ns2d.md,
// "Stretched grid").
// The MAC operators take the spacings into account (operators.hpp); the immersed-boundary
// transfer needs uniform spacing under each point's kernel and refuses points elsewhere.
//
// Storage of fields: one Eigen vector per component, x fastest. With periodic x the face i = nx
// is face 0 and is not stored (likewise for v with periodic y), so every stored face is a
// distinct degree of freedom; MacLayout holds the counts and the index maps.
#include <array>
#include <functional>
#include <string>
#include <vector>

namespace partita::ns2d {

// One direction of a stretched grid: faces lo + k h cover at least [block_lo, block_hi]
// (k = 0..nb, nb = ceil((block_hi - block_lo)/h)); outside, spacings h q^k (k = 1, 2, ...),
// capped at max_spacing, with the count n the smallest that reaches the boundary at ratio
// `growth` and q <= growth then solved so the cells end exactly on it (q is slightly above
// `growth` only when a side is a few cells long). Lengths in m.
struct Stretch {
  double block_lo = 0.0, block_hi = 0.0;  // m, inside [origin, origin + length]
  double h = 0.0;                         // m, spacing in the block
  double growth = 1.05;                   // ratio of neighbouring spacings outside, >= 1
  double max_spacing = 0.0;               // m, >= h
};
// Face coordinates on [x0, x0 + length]; throws ConfigError naming `axis` on bad values.
std::vector<double> stretched_faces(double x0, double length, const Stretch& s,
                                    const std::string& axis);

class Grid {
 public:
  // Uniform grid of nx x ny cells on [x0, x0+lx] x [y0, y0+ly]; lengths in m.
  static Grid uniform(int nx, int ny, double x0, double y0, double lx, double ly);
  // Any tensor-product grid; face coordinates strictly increasing (throws ConfigError).
  static Grid from_faces(std::vector<double> xf, std::vector<double> yf);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double xf(int i) const { return xf_[static_cast<std::size_t>(i)]; }  // m, i = 0..nx
  double yf(int j) const { return yf_[static_cast<std::size_t>(j)]; }  // m, j = 0..ny
  double xc(int i) const { return 0.5 * (xf(i) + xf(i + 1)); }
  double yc(int j) const { return 0.5 * (yf(j) + yf(j + 1)); }
  double x0() const { return xf_.front(); }
  double y0() const { return yf_.front(); }
  double lx() const { return xf_.back() - xf_.front(); }
  double ly() const { return yf_.back() - yf_.front(); }
  // Uniform spacing, m (valid after require_uniform()).
  double dx() const { return lx() / nx_; }
  double dy() const { return ly() / ny_; }
  // Cell widths, m (i = 0..nx-1, j = 0..ny-1).
  double hx(int i) const { return xf(i + 1) - xf(i); }
  double hy(int j) const { return yf(j + 1) - yf(j); }
  double min_hx() const;
  double min_hy() const;
  double max_hx() const;
  double max_hy() const;
  bool is_uniform() const;
  // Throws partita::Error naming `what` when the spacing is not uniform.
  void require_uniform(const std::string& what) const;

 private:
  int nx_ = 0;
  int ny_ = 0;
  std::vector<double> xf_;
  std::vector<double> yf_;
};

enum class BoundaryKind {
  periodic,  // pairs with the opposite side
  wall,      // no-slip, no penetration; may slide tangentially with a given speed
  inflow,    // Dirichlet normal velocity from a profile (any side), zero tangential
  outflow,   // traction free (see docs/fluid_ns2d.md): p = 0, zero normal gradient of velocity
  // Pressure inlet (west side only): p Dirichlet (BoundaryConditions::inlet_pressure), zero
  // normal gradient of the normal velocity, zero tangential velocity (docs/fluid_ns2d.md).
  pressure_inlet,
};
enum class Side { west = 0, east = 1, south = 2, north = 3 };

std::string to_string(BoundaryKind k);

struct BoundaryConditions {
  std::array<BoundaryKind, 4> kind{BoundaryKind::wall, BoundaryKind::wall, BoundaryKind::wall,
                                   BoundaryKind::wall};
  // Tangential speed of each wall, m/s (v on west/east walls, u on south/north walls).
  std::array<double, 4> wall_speed{0.0, 0.0, 0.0, 0.0};
  // Normal velocity on an inflow side, m/s, as a function of the coordinate along the side (m:
  // y on west/east, x on south/north) and time (s), positive INTO the domain (u = -profile on
  // the east side, v = -profile on the north). `inflow` serves the west side (and any side
  // without its own entry in `inflows`); required for each `inflow` side.
  std::function<double(double s, double t)> inflow;
  std::array<std::function<double(double s, double t)>, 4> inflows;
  const std::function<double(double, double)>& profile(Side s) const {
    const auto& f = inflows[static_cast<std::size_t>(s)];
    return f ? f : inflow;
  }
  // Pressure inlet: the kinematic pressure p/rho (m^2/s^2) given on the side. Static: the
  // Dirichlet value of p. Total (inlet_total): p0/rho, and the Dirichlet value is
  // p0/rho - ubar^2/2 with ubar the mean normal velocity through the inlet at the start of the
  // step (lagged by one step; Solver::inlet_static_pressure).
  double inlet_pressure = 0.0;
  bool inlet_total = false;

  BoundaryKind operator[](Side s) const { return kind[static_cast<std::size_t>(s)]; }
  void set(Side s, BoundaryKind k) { kind[static_cast<std::size_t>(s)] = k; }
  bool periodic_x() const { return (*this)[Side::west] == BoundaryKind::periodic; }
  bool periodic_y() const { return (*this)[Side::south] == BoundaryKind::periodic; }
  bool pressure_inlet() const { return (*this)[Side::west] == BoundaryKind::pressure_inlet; }
  // True when the pressure is determined only up to a constant (no outflow or pressure inlet).
  bool pressure_singular() const;
  // Throws partita::ConfigError when the combination is not supported (periodic unpaired,
  // outflow not on the east, pressure inlet not on the west, inflow without outflow or
  // pressure inlet, missing profile).
  void validate() const;
};

// Parabolic channel profile of mean velocity ubar (m/s) on [s0, s0+h] with the time ramp of
// Turek & Hron (2006): factor (1 - cos(pi t / ramp))/2 for t < ramp, 1 afterwards; ramp <= 0
// means no ramp. u(s) = 1.5 ubar * 4 (s-s0)(h-(s-s0)) / h^2 (peak 1.5 ubar).
std::function<double(double, double)> parabolic_inflow(double ubar, double s0, double h,
                                                       double ramp);

// Uniform profile ubar (m/s) with the same ramp.
std::function<double(double, double)> uniform_inflow(double ubar, double ramp);

class MacLayout {
 public:
  MacLayout(Grid grid, BoundaryConditions bc);

  const Grid& grid() const { return grid_; }
  const BoundaryConditions& bc() const { return bc_; }
  int nx() const { return grid_.nx(); }
  int ny() const { return grid_.ny(); }

  // Stored faces per direction.
  int nux() const { return nux_; }  // nx (periodic x) or nx+1
  int nuy() const { return grid_.ny(); }
  int nvx() const { return grid_.nx(); }
  int nvy() const { return nvy_; }  // ny (periodic y) or ny+1
  int n_u() const { return nux_ * grid_.ny(); }
  int n_v() const { return grid_.nx() * nvy_; }
  int n_p() const { return grid_.nx() * grid_.ny(); }

  int u_index(int i, int j) const { return i + nux_ * j; }
  int v_index(int i, int j) const { return i + grid_.nx() * j; }
  int p_index(int i, int j) const { return i + grid_.nx() * j; }

  // Faces whose value is a boundary condition, not an unknown (walls, inflow; not the outflow
  // and pressure-inlet faces, whose half-cell volumes carry a momentum equation).
  bool u_dirichlet(int i) const;
  bool v_dirichlet(int j) const;
  // Prescribed value of such a face at time t, m/s.
  double u_boundary(int i, int j, double t) const;
  double v_boundary(int i, int j, double t) const;

 private:
  Grid grid_;
  BoundaryConditions bc_;
  int nux_;
  int nvy_;
};

}  // namespace partita::ns2d
