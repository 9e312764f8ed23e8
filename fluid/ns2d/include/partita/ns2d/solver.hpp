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
// Mixture density (semi-implicit IFEM, docs/fluid_ns2d.md "Mixture density"): with
// r = rho_bar/rho_f on the faces (set_solid / set_mixture_density) the step solves
//     r (u - u^n)/dt = -r N_AB - G p + nu/2 L (u + u^n) + nu b + r f + g_forced,
// p kinematic with respect to rho_f (p/rho_f), f per unit mass (gravity gives r g), g_forced
// the spread IFEM force / rho_f (not multiplied by r). Step 1 is the Helmholtz solve
// (R - (nu dt/2) L) u* = ..., R = diag(r), by Jacobi-preconditioned CG (default) or CHOLMOD
// numeric refactorization when r changes (set_mixture_helmholtz). Projection, by default with
// the constant-coefficient pressure equation of Dodd & Ferrante 2014
// (doi:10.1016/j.jcp.2014.05.024), r0 = min r:
//     u** = u* - dt (1/r - 1/r0) G (p^ - p^{n-1/2}),  p^ = linear extrapolation of the two
//     previous pressures to t^{n+1/2};  A phi = r0 D u** / dt  (A = D G, factorized once);
//     u^{n+1} = u** - (dt/r0) G phi;  p^{n+1/2} = p^{n-1/2} + phi
// (the rotational term -(nu/2) D u** only where r is uniform: with the split it is unstable
// once nu dt k^2/2 > r0^2/(r_max - r0), solver.cpp), exact in the divergence, with an
// O(dt |G(p^{n+1/2} - p^)|) = O(dt^3) splitting error per step.
// MixturePressure::variable_coefficient solves D R^-1 G phi = D u*/dt instead (numerically
// refactorized when r changes), u^{n+1} = u* - dt R^-1 G phi, rotational update kept.
// With r = 1 both are the constant-density step. Choice and measurements: docs/fluid_ns2d.md,
// "Mixture density".
//
// Usage: Solver s(layout, nu); s.set_initial(...); [s.add_body(...)]; [s.add_sharp_body(...)];
//        while (...) { dt = s.stable_dt(cfl, u_ref) or fixed; s.check_dt(dt, cfl_max);
//                      [s.move_sharp_body(i, outline at t + dt, vertex velocities at t + dt);]
//                      s.step(dt); [s.sharp_traction(i, rho);] }
#include <array>
#include <functional>
#include <memory>

#include "partita/ns2d/immersed.hpp"
#include "partita/ns2d/implicit_convection.hpp"
#include "partita/ns2d/linear_solvers.hpp"
#include "partita/ns2d/mixture.hpp"
#include "partita/ns2d/operators.hpp"
#include "partita/ns2d/sharp.hpp"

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
  long refactorizations = 0;  // mixture density: numeric refactorizations after a change of r
  // Semi-implicit convection: BiCGSTAB iterations and systems solved, and the steps taken
  // (steps counts the accepted ones; these count every step, repeated coupling iterations too).
  long momentum_iterations = 0;
  long momentum_solves = 0;
  long solved_steps = 0;
};

enum class MixtureHelmholtz {
  jacobi_cg,    // Jacobi-preconditioned conjugate gradient, warm-started (default)
  refactorize,  // CHOLMOD numeric refactorization (symbolic analysis kept) per density change
};

// Crank-Nicolson systems (I - nu dt/2 L) of the constant density: a CHOLMOD factorization
// (refactorized when dt changes) or a Jacobi-preconditioned CG warm-started from u^n. The
// Jacobi-scaled spectrum lies in [1 - g, 1 + g], g = S/(1 + S), S = nu dt (1/hx^2 + 1/hy^2)
// (HelmholtzSolver), so at the CFL steps of the cases (S of 0.01-0.1) CG needs a handful of
// matrix-vector products where the factor's triangular solves touch its fill-in
// (docs/fluid_ns2d.md, "Helmholtz solves"). `automatic` (the case files' default) takes CG
// where it is measured to be the faster of the two (helmholtz_cg_pays), CHOLMOD elsewhere, and
// decides again whenever dt changes.
enum class HelmholtzMethod { cholmod, jacobi_cg, automatic };

