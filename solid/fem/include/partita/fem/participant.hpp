#pragma once
// partita-solid as a participant of a coupled run (`fsi run`; docs/solid_fem.md, section
// "Participant modes"). The solid's settings are those of the standalone program plus a
// `[participant]` table:
//
//   mode = "dirichlet-neumann" | "ifem" | "ifem-semi-implicit"
//
// Dirichlet-Neumann (DirichletNeumannSolid): mesh `interface` = the nodes of the boundary group
//   `participant.interface` (2D coordinates; segments() gives its facets as point pairs). Reads
//   `participant.reads` = "traction" (default; Pa, 2 components per node) or "force" (nodal
//   forces, N/m per unit depth, 2 components per node, what a conservative mapping produces:
//   added to the load vector as they are, no integration). A traction is integrated with
//   `participant.load` = "follower" (default: a Cauchy traction, force per CURRENT length, on
//   the current facets, with its tangent in Newton; what a fluid computes on the deformed
//   interface) or "dead" (over the reference facets). Writes `displacement` and `velocity` (m,
//   m/s, 2 components) at the end of the window; with `participant.geometry_fields = true` also
//   the constant `normal` (outward unit, 2 components) and `weight` (int N_a dA, m), both of
//   the reference configuration. Generalized-alpha with `participant.substeps` steps per
//   window; the input at the generalized-alpha point t_{n+1-af} is interpolated linearly
//   between the previous window's and the one received. Checkpoints: (u, v, a, t, last input).
//   A free body (no [[dirichlet]]) is accepted: the mass restrains its rigid modes.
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
//   the body's area). [[dirichlet]] clamps: their DOFs keep the prescribed displacement (the
//   velocity read there is replaced by 0) and their force is the same formula, i.e. minus the
//   nodal residual of the full system there, which holds the reaction the clamp needs: the
//   fluid sees the clamp. Checkpoints: (u, v, t).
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
// Dirichlet-Neumann: what the solid reads (participant.reads) and, for a traction, on which
// configuration it is integrated (participant.load).
enum class InterfaceReads { traction, force };
enum class InterfaceLoad { follower, dead };

struct ParticipantSettings {
  CouplingMode mode = CouplingMode::dirichlet_neumann;
  std::string interface_group = "interface";  // Dirichlet-Neumann: the wetted boundary group
  int substeps = 1;                           // generalized-alpha steps per coupling window
  bool geometry_fields = false;               // also write `normal` (DN) and `weight`
  double fluid_density = 0.0;                 // kg/m^3, IFEM: rho_f
  InterfaceReads reads = InterfaceReads::traction;  // Dirichlet-Neumann
  InterfaceLoad load = InterfaceLoad::follower;     // Dirichlet-Neumann, reads = traction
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
  // The interface's boundary facets as segments, 2 indices per segment into the declared points
  // (0 .. points()-1, the order of coordinates()): linear facets give one segment, quadratic
  // (3-node) facets two, split at the midside node; each oriented counterclockwise about the
  // body (the body on its left, outward normal (tau_y, -tau_x)), in the group's facet order.
  std::vector<std::uint32_t> segments() const { return segments_; }
  const char* reads_field() const {
    return reads_ == InterfaceReads::force ? "force" : "traction";
  }

  // Sets the time step window / substeps and starts from rest (call once, before the first
  // window; the traction of the first window is also the load at t = 0).
  void start(double window_size);
  // Solves one window from the current state under the field read at the end of the window
  // (point-major): `traction` (Pa) or, with participant.reads = "force", nodal forces (N/m).
  // Throws partita::Error when the size is not 2 x points() or a value is not finite.
  void solve_window(std::span<const double> values);
  void save_checkpoint();
  void restore_checkpoint();
  // Restart (protocol 2; participant_state.cpp, partita_fem_participant): the state at the start
  // of window `window` as a partita::StateWriter blob, and back (after start()). A blob of
  // another mode, mesh size or window is refused with an Error naming what did not match.
  std::vector<std::uint8_t> save_state(std::uint64_t window) const;
  void restore_state(std::span<const std::uint8_t> blob, std::uint64_t window);

  const GeneralizedAlpha& integrator() const { return *ga_; }
  const Model& model() const { return model_; }
  // The most Newton iterations a step of the last window took (diagnostics and tests).
  int newton_iterations() const { return newton_iterations_; }

 private:
  // The window-end input as all DOFs: dead traction and force: the load vector (N/m);
  // follower traction: the nodal traction (Pa), integrated at every Newton iterate.
  Eigen::VectorXd load_of(std::span<const double> values) const;
  // Loads the integrator with the input at s in [0, 1] between the window's ends f0 and f1.
  void apply_load(const Eigen::VectorXd& f0, const Eigen::VectorXd& f1, double s);
  SolidCase& sc_;
  const Model& model_;
  std::string group_;
  int substeps_ = 1;
  InterfaceReads reads_ = InterfaceReads::traction;
  InterfaceLoad load_ = InterfaceLoad::follower;
  Model::BoundaryNodes nodes_;
  std::vector<double> coords_;
  std::vector<std::uint32_t> segments_;
  std::unique_ptr<GeneralizedAlpha> ga_;
  Eigen::VectorXd last_load_;  // load_of() of the last window's input (all DOFs)
  bool started_ = false, have_load_ = false;
  int newton_iterations_ = 0;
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
  // Throws a ConfigError for settings IFEM does not take (traction and pressure conditions:
  // the solid is immersed and loaded through the fluid). [[dirichlet]] clamps are taken: their
  // DOFs keep the prescribed displacement whatever velocity the fluid sends for them.
  ImmersedSolid(SolidCase& sc, const ParticipantSettings& ps, const Config& settings);

  std::size_t points() const { return nodes_.size(); }
  const std::vector<double>& coordinates() const { return coords_; }  // x0 y0 x1 y1 ...
  std::vector<double> weights() const;  // HRZ-lumped nodal area (> 0, sums to the area), m^2

  // Integrates the window: u += dt (v_n + v_{n+1}) / 2, a = (v_{n+1} - v_n) / dt, and
  // evaluates force() at the new state. velocity: point-major, size 2 x points(); at clamped
  // DOFs it is replaced by the clamp's (0: the Dirichlet values are constant in time).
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
