#pragma once
// partita-fluid2d as a participant of a coupled run (`fsi run`; docs/fluid_ns2d.md, section
// "Participant modes"). The settings are a standalone fluid case (read_case(root, true): no
// `time.end`, `time.dt`, `time.steady_tolerance` or `[output]`, since the coupler owns time and the
// run folder) plus a `[participant]` table:
//
//   mesh         name of the declared interface mesh (default "interface")
//   substeps     fluid steps per coupling window (default 0: the fewest equal steps within the
//                CFL limit `time.cfl`, chosen at the start of each window; a window whose flow
//                then exceeds `time.max_cfl` is solved again from its start with twice as many)
//   fields_every windows between HDF5/XDMF field snapshots in the run folder (default 0: none)
//   writes       the fields it writes (they must be named before the handshake): velocity mode
//                any of "force", "traction", "normal", "weight" (default ["force"]); force
//                mode ["velocity"]
//
// Exactly one [[body]] has `coupling = "velocity"` or `"force"`; its Lagrangian points, in their
// order, are the mesh (2D), written to `<name>.interface.csv` (x, y, weight) in the run folder,
// and, for an outline, its segments (interface_segments(): the closed polygon through the points
// in order). A force-coupled gmsh body of a surface group declares its volume points instead (the
// mesh nodes in ascending order, weight = HRZ area in m^2: partita-solid's IFEM points; no
// segments). The partner may declare other points: the coupler maps its fields onto these, so
// every field the fluid reads has 2 values per point of its own mesh.
// Other bodies (`coupling = "none"`, the default) are held at rest.
//
// velocity (direct forcing): reads `velocity` (m/s, 2 components per point) and optionally
//   `displacement` (m from the reference points; without it the points stay where they are);
//   writes `force` and/or `traction`. Within a window of n substeps the target velocity and the
//   position at substep end t_j = t0 + j W/n are interpolated linearly between the window's start
//   values (the end values of the last accepted window; at rest at the reference position before
//   the first) and the values received. `force` (N/m per unit depth, fluid ON body) is the window
//   average of the per-point force (Uhlmann 2005 eq. 13, per point)
//       F_k = rho [ -F^dir_k dV_k + A_k (U_k(t_j) - U_k(t_{j-1})) / dt ],
//   A_k = inertia_shares() (the inertia of the fluid inside the body, exact for affine point
//   velocities), i.e. its impulse over the window divided by W. `traction` (Pa, what
//   partita-solid's Dirichlet-Neumann mode reads), by the body's `traction` key:
//     "forcing" (default)  F_k / w_k with w_k = dV_k / h the point's arc length: sum_k t_k w_k is
//                          the momentum-balance force exactly;
//     "stress"             the window average over the substeps of sigma(P_k) n_k, sigma =
//                          -p I + mu (grad u + grad u^T) (stress.hpp) at the probe point
//                          P_k = X_k + d n_k, n_k the outward normal of the current outline at
//                          X_k and d = `traction_probe` grid spacings (default 2): just beyond
//                          the kernel's half width (1.5 h for roma3), where the field is the
//                          fluid's own and not the smeared forcing layer (docs/fluid_ns2d.md,
//                          "Stress traction", for the measured gap to the momentum balance).
//                          With `traction_inertia = "layer"` less the rate of change of the
//                          momentum of the fluid between the outline and the probes (sampled
//                          across the layer before and after each substep): the probe polygon
//                          encloses that fluid too, and a flag's faces carry it along, so
//                          without the term the solid bears it as a negative mass. With
//                          "layer-flux" also less the momentum flux rho u ((u - U_k).n_k)
//                          through the probe polygon, which moves with the outline point's
//                          velocity U_k: with both, the layer's momentum balance is whole.
//   `normal` (2 per point) and `weight` (1 per point, m): the outward unit normal and the arc
//   length (half the chords beside the point) of the outline at the window's end positions.
// force (IFEM, Zhang et al. 2004): reads `force` (N/m, what each point exerts ON the fluid, as
//   partita-solid's IFEM mode writes it), spread over the whole window at the window-start
//   positions X_n, and optionally `displacement` (then X_n = X_ref + displacement); writes
//   `velocity` = J u at the end of the window at X_n. Without `displacement` the points move by
//   the trapezoid rule with the velocities returned, X_{n+1} = X_n + W (U_n + U_{n+1}) / 2
//   (partita-solid's IFEM update, so both sides agree on positions without exchanging them).
//   With the body's `solid_density` rho_s (semi-implicit IFEM, partita-solid mode
//   `ifem-semi-implicit`, whose force is -f_int only): at each window start the solver gets the
//   mixture density of the points X_n (Solver::set_solid, dV_k = the HRZ areas) and each point's
//   force gains the excess weight (rho_s - rho_f) dV_k g (`[fluid] gravity`); `force()` is then
//   what was spread (partner's force + weight).
//
// A sharp coupled body (`forcing = "sharp"`, `coupling = "velocity"`; docs/fluid_ns2d.md, "A
//   sharp coupled body"): its points are the vertices of its outline resampled at about h/2
//   (sharp_interface_outline; a polygon's corners kept), closed, with the segments above. Each
//   substep the outline at the interpolated displacement, with the interpolated velocities as
//   its vertex velocities, is passed to Solver::move_sharp_body before the step; `traction`
//   is the window average of Solver::sharp_traction(i, rho).traction per vertex (Pa), `force`
//   that of its per-vertex force (N/m), `normal` and `weight` as above. body_forces() holds the
//   window average of SharpBody::body_force (the momentum balance, as for the fixed sharp
//   bodies). A restored window first moves the body back to its window-start outline and
//   velocities, then restores the solver (whose State holds the held momentum and fresh faces).
//
// Checkpoints (implicit coupling) and restart blobs (protocol 2) hold the solver state
// (Solver::State) and the window-start values above: a window solved again repeats the first
// pass bit for bit.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "partita/common/config.hpp"
#include "partita/ns2d/case.hpp"