// Whether Jacobi-CG beats a CHOLMOD factorization for a Crank-Nicolson system of `faces`
// unknowns at the viscous number S = nu dt (1/hx_min^2 + 1/hy_min^2). Measured per solve by
// bench_ns2d_helmholtz_solvers (BENCHMARKS.md, "Helmholtz solves: CG or CHOLMOD"): CG's
// iterations grow from 3 (S = 0.01) to 17 (S = 1) and 184 (S = 100); CG is faster up to
// S = 0.12 on 33k faces, about 0.2-0.25 on 108k-407k and about 0.36 on 66k faces, never on 16k
// faces (the factor there is as cheap to apply as a few CG iterations). Rule: CG iff
// faces >= 30,000 and S <= 0.12 (below 60,000 faces) or S <= 0.2 (from 60,000). Per solve only:
// a factorization per dt change (0.44 s at 108k faces) is not counted.
bool helmholtz_cg_pays(double viscous_number, long faces);

// Pressure equation of the mixture density (see the header comment above).
enum class MixturePressure {
  constant_coefficient,  // Dodd & Ferrante 2014: A = D G factorized once (default)
  variable_coefficient,  // D R^-1 G, numerically refactorized when the density changes
};

// Solver of the constant-coefficient pressure system A phi = D u*/dt (docs/fluid_ns2d.md,
// "Pressure solve"): the same discrete system either way, solved to round-off.
enum class PressureMethod {
  cholmod,  // PressureSolver: CHOLMOD, factorized once, any grid (default)
  fft,      // FastPressureSolver: transform along a uniform direction + tridiagonal solves
};

// The projection of the sharp bodies (docs/fluid_ns2d.md, "Moving sharp bodies").
enum class SharpProjection {
  // Forced faces prescribed in the projection (D Z G): the body is a wall to the pressure and
  // the forced faces keep their targets; refactorized when the forced set changes (default).
  masked,
  // Fadlun, Verzicco, Orlandi & Mohd-Yusof 2000: forcing in the predictor only, the projection
  // over every face with A = D G (factorized once, or the FFT solver); the forced faces then
  // miss their targets by dt |G phi| = O(dt), and no cut-face continuity. Measured: as good
  // on a translating cylinder, but a force about 30x the masked one on the swinging
  // Turek-Hron flag at dt = 1e-4 s (BENCHMARKS.md, "Moving sharp bodies"); for comparison,
  // not for use there.
  whole_grid,
};
// The factorization after a change of the forced set: numeric only, the symbolic analysis of
// the pattern of D G kept (default), or a full one each time (measurement).
enum class SharpRefactorization { numeric, full };
// The convection of the momentum step. `ab2`: explicit Adams-Bashforth 2, Courant number at
// most 1 (time.max_cfl). `semi_implicit`: Crank-Nicolson in the transported velocity with the
// advecting one extrapolated (implicit_convection.hpp), no convective step limit; its two
// momentum systems are solved by BiCGSTAB (the Helmholtz solvers are not used). Constant density
// only (not with set_solid / set_mixture_density).
enum class ConvectionScheme { ab2, semi_implicit };

// AB2 history of a fresh face (forced at step n, free at n+1): kept, or the face restarted by
// forward Euler for one step (its N^{n-1} was computed while it was forced).
enum class FreshHistory { kept, euler };

struct SharpMoveStats {  // accumulated over move_sharp_body calls
  long moves = 0;
  long analyses = 0;          // symbolic + numeric factorizations (the first change, or `full`)
  long refactorizations = 0;  // numeric refactorizations, symbolic analysis kept
  double classify_seconds = 0.0;   // the moved outline's faces classified (wall time)
  double mask_seconds = 0.0;       // D Z G, release and regions rebuilt (wall time)
  double factorize_seconds = 0.0;  // analyses and refactorizations (wall time)
  long fresh_faces = 0;    // faces that were forced and are free after a move
  long covered_faces = 0;  // faces that were free and are forced after a move
};

// Fluid force on a sharp body from the stress at its outline (Solver::sharp_traction).
struct SharpTraction {
  std::vector<std::array<double, 2>> traction;  // Pa per outline vertex: force / (its share)
  std::vector<std::array<double, 2>> force;     // N/m per outline vertex
  std::vector<double> length;                   // m: the vertex's share of the outline
  std::array<double, 2> total{0.0, 0.0};        // N/m
};

class Solver {
 public:
  Solver(MacLayout layout, double viscosity /* kinematic, m^2/s */,
         PressureMethod pressure = PressureMethod::cholmod);
  ~Solver();

