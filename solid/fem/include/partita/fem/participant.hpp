#pragma once
// partita-solid as a participant of a coupled run (`fsi run`; docs/solid_fem.md, section
// "Participant modes"). The solid's settings are those of the standalone program plus a
// `[participant]` table:
//
//   mode = "dirichlet-neumann" | "ifem" | "ifem-semi-implicit"
//
// Dirichlet-Neumann (DirichletNeumannSolid): mesh `interface` = the nodes of the boundary group
//   `participant.interface` (2D coordinates), reads `traction` (Pa, 2 components per node,
//   integrated consistently over the reference facets as a dead load), writes `displacement`
//   and `velocity` (m, m/s, 2 components) at the end of the window; with
//   `participant.geometry_fields = true` also the constant `normal` (outward unit, 2 components)
//   and `weight` (int N_a dA, m). Generalized-alpha with `participant.substeps` steps per window;
//   the load at the generalized-alpha point t_{n+1-af} is interpolated linearly between the
//   traction of the previous window and the one received. Checkpoints: (u, v, a, t, last load).
//
// Immersed, IFEM (ImmersedSolid; Zhang, Gerstenberger, Wang & Liu 2004,
//   doi:10.1016/j.cma.2003.12.044): mesh `solid` = every node of the body (2D), reads `velocity`
//   (m/s, 2 components: the fluid's velocity interpolated at the nodes), writes `force` (N/m per
//   unit depth, 2 components): the force each node exerts on the fluid,
//       F = -( f_int(u) + (rho_s - rho_f) M a ) + int N (rho_s - rho_f) g dV        (ifem)
//       F = -f_int(u) (semi-implicit)
//   i.e. the nodal (weak) form of f^FSI = -(rho_s - rho_f) dv/dt + div(sigma_s) + (rho_s - rho_f) g
//   without its -div sigma_f term (the whole fluid stress inside the solid, pressure included,
//   left out: IFEM's nearly incompressible solid; compressible materials get a warning). The
//   displacement follows the trapezoidal rule u_{n+1} = u_n + dt (v_n + v_{n+1})/2 (second
//   order) and a = (v_{n+1} - v_n)/dt (second order at the window's midpoint t_{n+1/2}): F mixes
//   the two time levels, so as F(t_{n+1}) it is FIRST order (the inertia lags dt/2; measured,
//   Ifem.ForceIsFirstOrderInTheWindowSize). The body's nodes are every node of an element
//   (tri6 and quad8 corners included, whose int N_a dV is 0 or negative). Optional constant
//   field `weight` (m^2): the HRZ-lumped nodal area (Model::lumped_volumes: positive, sums to
//   the body's area). Checkpoints: (u, v, t).
//
// Both modes declare themselves restartable (protocol 2): their state at the start of a window
// goes to the coupler's restart checkpoints and comes back on `fsi run --restart`.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "partita/common/config.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/dynamic_solver.hpp"

namespace partita {
class Participant;
}

namespace partita::fem {

enum class CouplingMode { dirichlet_neumann, ifem, ifem_semi_implicit };

struct ParticipantSettings {
  CouplingMode mode = CouplingMode::dirichlet_neumann;
  std::string interface_group = "interface";  // Dirichlet-Neumann: the wetted boundary group
  int substeps = 1;                           // generalized-alpha steps per coupling window
  bool geometry_fields = false;               // also write `normal` (DN) and `weight`
  double fluid_density = 0.0;                 // kg/m^3, IFEM: rho_f
};

// Reads the `participant` table of the solid's settings (defaults when absent) and checks it
// against the rest: the errors name the key and how to fix it.
ParticipantSettings read_participant_settings(const Config& settings);

// The solid case as a participant sets it up: no time step or end time of its own (the coupler
// owns time), rigid modes allowed for IFEM, the `participant` table accepted.
SolidCase setup_participant_case(const Config& settings, const ParticipantSettings& ps);

// Dirichlet-Neumann: the solid's dynamic response to a traction on its wetted boundary.
class DirichletNeumannSolid {
 public:
  // sc: from setup_participant_case (analysis = "dynamic", generalized-alpha). Throws a
  // ConfigError naming `participant.interface` when the group is missing (listing the mesh's
  // groups) or not a boundary curve.
  DirichletNeumannSolid(SolidCase& sc, const ParticipantSettings& ps, const Config& settings);

  std::size_t points() const { return nodes_.nodes.size(); }
  const std::vector<double>& coordinates() const { return coords_; }  // x0 y0 x1 y1 ...
  std::vector<double> normals() const;                                // point-major
  std::vector<double> weights() const;
  std::vector<double> displacement() const;  // at the interface nodes, point-major
  std::vector<double> velocity() const;