namespace partita {
class Participant;
}

namespace partita::ns2d {

struct ParticipantSettings {
  std::string mesh = "interface";
  int substeps = 0;  // 0: from the CFL limit
  int fields_every = 0;
  std::vector<std::string> writes;  // empty: the coupled body's default
};
// Reads `[participant]` (defaults when absent); errors name the key.
ParticipantSettings read_participant_settings(const Config& settings);

// The area each outline point carries for the inertia of the fluid inside the body (m^2):
//   A_k = area (T_{k-1,k} + T_{k,k+1}) / (2 A_pts),  T_{k,k+1} the signed area of the triangle
//   (c, X_k, X_{k+1}), c the area centroid of the point polygon, A_pts = sum_k T_{k,k+1}.
// Then sum_k A_k U_k = area x (mean of U over the point polygon) exactly for every affine point
// velocity U(X) = U_0 + B X: int U over triangle (c, X_k, X_{k+1}) is T (U(c) + U_k + U_{k+1})/3
// and sum_k T U(c) = A_pts U(c) = int U over the polygon, c being its centroid. Throws when the
// points enclose no area.
std::vector<double> inertia_shares(const LagrangianPoints& points, double area);

// The interface outline of a sharp coupled body (m, counter-clockwise, no closing repeat):
// every edge of `vertices` split into the fewest equal pieces of at most `spacing` (m); the
// vertices are kept, in order.
std::vector<std::array<double, 2>> resample_outline(const std::vector<std::array<double, 2>>& vertices,
                                                    double spacing);
// The outline a sharp coupled [[body]] declares: a polygon's vertices, or the circle (with its
// flag) at vertices about `spacing` apart, resampled at `spacing` (resample_outline).
std::vector<std::array<double, 2>> sharp_interface_outline(const CircleBody& body, double spacing);

class CoupledFluid {
 public:
  // spec: read_case(settings, true). Throws ConfigError unless exactly one body is coupled.
  CoupledFluid(const CaseSpec& spec, const ParticipantSettings& ps);
  ~CoupledFluid();

  BodyCoupling mode() const { return mode_; }
  std::size_t points() const { return ref_.size(); }
  const std::vector<double>& reference_coordinates() const { return ref_xy_; }  // point-major
  const std::vector<double>& weights() const { return weight_; }  // m (arc length), IFEM volume: m^2
  double density() const { return spec_.density; }
  const CaseSpec& spec() const { return spec_; }

