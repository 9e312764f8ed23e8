#pragma once
// Builds a solid problem from its settings table (docs/solid_fem.md lists every key):
//   mesh, materials per physical group, Dirichlet and traction conditions, gravity, the static
//   solver's options and the output points. Every value goes through partita::Config, so a bad
//   key, value or group name is a ConfigError naming the file and key.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "partita/common/config.hpp"
#include "partita/fem/dynamic_solver.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/ida_integrator.hpp"
#include "partita/fem/model.hpp"
#include "partita/fem/reactions.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {

enum class Analysis { static_equilibrium, dynamic };
// dynamic.integrator: fixed-step generalized-alpha, or adaptive SUNDIALS IDA (BDF).
enum class DynamicIntegrator { generalized_alpha, ida };

// An output point: a mesh node, or a point inside a body element whose value is interpolated
// by that element's shape functions at the point's reference coordinates.
struct Probe {
  std::string name;
  std::size_t node = 0;  // the node at the point; for an interpolated point the nearest node
  std::array<double, 3> position{};  // reference position, m
  std::vector<std::size_t> nodes;    // the nodes the value comes from ({node} at a node)
  std::vector<double> weights;       // their shape-function values at the point (sum 1)
  bool at_node() const { return nodes.size() == 1; }
  // Component k of a nodal field (all DOFs, dim per node) at the point.
  double value(const Eigen::VectorXd& field, int dim, int k) const {
    double v = 0.0;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      v += weights[i] * field(static_cast<Eigen::Index>(nodes[i]) * dim + k);
    return v;
  }
};

struct SolidCase {
  MeshSource mesh_source;
  std::unique_ptr<Model> model;
  Analysis analysis = Analysis::static_equilibrium;
  StaticLoads loads;
  StaticOptions statics;  // max_cutbacks = kDefaultMaxCutbacks unless `static.max_cutbacks`
  DynamicOptions dynamics;  // analysis = "dynamic": from rest, undeformed, loads on at t = 0
  DynamicIntegrator integrator = DynamicIntegrator::generalized_alpha;
  IdaOptions ida;         // integrator = "ida"; then dynamics.time_step is the output interval
  double end_time = 0.0;  // s
  int output_every = 1;   // write the output points every this many time steps
  std::vector<Probe> probes;
  std::string points_csv = "points.csv";  // file name in the output folder
  std::string fields;                     // HDF5+XDMF stem in the output folder, "" = none
  int fields_every = 10;                  // dynamic: write fields every this many steps
  std::vector<DirichletGroup> dirichlet;  // the [[dirichlet]] tables in case order
  std::string reactions_csv = "reactions.csv";  // output.reactions: "" = none
  std::array<double, 3> reactions_point{};      // m, the moment point
};

// Overrides of case keys (tests and convergence studies run one case at several resolutions).
// `mesh.max_elements` default: a .geo whose element estimate at `mesh.size` is above it is
// refused before meshing (docs/solid_fem.md, "Limits"); a guard against a mistyped size.
inline constexpr double kDefaultMaxElements = 2e6;
// `static.max_cutbacks` default: a failed load increment is halved up to 8 times (1/256 of it).
inline constexpr int kDefaultMaxCutbacks = 8;

struct CaseOverrides {
  std::optional<double> size;       // mesh.size, m
  std::optional<int> order;         // mesh.order
  std::optional<double> time_step;  // dynamic.time_step, s
  std::optional<double> end_time;   // dynamic.end_time, s
  // An immersed (IFEM) participant moves with the fluid and may have no Dirichlet condition.
  Model::RigidModes rigid_modes = Model::RigidModes::must_be_restrained;
  // Extra top-level keys a caller reads itself (the participant's `participant` table).
  std::vector<std::string> extra_keys;
};

SolidCase setup_solid_case(const Config& settings, const CaseOverrides& overrides = {});

// Mean = (max + min)/2, amplitude = (max - min)/2 over the last period, and frequency = 1/period
// (Turek & Hron's convention) of a sampled signal. The period is the time between the last two
// maxima (peaks refined by a parabola through three samples); mean_frequency averages over all
// maxima, less sensitive to higher modes riding on the fundamental. With `window`, max and min
// are taken over that time interval instead (use the last period of u_y for u_x, which
// oscillates at twice the frequency with secondary extrema).
struct PeriodicStats {
  double mean = 0.0, amplitude = 0.0, frequency = 0.0, mean_frequency = 0.0;
  int periods = 0;
  std::array<double, 2> last_period{};  // s
};
PeriodicStats periodic_stats(const std::vector<double>& t, const std::vector<double>& y,
                             const std::optional<std::array<double, 2>>& window = {});

// The node at `position` (within 1e-8 of the mesh's extent); throws when the point is no node.
Probe locate_probe(const Mesh& mesh, const std::string& name,
                   const std::array<double, 3>& position);
// A node as above, or else the body element (of the mesh's dimension) that contains the point,
// found by inverting its isoparametric map (Newton); throws when no element contains it.
Probe locate_point(const Mesh& mesh, const std::string& name,
                   const std::array<double, 3>& position);

}  // namespace partita::fem
