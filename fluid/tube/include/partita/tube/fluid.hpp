#pragma once
// Quasi-1D incompressible flow in a compliant tube: the fluid of the 1D elastic-tube FSI scene.
//
// Equations (per unit fluid density; p is the kinematic pressure in m^2/s^2, A in m^2, v in m/s):
//   dA/dt + d(A v)/dx = 0                                   (mass)
//   d(A v)/dt + d(A v^2)/dx + A dp/dx = 0                   (momentum)
// on 0 < x < L; the area A(x, t) is GIVEN (by the wall), the fluid returns p at the cell centres.
// Reference: Degroote, Bruggeman, Haelterman, Vierendeels, Comput. Struct. 86 (2008) 2224-2234,
// doi:10.1016/j.compstruc.2008.05.005. Departure from the paper: we use a STAGGERED grid (pressure
// and area at cell centres, velocity at faces) instead of its collocated grid with a pressure
// stabilization term; a staggered grid has no pressure-velocity decoupling (no checkerboard), so
// no stabilization parameter enters the discrete equations or the stability analysis.
//
// Grid: N cells of width dx = L/N; cell i = 0..N-1 spans faces i and i+1, centre
// x_i = (i + 1/2) dx. Unknowns at t^{n+1}: v_j at faces j = 0..N, p_i at cells i = 0..N-1.
// Face area  Af_j = (A_{j-1} + A_j)/2 inside, Af_0 = A_0, Af_N = A_{N-1};  face flux Q_j = Af_j
// v_j. Backward Euler in time (superscript n = committed window, no superscript = t^{n+1}):
//   inlet      v_0 = v_in(t^{n+1}),   v_in(t) = mean + amplitude sin(2 pi f t)
//   mass       dx (A_i - A_i^n)/dt + Q_{i+1} - Q_i = 0                                 i = 0..N-1
//   momentum   dx (Af_j v_j - Af_j^n v_j^n)/dt + F_j - F_{j-1} + Af_j (p_j - p_{j-1}) = 0  j
//   = 1..N-1 outlet     dx/2 (Af_N v_N - Af_N^n v_N^n)/dt + Q_N v_N - F_{N-1} + Af_N (p_L -
//   p_{N-1}) = 0
// with the momentum flux at cell centres F_i = Qc_i * v_up,i, Qc_i = (Q_i + Q_{i+1})/2 and
// first-order upwinding v_up,i = v_i if Qc_i >= 0 else v_{i+1} (non-oscillatory for this
// inviscid flow). The outlet pressure p_L at x = L is
//   fixed-pressure:   p_L = outlet_pressure
//   non-reflecting:   the incoming (left-running, speed v - c) linear characteristic
//                     W- = v - p/c is held constant in time at x = L:
//                     p_L^{n+1} = p_L^n + c (v_N^{n+1} - v_N^n),  c = outlet_wave_speed.
// Mass is conserved to round-off: summing the mass rows, dx sum(A - A^n)/dt = Q_0 - Q_N.
//
// Solver: Newton on the coupled (v, p) unknowns, analytic Jacobian, banded LU with partial
// pivoting (banded_lu.hpp). The Jacobian is non-symmetric (upwinding, boundary rows) with 2N+1
// rows; interleaving the unknowns (v_0, p_0, v_1, ..., v_N) makes it banded with bandwidth 2, so
// the factorization is O(N) and fill-free beyond the band. (Eigen's SparseLU gives the same
// answer but costs ~70 us per factorization at N = 100 against a few us, and the stability sweeps
// and relaxed Gauss-Seidel tests need tens of thousands of fluid solves.) With the area given,
// the mass rows are linear in v, so Newton finds v exactly in the first step and p in the second.
//
// Use with implicit coupling: solve_window() never changes the committed state; commit() accepts
// the last solve; state()/restore() are the checkpoint.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cstdint>
#include <span>
#include <vector>

namespace partita {
class Config;
}

