#pragma once
// Immersed boundaries: Lagrangian points that exchange velocity and force with the MAC grid
// through a regularized delta function delta_h(x) = phi(x/hx) phi(y/hy) / (hx hy).
//
// Kernels phi (r in grid spacings):
//   roma3   Roma, Peskin & Berger 1999, doi:10.1006/jcph.1999.6293: support 3 cells,
//           sum_j phi(r-j) = 1 and sum_j (r-j) phi(r-j) = 0 for every shift r.
//   peskin4 Peskin 2002, doi:10.1017/S0962492902000077, sec. 6: support 4 cells, the same
//           two moment conditions plus the even-odd condition.
// Both moment conditions make spreading conserve the total force and the total torque exactly
// (on a uniform grid, for points whose stencil lies inside the domain).
//
// Interpolation (consistent, velocities): U_k = sum_faces u_f phi phi          (= J u)
// Spreading (conservative, forces):      f_f = sum_k F_k phi phi dV_k/(hx hy)  (= S F)
// so S = (hx hy)^-1 J^T W with W = diag(dV_k): <S F, u>_grid = <F, J u>_points with grid
// weights hx hy and point weights dV_k (m^2 in 2D: arc length times h for a surface point).
// On a stretched grid every kernel must sit where the spacing is uniform (the cells it touches
// and one more each side, so the faces' control volumes there are hx hy); hx, hy are then the
// local spacings, and the Transfer constructor refuses a point anywhere else.
#include <Eigen/Dense>
#include <array>
#include <string>

#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {

enum class DeltaKernel { roma3, peskin4 };

double delta_kernel(DeltaKernel k, double r);                 // phi(r), dimensionless
double kernel_half_width(DeltaKernel k);                      // 1.5 or 2 grid spacings
DeltaKernel delta_kernel_from_name(const std::string& name);  // "roma3" | "peskin4"

struct LagrangianPoints {
  std::vector<double> x, y;  // m
  std::vector<double> dv;    // m^2, the volume (area per unit depth) each point represents
  std::size_t size() const { return x.size(); }
};

// Points on a circle of radius r (m) about (cx, cy), spaced about `spacing` (m); dV = arc
// length x spacing (Uhlmann 2005, doi:10.1016/j.jcp.2005.03.017, sec. 2.2, in 2D).
LagrangianPoints circle_points(double cx, double cy, double r, double spacing);

// Points on a closed counter-clockwise polyline (vertices in m), resampled at equal arc length
// about `spacing` (m); dV = arc length per point x thickness (m), and each point is then moved
// `inward` metres along the inward normal (retraction, Breugem 2012,
// doi:10.1016/j.jcp.2012.02.026).
LagrangianPoints curve_points(const std::vector<std::array<double, 2>>& polyline, double spacing,
                              double thickness, double inward);

// Outline of the Turek-Hron body: cylinder of radius r about (cx, cy) with a rectangular flag
// behind it, of thickness t, from the cylinder surface to x = cx + r + length; counter-clockwise,
// vertices every ~ds (m) on the arc.
std::vector<std::array<double, 2>> cylinder_flag_outline(double cx, double cy, double r,
                                                         double length, double t, double ds);
// Area of a closed polyline, m^2 (shoelace formula).
double polygon_area(const std::vector<std::array<double, 2>>& polyline);
// A polygon body's outline as given (m): drops a closing vertex equal to the first, orients it
// counter-clockwise, and throws ConfigError (`what` names it) when it has fewer than 3
// vertices, no area, or two edges that cross or touch (not a simple polygon).
std::vector<std::array<double, 2>> simple_polygon_ccw(std::vector<std::array<double, 2>> v,
                                                      const std::string& what);

class Transfer {
 public:
  // Throws partita::Error when a stencil leaves the domain, touches a prescribed face or
  // lies where the spacing is not uniform.
  Transfer(const MacLayout& layout, const LagrangianPoints& points, DeltaKernel kernel);

  void interpolate(const Vec& u, const Vec& v, Vec& ux, Vec& uy) const;  // J u
  void spread(const Vec& fx, const Vec& fy, Vec& gu, Vec& gv) const;     // S F
  const SpMat& ju() const { return ju_; }
  const SpMat& jv() const { return jv_; }
  // dV_k / (hx hy)_k, the spreading weight of each point (hx, hy: the spacing under its kernel).
  const Vec& point_weight() const { return weight_; }

 private:
  SpMat ju_, jv_;  // n_points x n_u, n_points x n_v; entries phi(.)phi(.)
  Vec weight_;
};