  const MacLayout& layout() const { return layout_; }
  const Operators& operators() const { return op_; }
  // The kinematic pressure (m^2/s^2) the next step holds on a pressure inlet: the static value,
  // or for a total-pressure inlet p0/rho - ubar^2/2 with the inlet's mean velocity ubar now
  // (grid.hpp); 0 without a pressure inlet.
  double inlet_static_pressure() const;
  double viscosity() const { return nu_; }

  // Initial velocity (m/s) and optionally pressure (m^2/s^2, taken as p^{-1/2}).
  void set_initial(const Field& u0, const Field& v0, const Field& p0 = {});
  // Moves the clock to t (s), a run continued from a snapshot, and sets the boundary values of
  // that time; call after set_initial and before the first step.
  void set_time(double t);
  // Body force per unit mass, m/s^2, evaluated at the faces at t^{n+1/2}.
  void set_body_force(TimeField fx, TimeField fy);
  // Velocity-driven rigid body (direct forcing); the solver owns it.
  DirectForcing& add_body(LagrangianPoints points, DeltaKernel kernel, int iterations,
                          double body_area);
  std::vector<std::unique_ptr<DirectForcing>>& bodies() { return bodies_; }
  // Body fixed in the grid with sharp-interface forcing on the faces (sharp.hpp); not with a
  // mixture density. `quadratic`: the quadratic reconstruction of its interface faces
  // (sharp.hpp). The solver owns it.
  SharpBody& add_sharp_body(std::vector<std::array<double, 2>> outline, bool quadratic = false);
  std::vector<std::unique_ptr<SharpBody>>& sharp_bodies() { return sharp_; }
  // Moves sharp body `index` between steps: `outline` (closed polygon, m, counter-clockwise)
  // and `vertex_velocity` (m/s, one per vertex; empty: at rest) are its position and velocity
  // at t^{n+1}, the end of the next step. Its faces are classified again, its targets carry the
  // wall velocity, and the masked pressure matrix is refactorized when the set of forced faces
  // changed (sharp_move_stats counts it). The body keeps its address, quadratic flag and
  // cut-face continuity. Throws partita::Error (and changes nothing) as add_sharp_body does.
  void move_sharp_body(std::size_t index, std::vector<std::array<double, 2>> outline,
                       std::vector<std::array<double, 2>> vertex_velocity);
  void set_sharp_projection(SharpProjection mode);
  SharpProjection sharp_projection() const { return sharp_projection_; }
  void set_sharp_refactorization(SharpRefactorization mode) { sharp_refactor_ = mode; }
  void set_fresh_history(FreshHistory mode) { fresh_history_ = mode; }
  const SharpMoveStats& sharp_move_stats() const { return move_stats_; }
  // The fluid's force on sharp body `index` from the stress -p n + mu (grad u + grad u^T) n
  // in the current configuration (its outline as last set), per outline vertex and in total,
  // for fluid density rho (kg/m^3); sharp_traction.cpp says how the wall values are found.
  SharpTraction sharp_traction(std::size_t index, double rho) const;
  // Sum over every body, delta-function and sharp, of the force the fluid exerts on it (N/m
  // per unit depth with the fluid density rho, kg/m^3), and the largest slip of their last
  // step (m/s).
  std::array<double, 2> body_force(double rho) const;
  double max_slip() const;
  // Force-driven points (IFEM); their force enters each step's right-hand side and their
  // velocity is interpolated from the end-of-step field. The solver owns them.
  ForcedPoints& add_forced_points(const LagrangianPoints& points, DeltaKernel kernel,
                                  double density);