namespace partita::tube {

// v_in(t) = mean + amplitude sin(2 pi frequency t)     [m/s, m/s, Hz]
struct InletWaveform {
  double mean = 10.0;
  double amplitude = 3.0;
  double frequency = 5.0;
  double operator()(double t) const;
};

enum class Outlet { non_reflecting, fixed_pressure };

struct FluidOptions {
  double length = 10.0;  // m
  int cells = 100;
  InletWaveform inlet;
  Outlet outlet = Outlet::fixed_pressure;
  double outlet_pressure = 0.0;     // m^2/s^2: p_L (fixed-pressure) or its initial value
  double outlet_wave_speed = 0.0;   // m/s, c in the non-reflecting condition
  double initial_area = 1.0;        // m^2
  double initial_velocity = 10.0;   // m/s
  double initial_pressure = 0.0;    // m^2/s^2
  double newton_tolerance = 1e-10;  // on the scaled residual (see TubeFluid::residual_norm)
  int newton_max_iterations = 20;
};

// Reads the fluid's settings table; every error names file, key, value and accepted range.
FluidOptions read_fluid_options(const Config& settings);

using SparseMatrix = Eigen::SparseMatrix<double>;

class TubeFluid {
 public:
  struct State {
    double time = 0.0;             // s
    Eigen::VectorXd area;          // m^2, N cell values
    Eigen::VectorXd velocity;      // m/s, N+1 face values
    Eigen::VectorXd pressure;      // m^2/s^2, N cell values
    double outlet_pressure = 0.0;  // m^2/s^2, p_L
  };

  explicit TubeFluid(const FluidOptions& options);

  int cells() const { return n_; }
  double dx() const { return dx_; }
  const FluidOptions& options() const { return opt_; }
  std::vector<double> cell_centres() const;  // m, the interface points

  // Solves the window [t^n, t^n + dt] for the given end-of-window area A^{n+1} (N cell values);
  // returns p^{n+1} at the cell centres. Does not commit. Throws NumericalError (with the
  // Newton residual history) when Newton fails or the area is not positive and finite.
  const Eigen::VectorXd& solve_window(const Eigen::VectorXd& area_new, double dt);
  void commit();  // the last solve_window() becomes the committed state

  const State& state() const { return committed_; }  // checkpoint
  void restore(const State& s);                      // also discards any pending solve

  // Restart (protocol 2): the committed state (time, area, velocity, pressure, p_L) bit for bit,
  // as a checked blob (partita/interfaces/state.hpp) tagged with its format and the window it was
  // saved at (the start of that window). The committed state is all a window's solve depends on
  // (Newton starts from it), so a restored fluid continues bitwise as the saved one would.
  // load_state() throws partita::Error naming what did not match for a blob of another program,
  // format, window or grid size; it discards any pending solve, as restore() does.
  std::vector<std::uint8_t> save_state(std::uint64_t window) const;
  void load_state(std::span<const std::uint8_t> blob, std::uint64_t window);
  const State& pending() const { return pending_; }
  const std::vector<double>& newton_history() const { return history_; }

  // The discrete equations, for Newton here and for the monolithic solver and stability
  // analysis in tests/tube. Unknown vector x = (v_0..v_N, p_0..p_{N-1}); residual rows are
  // (inlet, momentum faces 1..N, mass cells 0..N-1). d_x = dR/dx, d_area = dR/dA^{n+1}
  // (either may be null). Old values come from the committed state.
  void assemble(const Eigen::VectorXd& area_new, const Eigen::VectorXd& x, double dt,
                Eigen::VectorXd& residual, SparseMatrix* d_x, SparseMatrix* d_area) const;
  // max-norm of the residual with each row divided by its natural size: inlet (V + dx/dt),
  // mass Aref (V + dx/dt), momentum Aref (V + dx/dt)^2, V = max|v|, Aref = max A (dimensionless).
  double residual_norm(const Eigen::VectorXd& residual, const Eigen::VectorXd& area_new,
                       const Eigen::VectorXd& x, double dt) const;
  Eigen::VectorXd pack(const Eigen::VectorXd& velocity, const Eigen::VectorXd& pressure) const;
  int velocity_index(int face) const { return face; }
  int pressure_index(int cell) const { return n_ + 1 + cell; }
  // Position of each unknown (and of its equation) in the interleaved, banded ordering.
  std::vector<int> band_ordering() const;
  // p_L at t^{n+1} for outlet-face velocity v_N, and d p_L / d v_N.
  double outlet_pressure(double v_outlet) const;
  double outlet_pressure_slope() const;

 private:
  FluidOptions opt_;
  int n_;
  double dx_;
  State committed_;
  State pending_;
  bool has_pending_ = false;
  std::vector<double> history_;
};

}  // namespace partita::tube
