#pragma once
// A standalone fluid case (TOML) for partita-fluid2d; the keys are documented in
// docs/fluid_ns2d.md and cases/turek_hron_cfd1/case.toml. Reading validates everything up front
// so a bad file fails before any work, with the file, key, value and accepted values named.
#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "partita/common/config.hpp"
#include "partita/ns2d/solver.hpp"

namespace partita::ns2d {

// Grid limits (docs/fluid_ns2d.md, "Grid limits"). Memory: about 2.2 kB per cell, measured
// (peak RSS of schaefer_turek_2d1 for 2 steps: 33 MB at 250 x 41, 362 MB at 1000 x 164, i.e.
// 2.14 kB per added cell; CHOLMOD's factors grow a little faster than the cells).
inline constexpr double kDefaultMaxCells = 4e6;  // about 9 GB
inline constexpr double kBytesPerCell = 2.2e3;

// How a body takes part in a coupled run (participant.hpp): none (held at rest by direct
// forcing), velocity (direct forcing at the partner's point velocities, returns the force),
// force (IFEM: the partner's point forces are spread, returns the point velocities).
enum class BodyCoupling { none, velocity, force };

// A rigid body held by direct forcing: a circle, a circle with a rectangular flag behind it
// (the Turek-Hron body, flag_length > 0), or a polygon (vertices non-empty: given, or the
// outline of a gmsh physical group, gmsh_body.hpp).
struct CircleBody {
  std::vector<std::array<double, 2>> vertices;  // m, polygon outline, counter-clockwise
  // shape = "gmsh": the file and group the outline came from; for a surface group also its
  // nodes with their HRZ-lumped areas (the points partita-solid's IFEM mode declares).
  std::filesystem::path geometry;
  std::string group;
  LagrangianPoints volume_points;
  double cx = 0.0, cy = 0.0;    // m
  double radius = 0.0;          // m
  double flag_length = 0.0;     // m, from the rightmost point of the circle
  double flag_thickness = 0.0;  // m
  // `forcing = "sharp"`: held fixed by sharp-interface forcing on the faces (sharp.hpp); the
  // delta-function keys below do not apply. Default "diffuse": Lagrangian points.
  bool sharp = false;
  // `continuity` of a sharp body: "cut" (default) counts the fluid part of each forced face
  // the outline crosses in its cells' continuity; "faces" the faces' own values (sharp.hpp).
  bool cut_continuity = true;
  // `interpolation` of a sharp body: "quadratic" (the default) or "linear"
  // reconstruction of the faces next to the wall (sharp.hpp).
  bool quadratic = true;
  DeltaKernel kernel = DeltaKernel::roma3;
  int forcing_iterations = 3;
  double point_spacing = 1.0;  // Lagrangian spacing, in grid spacings
  double retraction = 0.0;     // points moved inward by this many grid spacings (Breugem 2012)
  BodyCoupling coupling = BodyCoupling::none;  // `coupling`, participant runs only
  // `solid_density` (kg/m^3; force-coupled gmsh surface bodies only): the semi-implicit IFEM
  // pairing (partita-solid `ifem-semi-implicit`): the fluid solves with the mixture density
  // rho_bar of the body's volume points at the window start and adds the excess weight
  // (rho_s - rho_f) dV_k g (`[fluid] gravity`) to each point's force (participant.hpp).
  std::optional<double> solid_density;
  // `traction` of a velocity-coupled body (what participant.writes "traction" sends):
  // "forcing" (default) the direct-forcing force per arc length F_k / w_k; "stress" the fluid
  // stress sigma n at a probe point `traction_probe` grid spacings outside each current outline
  // point along its outward normal (participant.hpp, docs/fluid_ns2d.md "Participant modes").
  bool stress_traction = false;
  double traction_probe = 2.0;  // grid spacings
  // `traction_inertia`: "none" (default), "layer" (subtract the inertia of the fluid between
  // the outline and the probes; participant.hpp) or "layer-flux" (that and the momentum carried
  // through the moving probe polygon: the layer's whole momentum balance).
  bool traction_layer_inertia = false;
  bool traction_layer_flux = false;
};

// `[perturbation]` (standalone cases): a uniform acceleration (m/s^2) on the fluid inside a disk
// (centre m, radius m) during [start, start + duration) s, to start the shedding of a wake
// that would otherwise wait for round-off to grow (CFD3); the periodic state after it does not
// depend on it.
struct Perturbation {
  std::array<double, 2> acceleration{0.0, 0.0};
  std::array<double, 2> center{0.0, 0.0};
  double radius = 0.0;
  double start = 0.0;
  double duration = 0.0;
};

struct CaseSpec {
  std::filesystem::path file;
  double density = 1.0;                           // kg/m^3
  double viscosity = 0.0;                         // kinematic, m^2/s
  // `[fluid] gravity` (m/s^2): acts only through the excess weight (rho_s - rho_f) g of a body
  // with `solid_density`; the rho_f g part is balanced by the hydrostatic pressure, which p
  // leaves out (p is the pressure minus rho_f g.x, per rho_f). Needs such a body.
  std::array<double, 2> gravity{0.0, 0.0};
  double x0 = 0.0, y0 = 0.0, lx = 0.0, ly = 0.0;  // m
  int nx = 0, ny = 0;  // cells (uniform grid), or the counts the stretched grid came out with
  // `[grid] max_cells`: grids of more cells are refused before anything is allocated
  // (check_grid_size); the int index range of the operators is a limit no key lifts.
  double max_cells = kDefaultMaxCells;
  // Stretched grid ([grid] spacing, block_x, block_y, growth, max_spacing): when set, the
  // grid is uniform with this spacing over the block and grows geometrically outside it.
  std::optional<Stretch> stretch_x, stretch_y;
  // `[grid] pressure_solver` = "cholmod" (default) | "fft" (needs one uniform direction;
  // make_solver checks the grid, after the command-line overrides, and throws ConfigError).
  PressureMethod pressure_method = PressureMethod::cholmod;
  HelmholtzMethod helmholtz_method = HelmholtzMethod::automatic;  // `[grid] helmholtz_solver`
  BoundaryConditions bc;
  std::optional<Perturbation> perturbation;
  std::array<double, 2> initial_velocity{0.0, 0.0};  // m/s, `[initial] velocity` (periodic box)
  double mean_inflow = 0.0;        // m/s
  double ramp_time = 0.0;          // s
  double end_time = 0.0;           // s
  std::optional<double> fixed_dt;  // s
  // `[time] convection` = "ab2" (default) | "semi-implicit" (solver.hpp, ConvectionScheme);
  // cfl and max_cfl are its stability limit under AB2 (<= 1), its accuracy bound otherwise.
  ConvectionScheme convection = ConvectionScheme::ab2;
  double cfl = 0.5;
  double max_cfl = 0.8;
  double velocity_scale = 1.0;    // m/s, sets dt while the field is at rest
  double steady_tolerance = 0.0;  // relative change of the forces per second; 0 = off
  double viscous_number = 0.0;    // nu dt (1/dx_min^2 + 1/dy_min^2) <= this; 0 = no limit
  std::vector<CircleBody> bodies;
  std::filesystem::path output;  // folder, relative paths resolved against the case folder
  int forces_every = 1;
  int fields_every = 0;  // steps between HDF5 snapshots; 0 = the final state only
  std::optional<double> reference_drag, reference_lift;  // N/m
  bool participant = false;  // read as the settings of a coupled run (participant.hpp)
};

// Cells, unknowns and memory of an nx x ny grid against `max_cells` and the operators' int
// index range, before anything is allocated; `fail` receives the message (and throws).
void check_grid_size(double nx, double ny, double max_cells,
                     const std::function<void(const std::string&)>& fail);

// `participant`: the settings of a coupled run (participant.hpp): a `[participant]` table is
// accepted (read by read_participant_settings), the coupler owns time (`time.end`, `time.dt`,
// `time.steady_tolerance` and `[output]` are errors naming the key), `[[body]] coupling` is read.
CaseSpec read_case(const Config& root, bool participant = false);
// Grid size override "NXxNY" (command line): a uniform grid of that many cells, replacing the
// case's grid (stretched or not); throws ConfigError on a malformed value.
void override_cells(CaseSpec& spec, const std::string& text);
// Block spacing override (command line, m) for a stretched case; throws ConfigError on a
// uniform case or a bad value.
void override_spacing(CaseSpec& spec, const std::string& text);
// The grid the case describes (uniform, or stretched toward the bodies).
Grid make_grid(const CaseSpec& spec);
// Spacing under the bodies, m: the block spacing, or min(dx, dy) on a uniform grid.
double body_spacing(const CaseSpec& spec);

// Builds the solver, the initial field (at rest) and the bodies.
std::unique_ptr<Solver> make_solver(const CaseSpec& spec);

}  // namespace partita::ns2d