  // ---- Mixture density (semi-implicit IFEM). Call whenever the solid moved (each window). ----
  // The solid's volume points (positions m, areas dV m^2, e.g. HRZ-lumped nodal areas) give
  // the indicator I (mixture.hpp) and rho_bar = rho_fluid + (rho_solid - rho_fluid) I on the
  // faces; rho_fluid (kg/m^3) is the density the viscosity nu = mu/rho_f refers to, and p stays
  // p/rho_f. Throws partita::Error on a non-finite or non-positive density, a point outside the
  // uniform block or a non-finite point. The solid's force (ForcedPoints) then holds only its
  // internal forces: its inertia is in rho_bar.
  void set_solid(const LagrangianPoints& volume_points, DeltaKernel kernel, double rho_fluid,
                 double rho_solid);
  // Prescribed rho_bar (kg/m^3) on the stored x-faces and y-faces (verification), or as a
  // function evaluated at the face positions.
  void set_mixture_density(const Vec& rho_u, const Vec& rho_v, double rho_fluid);
  void set_mixture_density(const Field& rho, double rho_fluid);
  void set_mixture_pressure(MixturePressure mode);
  // Crank-Nicolson system (R - nu dt/2 L) of a non-uniform density: Jacobi-preconditioned CG
  // to `cg_tolerance` (default, 1e-12; no refactorization when the solid moves) or a CHOLMOD
  // numeric refactorization after each change (docs/fluid_ns2d.md, "Mixture density").
  void set_mixture_helmholtz(MixtureHelmholtz mode, double cg_tolerance = 1e-12);
  // The constant-density Crank-Nicolson solves (HelmholtzMethod); CG to cg_tolerance_.
  void set_helmholtz_method(HelmholtzMethod method);
  void set_convection(ConvectionScheme scheme);
  ConvectionScheme convection_scheme() const { return convection_; }
  // BiCGSTAB iterations of the last semi-implicit u and v momentum solves (0 under AB2).
  std::array<int, 2> momentum_iterations() const {
    return implicit_ ? implicit_->last_iterations() : std::array<int, 2>{0, 0};
  }
  HelmholtzMethod helmholtz_method() const { return helmholtz_method_; }
  // Whether the Crank-Nicolson systems are solved by CG now (the choice of `automatic` at the
  // current dt; false before the first step).
  bool helmholtz_iterative() const { return helm_iterative_; }
  // S = nu dt (1/hx_min^2 + 1/hy_min^2), the viscous number of a step dt on this grid.
  double viscous_number(double dt) const;
  // CG iterations of the last u and v Helmholtz solves (0 when factorized).
  std::array<int, 2> helmholtz_iterations() const {
    return {helm_u_ ? helm_u_->last_iterations() : 0, helm_v_ ? helm_v_->last_iterations() : 0};
  }
  bool has_mixture() const { return r_u_.size() != 0; }
  // r = rho_bar/rho_f on the faces (empty without a mixture density) and the indicator of the
  // last set_solid (empty otherwise).
  const Vec& density_ratio_u() const { return r_u_; }
  const Vec& density_ratio_v() const { return r_v_; }
  const Indicator& indicator() const { return indicator_; }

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
  // max |D u| over cells, 1/s (cells decoupled by sharp bodies left out: inside a body their
  // divergence is the forcing's, not the fluid's). With sharp bodies D u counts the fluid part
  // of each cut forced face (sharp.hpp, "continuity"), read from the field itself; the step
  // projected it with E from the step before, so it is O(dt) there, not round-off.
  double max_divergence() const;
  // The cut faces' share of the divergence the last step projected, per cell (1/s; empty
  // before the first step or without sharp bodies; left as it was by restore and
  // set_initial): D u + cut_divergence() = 0 in coupled cells at the end of that step.
  const Vec& cut_divergence() const { return cut_div_; }
  // Cells all of whose faces a sharp body forces (0 without sharp bodies); `fluid_only`: only
  // those whose centre lies outside every body (their divergence would be a mass source of the
  // forcing; add_sharp_body releases a face of each, so 0 unless one had no coupled neighbour).
  std::size_t decoupled_cells(bool fluid_only = false) const;
  const StepTimes& times() const { return times_; }
  const PressureSolverInterface& pressure_solver() const { return pressure(); }
  // Seconds spent factorizing the pressure system the steps use (the masked one of the sharp
  // bodies when there are any, plus the constructor's).
  double pressure_factorize_seconds() const {
    return (pressure_ ? pressure_->factorize_seconds() : 0.0) +
           (pressure_sharp_ ? pressure_sharp_->factorize_seconds() : 0.0);
  }
  // Replaces the pressure solver (before the first step or between steps; the fields are
  // kept). PressureMethod::fft throws partita::Error naming the grid when no direction is
  // uniformly spaced (fast_poisson.hpp).
  void set_pressure_method(PressureMethod method);
  PressureMethod pressure_method() const { return pressure_method_; }
  std::vector<std::unique_ptr<ForcedPoints>>& forced_points() { return forced_; }