  // One window [t, t + W]: velocity mode needs `velocity`, force mode `force`; `displacement`
  // may be empty (not read). Point-major, 2 per point; sizes and finiteness are checked (the
  // error names the field and the point). Throws NumericalError when participant.substeps
  // violates the CFL limit `time.max_cfl`.
  void solve_window(double window_size, std::span<const double> velocity,
                    std::span<const double> displacement, std::span<const double> force);

  const std::vector<double>& force() const { return force_; }        // N/m per point
  // Pa per point: the body's `traction` choice (forcing_traction() or stress_traction()).
  std::vector<double> traction() const;
  std::vector<double> forcing_traction() const;  // F_k / w_k, Pa
  // Velocity mode: the window average of sigma(P_k) n_k over the last window's substeps, Pa
  // (computed in every window; `traction = "stress"` sends it). A sharp coupled body: the
  // window average of Solver::sharp_traction's per-vertex traction (what traction() sends).
  const std::vector<double>& stress_traction() const { return stress_; }
  // Velocity mode: the coupled body's points at the end of the last window (reference +
  // displacement), their outward unit normals and arc-length weights (m), point-major.
  std::vector<double> current_positions() const;
  std::vector<double> current_normals() const;
  std::vector<double> current_weights() const;
  // The interface's segments as index pairs into the declared points: a closed polygon
  // (0,1), (1,2), ..., (n-1,0) for an outline; empty for a force-coupled body's volume points.
  std::vector<std::uint32_t> interface_segments() const;
  // Force of the fluid on each [[body]] of the case, in its order (N/m per unit depth, fluid
  // density rho): the window average over the last window's substeps of each step's force
  // (sharp: SharpBody::body_force; diffuse at rest: DirectForcing::body_force; the coupled body:
  // total_force() in velocity mode, minus it in force mode, the points' force on the fluid being
  // the solid's on the fluid). Their sum: total_body_force(). Zero before the first window.
  const std::vector<std::array<double, 2>>& body_forces() const { return body_forces_; }
  std::array<double, 2> total_body_force() const;
  std::size_t coupled_body() const { return coupled_; }  // its index in the case's [[body]] list
  const std::vector<double>& velocity() const { return velocity_; }  // force mode, m/s
  // Force mode, the point positions after the last window: without a `displacement` field the
  // trapezoid update X_{n+1} = X_n + W (U_n + U_{n+1})/2 (U_0 = 0); with one, X_ref + the
  // displacement that window was given, i.e. the positions the force was spread at (X_n).
  const std::vector<double>& positions() const { return x_; }
  std::array<double, 2> total_force() const;  // velocity: on the body; force: on the fluid
  // rho int u dA of the fluid, N s/m; with `solid_density` the mixture's rho_f sum_f r_f u_f V_f
  // (r = rho_bar/rho_f of the last window's start points).
  std::array<double, 2> momentum() const;
  double courant() const { return courant_; }
  double slip() const { return slip_; }
  int substeps() const { return substeps_; }
  Solver& solver() { return *solver_; }
  const Solver& solver() const { return *solver_; }

  void save_checkpoint();
  void restore_checkpoint();
  // Restart (participant_state.cpp): the state at the start of window `window` as a
  // partita::StateWriter blob, and back; a blob of another mode, grid, point count or window is
  // refused with an Error naming the mismatch.
  std::vector<std::uint8_t> save_state(std::uint64_t window) const;
  void restore_state(std::span<const std::uint8_t> blob, std::uint64_t window);

