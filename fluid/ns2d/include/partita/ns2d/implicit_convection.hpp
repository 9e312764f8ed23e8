// The semi-implicit convection of partita-fluid2d (docs/fluid_ns2d.md, "Semi-implicit
// convection"): the momentum step
//   (u* - u^n)/dt + C(a) (u* + u^n)/2 + c(a) = -G p + nu L (u* + u^n)/2 + f,
// Crank-Nicolson in both the transport and the diffusion, with the advecting velocity
// a = (1 + w/2) u^n - (w/2) u^{n-1} (w = dt/dt_old) extrapolated to t^{n+1/2}: linear in u*,
// second order in time, and without the convective step limit of AB2. C(a) is the explicit
// term's own discretization linearized in its transported velocity (C(u) u + c(u) = N(u), the
// central, conservative form of convection()), skew-symmetric in the face-volume inner product
// when a is discretely divergence-free, so the step conserves the transported kinetic energy
// whatever its Courant number (the viscosity and the projection dissipate it).
#pragma once

#include <memory>
#include <vector>

#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {

// C(a) and c(a) for the advecting velocity a on a fixed layout. The stencils of the transported
// velocity (which unknowns each flux reads, through the boundary ghosts) are built once; each
// update() only weighs them with the advecting velocity. Columns include the Dirichlet faces
// (their values enter C u as they stand in u), so that C(a) q + c(a) = B(a, q), the bilinear
// convection of q by a, for every q holding the boundary values on its Dirichlet faces; c(a) is
// the wall speeds' share (zero on walls at rest). Rows of Dirichlet faces are empty.
class LinearizedConvection {
 public:
  explicit LinearizedConvection(const MacLayout& layout);
  ~LinearizedConvection();
  LinearizedConvection(const LinearizedConvection&) = delete;
  LinearizedConvection& operator=(const LinearizedConvection&) = delete;

  // The advecting (au, av) is taken with its Dirichlet faces set to the boundary values at t.
  void update(const Vec& au, const Vec& av, double t);
  const SpMat& cu() const { return cu_; }  // n_u x n_u, 1/s
  const SpMat& cv() const { return cv_; }  // n_v x n_v, 1/s
  const Vec& wall_u() const { return wall_u_; }  // c(a) on the x-faces, m/s^2
  const Vec& wall_v() const { return wall_v_; }

 private:
  struct Stencils;
  const MacLayout& layout_;
  std::unique_ptr<Stencils> st_;
  SpMat cu_, cv_;
  Vec wall_u_, wall_v_;
};

// The two momentum systems (I - nu dt/2 L + dt/2 C(a)) u* = r of the semi-implicit step, the
// rows of prescribed faces the identity (their value is r's), solved by BiCGSTAB with a Jacobi
// preconditioner warm-started from the x passed in, to a relative residual `tolerance`.
class ImplicitMomentum {
 public:
  ImplicitMomentum(const Operators& op, const std::vector<bool>& prescribed_u,
                   const std::vector<bool>& prescribed_v, double tolerance);
  ~ImplicitMomentum();
  ImplicitMomentum(const ImplicitMomentum&) = delete;
  ImplicitMomentum& operator=(const ImplicitMomentum&) = delete;

  // Sets the systems for step dt, viscosity nu and the linearized convection lc.
  void set(double nu, double dt, const LinearizedConvection& lc);
  // Solves both; throws NumericalError naming the component when BiCGSTAB does not converge.
  void solve(const Vec& ru, const Vec& rv, Vec& us, Vec& vs);
  std::array<int, 2> last_iterations() const { return iterations_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::array<int, 2> iterations_{0, 0};
};

}  // namespace partita::ns2d