  // Everything a step reads from the past (coupled runs: checkpoints and restart blobs, so that
  // a window solved again from a restored State repeats the same operations bit for bit, in
  // this solver or a fresh one, whatever density was set in between). The bodies' and forced
  // points' own data are their owner's (participant.hpp).
  struct State {
    Vec u, v, p;            // m/s, m/s, m^2/s^2 (p^{n-1/2})
    Vec nu_old, nv_old;     // convection of the previous step (empty before the first step)
    double dt_old = 0.0;    // s
    double t = 0.0;         // s
    long steps = 0;
    // Mixture density only (Dodd-Ferrante extrapolation): the pressure before p and the times
    // of both; p_prev empty when there is none.
    Vec p_prev;
    double p_time = 0.0, p_prev_time = 0.0;
    bool have_p_time = false;
    // Mixture density of the last set_solid / set_mixture_density: the face ratios
    // r = rho_bar/rho_f (both empty without a mixture) and the indicator (empty unless set by
    // set_solid). r0 and r_max are recomputed from r.
    Vec r_u, r_v;
    Indicator indicator;
    // Sharp bodies: held_momentum() of each at the last step (m^3/s, NaN before the first; the
    // next step's inertia is its difference), and the faces a move freed since the last step
    // (fresh: their next step restarts by forward Euler). Not here: the outlines themselves
    // (their owner moves them back with move_sharp_body BEFORE restore, which then resets the
    // fresh faces the move back marked). restore leaves sharp_held as it is when it is empty.
    std::vector<std::array<double, 2>> sharp_held;
    std::vector<char> fresh_u, fresh_v;
    // The scheme whose history nu_old, nv_old hold; restored into the other scheme, the
    // history is dropped (the next step starts as the first).
    ConvectionScheme history = ConvectionScheme::ab2;
  };
  State state() const;
  // Returns the solver to `s` exactly, its mixture density included (the Helmholtz and
  // variable-coefficient pressure systems are rebuilt from it when it differs from the
  // current one); a later set_solid replaces it as usual. Throws partita::Error naming the
  // field when a size does not match this grid or a density ratio is not finite and positive.
  void restore(const State& s);

 private:
  void factor_helmholtz(double dt);
  double sharp_viscous_dt() const;  // explicit viscous limit of the sharp forcing, s
  // Whether cell c's centre lies inside one of `bodies` or their copies one period either way
  // along a periodic direction (a body may cross a periodic seam; its faces are classified
  // against its copies, sharp.cpp).
  bool inside_sharp(const std::vector<const SharpBody*>& bodies, int c) const;
  // add_sharp_body's release (solver.cpp): clears the forced flag (fu, fv) of one interface face
  // of each decoupled cell outside `bodies` that has a coupled neighbour through one, marks the
  // cell coupled, and returns the released faces as flags (x-faces, y-faces).
  std::array<std::vector<char>, 2> release_walled_cells(const std::vector<const SharpBody*>& bodies,
                                                        std::vector<char>& fu, std::vector<char>& fv,
                                                        std::vector<char>& decoupled) const;
  // Variable-step AB2 convection -[(1 + w/2) N^n - (w/2) N^{n-1}], w = dt/dt_old (forward Euler
  // on the first step), as accelerations on the faces; then N^n becomes the history.
  void ab2_convection(double dt, Vec& au, Vec& av);
  // The semi-implicit step's explicit half, -(C(a) u^n / 2 + c(a)) as accelerations (C(a) u^n
  // kept in cun_, cvn_ for the forcing's predictor), with the systems set for dt; u^n becomes
  // the history (solver_semi_implicit.cpp).
  void semi_implicit_convection(double dt, Vec& au, Vec& av);
  void semi_implicit_solve(const Vec& ru, const Vec& rv, Vec& us, Vec& vs);
  [[noreturn]] static void refuse_semi_implicit_mixture();  // ConfigError naming the key
  void update_density_bounds();  // r0_, r_max_ from r_u_, r_v_ (free faces)
  // The projection of `bodies` (sharp_projection.cpp); throws partita::Error on enclosed fluid.
  struct SharpBuild;
  SharpBuild build_sharp_projection(const std::vector<SharpBody*>& bodies) const;
  // Releases, quadratic rows, fresh faces, and the factorization when the forced set changed
  // (`moved`: by move_sharp_body; the symbolic analysis of D G's pattern is then kept).
  void commit_sharp_projection(SharpBuild& b, const std::vector<SharpBody*>& bodies, bool moved);
  SpMat sharp_pressure_matrix(const SharpBuild& b, bool full_pattern) const;
  void step_mixture(double dt);