 private:
  // What a window reads from the windows before it. Not in it: the DirectForcing body's own
  // inertia bookkeeping (immersed.hpp: inertia_, mean_target_, have_mean_, which feed only
  // DirectForcing::body_force()); the participant never calls body_force(), it computes the
  // inertia term itself from u_start and the substep velocities (Memory), and place_body()
  // builds a new DirectForcing for each moved substep. So "a restored window repeats bit for bit"
  // holds for everything the participant writes, not for body_force() read on its bodies.
  struct Memory {
    Solver::State solver;
    std::vector<double> u_start, d_start;  // velocity mode: window-start values
    std::vector<double> x, u_last;         // force mode: X_n, U_n
    int substeps = 0;
  };
  Memory memory() const;
  void set_memory(const Memory& m);
  int choose_substeps(double window_size, std::span<const double> velocity) const;
  void attempt(double window_size, int steps, std::span<const double> velocity,
               std::span<const double> displacement, std::span<const double> force);
  void place_body(const std::vector<double>& xy, const Vec& ux, const Vec& uy);
  void check_input(const char* field, std::span<const double> v) const;
  // Velocity mode: sigma(X_k + d n_k) n_k at the points `xy` from the current field, Pa.
  // sigma(P_k) n_k (w^P_k / w_k) at the probes of outline xy; with `dmdt` (per point, N/m^2:
  // the rate of change of the layer's momentum per unit outline length), less it; with
  // `body_velocity` (the outline points' U_k), less rho u ((u - U_k).n_k) (w^P_k / w_k) too.
  std::vector<double> stress_at(const std::vector<double>& xy,
                                const std::vector<double>* dmdt = nullptr,
                                const std::vector<double>* body_velocity = nullptr) const;
  // rho A_k u(X_k + d/2 n_k) / w_k per point (kg/(m s) per unit depth): the momentum of the
  // fluid between outline xy and its probe polygon beside point k, A_k = d (w_k + w^P_k) / 2,
  // per unit outline length (midpoint rule across the layer).
  std::vector<double> layer_momentum(const std::vector<double>& xy) const;
  // Adds each step's force on every body that is not the coupled one to `sum` (N/m).
  void add_fixed_body_forces(std::vector<std::array<double, 2>>& sum) const;
  // The sharp coupled body (participant_sharp.cpp): set up in the constructor, one window's
  // substeps (`step(j)` takes substep j), and its move back to a window-start outline.
  void setup_sharp(const CircleBody& body);
  void sharp_window(int steps, std::span<const double> velocity, std::span<const double> displacement,
                    const std::function<void(int)>& step, std::vector<std::array<double, 2>>& fixed);
  void place_sharp(const std::vector<double>& displacement, const std::vector<double>& velocity);

  CaseSpec spec_;
  ParticipantSettings ps_;
  BodyCoupling mode_ = BodyCoupling::velocity;
  std::unique_ptr<Solver> solver_;
  std::size_t body_index_ = 0;  // velocity mode: index into solver_->bodies()
  LagrangianPoints ref_;        // reference points (dV per point)
  std::vector<double> ref_xy_, weight_;
  DeltaKernel kernel_ = DeltaKernel::roma3;
  int iterations_ = 3;
  double area_ = 0.0;
  std::vector<double> u_start_, d_start_, x_, u_last_;
  int substeps_ = 0;
  std::vector<double> force_, velocity_;
  double courant_ = 0.0, slip_ = 0.0;
  double solid_density_ = 0.0;  // kg/m^3, > 0: the body's `solid_density` (semi-implicit IFEM)
  std::unique_ptr<Memory> checkpoint_;
  // Where each [[body]] lives in the solver: sharp (index into sharp_bodies()) or diffuse
  // (index into bodies()); the coupled body's slot is not used.
  struct Slot {
    bool sharp = false;
    std::size_t index = 0;
  };
  std::vector<Slot> slots_;
  std::size_t coupled_ = 0;
  bool outline_ = true;                // the declared points are an outline (not volume points)
  bool stress_traction_ = false;       // the coupled body's `traction = "stress"`
  double probe_ = 0.0;                 // m, the stress probes' distance outside the outline
  bool layer_inertia_ = false;         // `traction_inertia = "layer"` or "layer-flux"
  bool layer_flux_ = false;            // `traction_inertia = "layer-flux"`
  std::vector<double> stress_;         // Pa per point, velocity mode
  std::vector<std::array<double, 2>> body_forces_;
  bool sharp_ = false;           // the coupled body is sharp (moved by Solver::move_sharp_body)
  std::size_t sharp_index_ = 0;  // its index in solver_->sharp_bodies()
  std::array<double, 2> sharp_force_{0.0, 0.0};  // N/m: window average of its body_force
};

// The coupled loop: declares the mesh, exchanges the fields of the coupled body's mode window
// by window, saves and restores checkpoints and restart state. Returns 0; errors throw.
int run_fluid_participant(Participant& participant, const Config& settings);

}  // namespace partita::ns2d