  // Sets the time step window / substeps and starts from rest (call once, before the first
  // window; the traction of the first window is also the load at t = 0).
  void start(double window_size);
  // Solves one window from the current state under `traction` (Pa, point-major, at the end of
  // the window). Throws partita::Error when the size is not 2 x points().
  void solve_window(std::span<const double> traction);
  void save_checkpoint();
  void restore_checkpoint();
  // Restart (protocol 2; participant_state.cpp, partita_fem_participant): the state at the start
  // of window `window` as a partita::StateWriter blob, and back (after start()). A blob of
  // another mode, mesh size or window is refused with an Error naming what did not match.
  std::vector<std::uint8_t> save_state(std::uint64_t window) const;
  void restore_state(std::span<const std::uint8_t> blob, std::uint64_t window);

  const GeneralizedAlpha& integrator() const { return *ga_; }
  const Model& model() const { return model_; }

 private:
  Eigen::VectorXd load_of(std::span<const double> traction) const;  // all DOFs, N/m
  SolidCase& sc_;
  const Model& model_;
  std::string group_;
  int substeps_ = 1;
  Model::BoundaryNodes nodes_;
  std::vector<double> coords_;
  std::unique_ptr<GeneralizedAlpha> ga_;
  Eigen::VectorXd last_load_;  // interface load at the end of the last window (all DOFs)
  bool started_ = false, have_load_ = false;
  struct Checkpoint {
    GeneralizedAlpha::State state;
    Eigen::VectorXd last_load;
    bool have_load = false;
  };
  std::unique_ptr<Checkpoint> checkpoint_;
};

// IFEM: the solid moves with the fluid's velocity at its nodes and returns the interaction force.
class ImmersedSolid {
 public:
  // Throws a ConfigError for settings IFEM does not take (Dirichlet, traction and pressure
  // conditions: the solid is immersed and moves with the fluid).
  ImmersedSolid(SolidCase& sc, const ParticipantSettings& ps, const Config& settings);

  std::size_t points() const { return nodes_.size(); }
  const std::vector<double>& coordinates() const { return coords_; }  // x0 y0 x1 y1 ...
  std::vector<double> weights() const;  // HRZ-lumped nodal area (> 0, sums to the area), m^2

  // Integrates the window: u += dt (v_n + v_{n+1}) / 2, a = (v_{n+1} - v_n) / dt, and
  // evaluates force() at the new state. velocity: point-major, size 2 x points().
  void solve_window(std::span<const double> velocity, double dt);
  // The force on the fluid at the current state (point-major, N/m); before the first window,
  // the state at rest.
  std::vector<double> force() const { return force_; }
  const Eigen::VectorXd& u() const { return u_; }  // all DOFs
  const Eigen::VectorXd& v() const { return v_; }  // all DOFs, the last velocity received
  // The parts of force() (all DOFs, N/m): f_int(u), (rho_s - rho_f) M a, buoyant gravity.
  const Eigen::VectorXd& internal_force() const { return f_int_; }
  const Eigen::VectorXd& excess_inertia() const { return inertia_; }
  const Eigen::VectorXd& buoyant_gravity() const { return gravity_; }
  double time() const { return t_; }

  void save_checkpoint();
  void restore_checkpoint();
  // Restart blobs, as for DirichletNeumannSolid.
  std::vector<std::uint8_t> save_state(std::uint64_t window) const;
  void restore_state(std::span<const std::uint8_t> blob, std::uint64_t window);

 private:
  void evaluate(const Eigen::VectorXd& a);
  const Model& model_;
  CouplingMode mode_;
  double rho_f_;
  std::vector<std::size_t> nodes_;  // declared points -> mesh nodes
  std::vector<double> coords_;
  Eigen::VectorXd u_, v_, f_int_, inertia_, gravity_;
  std::vector<double> force_;
  double t_ = 0.0;
  struct Checkpoint {
    Eigen::VectorXd u, v;
    double t;
    std::vector<double> force;
    Eigen::VectorXd f_int, inertia;  // so the diagnostic getters are restored too
  };
  std::unique_ptr<Checkpoint> checkpoint_;
};

// IFEM drops the fluid's stress inside the solid, which holds for a nearly incompressible
// solid (docs/solid_fem.md): one warning (not an error) per [[materials]] table whose Poisson
// ratio (given, or Mooney-Rivlin's lambda / (2 (lambda + mu))) is below this. ImmersedSolid
// prints them to stderr (the participant's log).
inline constexpr double kIfemMinPoissonRatio = 0.45;
std::vector<std::string> ifem_material_warnings(const Config& settings);

// The coupled run: declares the mesh, exchanges fields window by window, saves and restores
// checkpoints when the coupler asks. Returns 0; errors throw (run_participant reports them).
int run_solid_participant(Participant& participant, const Config& settings);

}  // namespace partita::fem