  MacLayout layout_;
  double nu_;
  Operators op_;
  // D G (or the FFT solver); the factorization is built by pressure() on first use.
  PressureSolverInterface& pressure() const;
  mutable std::unique_ptr<PressureSolverInterface> pressure_;
  PressureMethod pressure_method_ = PressureMethod::cholmod;
  std::unique_ptr<PressureSolver> pressure_var_;  // D R^-1 G (MixturePressure::variable_...)
  std::unique_ptr<HelmholtzSolver> helm_u_, helm_v_;
  std::vector<bool> fixed_u_, fixed_v_;
  Vec weight_u_, weight_v_;  // Helmholtz row weights (face volumes, scaled)
  Vec inv_hu_, inv_hv_;      // 1 / local spacing of each face along its direction, 1/m
  double viscous_number_ = 0.0;
  TimeField fx_, fy_;
  std::vector<std::unique_ptr<DirectForcing>> bodies_;
  std::vector<std::unique_ptr<SharpBody>> sharp_;
  // With sharp bodies the projection treats their forced faces as prescribed: G with those rows
  // emptied, its pressure matrix D Z G factorized once, and the cells all of whose faces are
  // forced (decoupled: phi = 0, p = 0 there). Cells outside the bodies are kept coupled by
  // releasing one of their interface faces (add_sharp_body).
  SpMat grad_x_sharp_, grad_y_sharp_;
  std::unique_ptr<PressureSolver> pressure_sharp_;
  std::vector<char> decoupled_;
  Vec cut_div_;  // D of the cut-face flux corrections of the last step (sharp.hpp)
  // D of SharpBody::add_cut_flux over every sharp body, per cell (1/s).
  Vec cut_flux_divergence(const Vec& u, const Vec& v, const Vec& u_last, const Vec& v_last) const;
  int sharp_pin_ = -1;  // the pinned cell of a singular (no outflow) pressure, or -1
  SharpProjection sharp_projection_ = SharpProjection::masked;
  SharpRefactorization sharp_refactor_ = SharpRefactorization::numeric;
  FreshHistory fresh_history_ = FreshHistory::euler;
  bool sharp_full_pattern_ = false;   // pressure_sharp_ holds the whole pattern of D G
  std::vector<char> sharp_fu_, sharp_fv_;  // forced faces (after the release) of pressure_sharp_
  std::vector<char> sharp_pre_fu_, sharp_pre_fv_, sharp_pre_decoupled_;  // the same before it
  std::vector<char> fresh_u_, fresh_v_;    // fresh faces of the last move, for the next step
  std::vector<std::array<double, 2>> sharp_held_;  // held_momentum() at the last step, m^3/s
  mutable SharpMoveStats move_stats_;
  std::vector<std::unique_ptr<ForcedPoints>> forced_;
  Vec u_, v_, p_;
  // The convection history: N(u^{n-1}) under AB2, u^{n-1} itself under the semi-implicit
  // scheme (the same sizes, so a State carries either).
  Vec nu_old_, nv_old_;
  double dt_old_ = 0.0;
  ConvectionScheme convection_ = ConvectionScheme::ab2;
  std::unique_ptr<LinearizedConvection> linear_convection_;
  std::unique_ptr<ImplicitMomentum> implicit_;
  Vec cun_, cvn_;  // C(a) u^n of the current semi-implicit step, 1/s * m/s
  Vec semi_a_u_, semi_a_v_;  // the advecting velocity, t^{n+1/2} and dt the systems are set for
  double semi_t_ = 0.0, semi_dt_ = 0.0;
  double t_ = 0.0;
  // Mixture density: face ratios r = rho_bar/rho_f, r0 = min r over free faces, the pressure
  // before p_ (for the Dodd-Ferrante extrapolation) and the times both belong to.
  Vec r_u_, r_v_;
  double r0_ = 1.0, r_max_ = 1.0;
  bool density_changed_ = false;
  MixturePressure mixture_pressure_ = MixturePressure::constant_coefficient;
  MixtureHelmholtz mixture_helmholtz_ = MixtureHelmholtz::jacobi_cg;
  double cg_tolerance_ = 1e-12;
  bool helm_iterative_ = false;
  HelmholtzMethod helmholtz_method_ = HelmholtzMethod::automatic;
  Indicator indicator_;
  Vec p_prev_;
  double p_time_ = 0.0, p_prev_time_ = 0.0;
  bool have_p_time_ = false;
  StepTimes times_;
};

}  // namespace partita::ns2d
