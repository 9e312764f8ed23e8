#pragma once
// 2D incompressible Navier-Stokes on a MAC grid, du/dt + div(u u) = -grad p + nu lap u + f,
// div u = 0 (p kinematic, m^2/s^2; multiply by the density for Pa).
//
// One step t^n -> t^{n+1} = t^n + dt (incremental pressure correction, second order):
//  1. provisional velocity, AB2 convection (variable-step coefficients) + Crank-Nicolson
//     diffusion, pressure from the previous half step:
//       (u* - u^n)/dt = -[(1 + w/2) N^n - (w/2) N^{n-1}] - G p^{n-1/2}
//                       + nu/2 L (u* + u^n) + nu b + f^{n+1/2},       w = dt / dt_old,
//     first step forward Euler for N; prescribed faces take their value at t^{n+1}.
//     The immersed-body force S F (direct forcing) is added to the right-hand side; F is
//     computed from the explicit predictor u~ = u^n + dt[-N_AB - G p^{n-1/2} + nu L u^n + f]
//     (immersed.hpp).
//  2. projection: A phi = D u* / dt, u^{n+1} = u* - dt G phi,
//     rotational pressure update p^{n+1/2} = p^{n-1/2} + phi - (nu/2) D u*
//     (Brown, Cortez & Minion 2001, doi:10.1006/jcph.2001.6715, which keeps the pressure second
//     order near boundaries; Guermond, Minev & Shen 2006, doi:10.1016/j.cma.2005.10.010).
//
// Usage: Solver s(layout, nu); s.set_initial(...); [s.add_body(...)];
//        while (...) { dt = s.stable_dt(cfl, u_ref) or fixed; s.check_dt(dt, cfl_max);
//                      s.step(dt); }
#include <functional>
#include <memory>

#include "partita/ns2d/immersed.hpp"
#include "partita/ns2d/linear_solvers.hpp"
#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {

using Field = std::function<double(double x, double y)>;
using TimeField = std::function<double(double x, double y, double t)>;

struct StepTimes {  // accumulated wall time, s
  double momentum = 0.0;
  double forcing = 0.0;
  double pressure = 0.0;   // pressure solve only
  double factorize = 0.0;  // Helmholtz (re)factorizations, not part of `total`
  double total = 0.0;
  long steps = 0;
};

class Solver {
 public:
  Solver(MacLayout layout, double viscosity /* kinematic, m^2/s */);
  ~Solver();

  const MacLayout& layout() const { return layout_; }
  const Operators& operators() const { return op_; }
  double viscosity() const { return nu_; }

  // Initial velocity (m/s) and optionally pressure (m^2/s^2, taken as p^{-1/2}).
  void set_initial(const Field& u0, const Field& v0, const Field& p0 = {});
  // Body force per unit mass, m/s^2, evaluated at the faces at t^{n+1/2}.
  void set_body_force(TimeField fx, TimeField fy);
  // Velocity-driven rigid body (direct forcing); the solver owns it.
  DirectForcing& add_body(LagrangianPoints points, DeltaKernel kernel, int iterations,
                          double body_area);
  std::vector<std::unique_ptr<DirectForcing>>& bodies() { return bodies_; }
  // Force-driven points (IFEM); their force enters each step's right-hand side and their
  // velocity is interpolated from the end-of-step field. The solver owns them.
  ForcedPoints& add_forced_points(const LagrangianPoints& points, DeltaKernel kernel,
                                  double density);

  // Largest dt with max_f(|u_f|/dx_f) + max_f(|v_f|/dy_f) <= cfl/dt, dx_f the narrower cell
  // either side of face f (convective limit of AB2 with central differences; on a uniform grid
  // (|u|max/dx + |v|max/dy) dt <= cfl). Uses `speed_floor` (m/s) on the smallest cell when the
  // field is still at rest. Crank-Nicolson diffusion is unconditionally stable; an optional
  // viscous limit nu dt (1/dx_min^2 + 1/dy_min^2) <= viscous_number (set_viscous_number, off by
  // default) bounds the damping error of its high-wavenumber modes.
  double stable_dt(double cfl, double speed_floor) const;
  void set_viscous_number(double d) { viscous_number_ = d; }
  // Courant number of the current field for step dt (local spacings, as in stable_dt).
  double courant(double dt) const;
  // Throws NumericalError when a fixed dt exceeds the limit cfl_max, naming both.
  void check_dt(double dt, double cfl_max) const;

  void step(double dt);

  double time() const { return t_; }
  long steps() const { return times_.steps; }
  const Vec& u() const { return u_; }
  const Vec& v() const { return v_; }
  const Vec& p() const { return p_; }
  Vec& u() { return u_; }
  Vec& v() { return v_; }
  // max |D u| over cells, 1/s.
  double max_divergence() const;
  const StepTimes& times() const { return times_; }
  const PressureSolver& pressure_solver() const { return *pressure_; }
  std::vector<std::unique_ptr<ForcedPoints>>& forced_points() { return forced_; }

  // Everything a step reads from the past (coupled runs: checkpoints and restart blobs, so that
  // a window solved again from a restored State repeats the same operations bit for bit). The
  // bodies' and forced points' own data are their owner's (participant.hpp).
  struct State {
    Vec u, v, p;            // m/s, m/s, m^2/s^2 (p^{n-1/2})
    Vec nu_old, nv_old;     // convection of the previous step (empty before the first step)
    double dt_old = 0.0;    // s
    double t = 0.0;         // s
    long steps = 0;
  };
  State state() const;
  // Throws partita::Error when the sizes do not match this grid.
  void restore(const State& s);

 private:
  void factor_helmholtz(double dt);

  MacLayout layout_;
  double nu_;
  Operators op_;
  std::unique_ptr<PressureSolver> pressure_;
  std::unique_ptr<HelmholtzSolver> helm_u_, helm_v_;
  std::vector<bool> fixed_u_, fixed_v_;
  Vec weight_u_, weight_v_;  // Helmholtz row weights (face volumes, scaled)
  Vec inv_hu_, inv_hv_;      // 1 / local spacing of each face along its direction, 1/m
  double viscous_number_ = 0.0;
  TimeField fx_, fy_;
  std::vector<std::unique_ptr<DirectForcing>> bodies_;
  std::vector<std::unique_ptr<ForcedPoints>> forced_;
  Vec u_, v_, p_;
  Vec nu_old_, nv_old_;
  double dt_old_ = 0.0;
  double t_ = 0.0;
  StepTimes times_;
};

}  // namespace partita::ns2d
