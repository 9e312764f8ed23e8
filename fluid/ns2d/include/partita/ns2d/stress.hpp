#pragma once
// The fluid's Cauchy stress at any point of a MAC field, and the geometry of a closed outline of
// Lagrangian points, for the traction a velocity-coupled body hands to a solid
// (participant.hpp, `traction = "stress"`; docs/fluid_ns2d.md, "Participant modes").
//
//   sigma = -P I + mu (grad u + grad u^T),   P = rho p (Pa; p the solver's kinematic pressure,
//   m^2/s^2), mu = rho nu (Pa s).
// p is bilinear between the cell centres, u between its x-face positions (xf_i, yc_j) and v
// between (xc_i, yf_j); the velocity gradient is the central difference of those bilinear
// interpolants over +-h (h the local cell width at the point), second order for a smooth field on
// the uniform block the bodies sit in. Outside the outermost sample rows the interpolant is held
// constant (no extrapolation: a probe there is far from any body anyway).
#include <array>
#include <vector>

#include "partita/ns2d/grid.hpp"
#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {

class StressSampler {
 public:
  explicit StressSampler(const MacLayout& layout) : layout_(layout) {}
  // {sigma_xx, sigma_xy, sigma_yy} in Pa at (x, y) m, for fluid density rho (kg/m^3) and
  // kinematic viscosity nu (m^2/s).
  std::array<double, 3> stress(const Vec& u, const Vec& v, const Vec& p, double rho, double nu,
                               double x, double y) const;
  double velocity_u(const Vec& u, double x, double y) const;  // m/s, bilinear
  double velocity_v(const Vec& v, double x, double y) const;
  double pressure(const Vec& p, double x, double y) const;    // kinematic, m^2/s^2

 private:
  const MacLayout& layout_;
};

// Closed outline of n >= 3 points (point-major x, y), either orientation: the outward unit
// normal at each point, perpendicular to the chord X_{k+1} - X_{k-1} (the outward side from the
// sign of the polygon's area), point-major; and each point's arc-length weight, half the two
// chords beside it (m): sum_k w_k is the polygon's perimeter. Throw partita::Error when two
// neighbours coincide or the points enclose no area.
std::vector<double> outline_normals(const std::vector<double>& xy);
std::vector<double> outline_weights(const std::vector<double>& xy);

}  // namespace partita::ns2d