// Velocity-driven (direct forcing) rigid boundary: the points carry a prescribed velocity.
// The force is computed on an explicit predictor u~ of the step (Uhlmann 2005; Kempe &
// Froehlich 2012, J. Comput. Phys. 231 3663) and then enters the right-hand side of the implicit
// momentum solve, so a steady state balances it exactly (forcing *after* the Crank-Nicolson
// solve would smooth it by (I - nu dt/2 L), an O(nu dt / h^2) error that grows as h -> 0).
// Multi-direct forcing (Luo, Wang, Fan & Cen 2007, Phys. Rev. E 76 066709,
// doi:10.1103/PhysRevE.76.066709), `iterations` times on a copy of u~:
//     dF = (U_target - J u~)/dt ;  F += dF ;  u~ += dt S dF
// (Uhlmann 2005 is iterations = 1). iterations = 0 is the converged limit, solved directly:
// (J S) F = (U_target - J u~)/dt with the small dense point matrix J S (n_points^2),
// factorized once per point configuration. F is an acceleration density on the fluid, m/s^2.
// Force of the fluid on the body, per unit depth (N/m), Uhlmann 2005 eq. (13) in 2D:
//     F_body = -rho sum_k F_k dV_k + rho d/dt int_body u dA,
// the second term (inertia of the fluid inside the body) as rho A_body dU_c/dt with U_c the
// mean prescribed point velocity (rigid translation; zero for a fixed body).
class DirectForcing {
 public:
  DirectForcing(const MacLayout& layout, LagrangianPoints points, DeltaKernel kernel,
                int iterations, double body_area);

  void set_target_velocity(const Vec& ux, const Vec& uy);  // m/s at the end of the step
  // Computes F from the predictor (u, v) and adds its spread S F (m/s^2) to (gu, gv).
  void compute_force(const Vec& u, const Vec& v, double dt, Vec& gu, Vec& gv);
  // Records max |U_target - J u| of the end-of-step field, m/s (see slip()).
  void measure_slip(const Vec& u, const Vec& v);
  const LagrangianPoints& points() const { return points_; }
  const Vec& force_x() const { return fx_; }
  const Vec& force_y() const { return fy_; }
  // Force of the fluid on the body per unit depth, N/m, for fluid density rho (kg/m^3).
  std::array<double, 2> body_force(double rho) const;
  // Largest |U_target - J u| at the end of the last step, m/s.
  double slip() const { return slip_; }
  const Transfer& transfer() const { return transfer_; }
  double body_area() const { return body_area_; }  // m^2

 private:
  LagrangianPoints points_;
  Transfer transfer_;
  int iterations_;
  double body_area_;
  Eigen::MatrixXd mxx_, myy_;  // J_u S_u and J_v S_v, dense, for iterations = 0
  Eigen::PartialPivLU<Eigen::MatrixXd> lux_, luy_;
  Vec tx_, ty_;                              // target velocity, m/s
  Vec fx_, fy_;                              // force density at the points, m/s^2
  std::array<double, 2> inertia_{0.0, 0.0};  // d/dt of A_body U_c, m^2/s^2
  std::array<double, 2> mean_target_{0.0, 0.0};
  bool have_mean_ = false;
  double slip_ = 0.0;
};

// Force-driven points (IFEM, Zhang, Gerstenberger, Wang & Liu 2004,
// doi:10.1016/j.cma.2003.12.044): the solid hands over the force F_k each node exerts on the
// fluid (N/m per unit depth); the fluid feels the body force density
//     g(x) = sum_k F_k delta_h(x - X_k) / rho   (m/s^2)
// during the step, and returns the velocity of the points interpolated from the new field,
// U_k = (J u^{n+1})_k (m/s). Positions are fixed per instance (a moving solid rebuilds it).
class ForcedPoints {
 public:
  ForcedPoints(const MacLayout& layout, const LagrangianPoints& points, DeltaKernel kernel,
               double density);

  void set_force(const Vec& fx, const Vec& fy);   // N/m, applied over the next step
  void add_acceleration(Vec& gu, Vec& gv) const;  // adds g on the faces, m/s^2
  void interpolate(const Vec& u, const Vec& v);   // stores J u
  const Vec& velocity_x() const { return ux_; }   // m/s
  const Vec& velocity_y() const { return uy_; }

 private:
  Transfer transfer_;  // built with unit point weights, so S F = sum_k F_k delta_h
  double density_;     // kg/m^3
  Vec fx_, fy_, ux_, uy_;
};

}  // namespace partita::ns2d
