#pragma once
// Data mapping between the non-matching interface point sets of two participants.
//
// The fluid samples the interface at its own points (e.g. ~h apart along an immersed boundary),
// the solid at its element nodes. A Mapping carries values from the points of one (`from`) to
// the points of the other (`to`):
//
//   consistent    out = M in,      M the interpolation from `from` to `to`. Use for quantities
//                                  that are values at points: displacements, velocities.
//   conservative  out = Mc^T in,   Mc the CONSISTENT interpolation from `to` to `from`. Use for
//                                  quantities that are integrals over a point's share of the
//                                  surface: nodal forces. The columns of Mc^T sum to one (Mc
//                                  reproduces constants), so sum(out) = sum(in) per component;
//                                  when Mc reproduces linear fields at the `from` points, the
//                                  moment sum(x x f) is kept too (the virtual work of a rigid
//                                  motion is the same on both sides).
//
// Call order:
//   1. Mapping m(from, to, options);   // once, on the reference configuration: searches and
//                                      // factorizations (setup_seconds() says how long)
//   2. m.apply(in, components, out);   // every coupling iteration; const, thread-compatible
//
// Methods (coupler/mapping/README.md has the longer version, the costs and the references):
//   nearest-neighbor    each point takes the value of the nearest point of the other set. O(h).
//   nearest-projection  each point is projected on the nearest cell (segment in 2D, triangle in
//                       3D) of the other set and takes the barycentric interpolation. O(h^2).
//                       Consistent needs cells on `from`, conservative cells on `to`.
//   rbf-wendland-c2     radial basis function interpolation with Wendland's compactly supported
//                       phi(r) = (1 - r/rho)^4_+ (4 r/rho + 1) (Wendland 1995): sparse system.
//   rbf-thin-plate      the thin-plate spline phi(r) = r^2 log r: global support, dense system.
// Both RBFs are augmented with the linear polynomial (Options::polynomial), so that they
// reproduce linear fields exactly; polynomial directions the point set does not determine
// (all points on a line in 2D, on a plane or a line in 3D) are dropped automatically.
//
// Errors: partita::ConfigError for unusable input (empty or non-finite point sets, dim not 2 or
// 3, cells missing or out of range, coinciding points for RBF) naming "the mesh mapped from" or
// "the mesh mapped to" (the caller knows which participant that is and prefixes it);
// partita::NumericalError when a factorization fails; std::invalid_argument for a wrong input
// size in apply().
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace partita::coupler::mapping {

struct PointCloud {
  int dim = 2;                       // 2 or 3
  std::vector<double> coords;        // m, point-major x0 y0 [z0] x1 y1 ...
  int cell_vertices = 0;             // 0: no cells; 2: segments (dim 2); 3: triangles (dim 3)
  std::vector<std::uint32_t> cells;  // cell_vertices indices per cell, into the points
  std::size_t points() const { return coords.size() / static_cast<std::size_t>(dim); }
};

enum class Method { nearest_neighbor, nearest_projection, rbf_wendland_c2, rbf_thin_plate };
enum class Constraint { consistent, conservative };

// How an RBF system is solved. automatic: dense LU up to kDenseRbfLimit points of the system
// (always for the thin-plate spline, whose matrix has no zeros), sparse LU above it for
// Wendland C2. dense / sparse force one (sparse only for Wendland C2); for tests and benchmarks.
enum class RbfSolver { automatic, dense, sparse };

// Wendland C2 with more system points than this is solved with Eigen's sparse LU. Measured by
// bench/mapping_cost.cpp (BENCHMARKS.md, "Data mapping between non-matching interfaces") on a 2D
// curve with the automatic radius: the sparse setup is cheaper at every size measured (0.35 vs
// 0.61 ms at 100 points, 1.7 vs 24 ms at 300, 8.4 vs 622 ms at 1000), apply equal at 100 (0.019
// ms both). Below 200 points both cost under a millisecond, and the dense path keeps its
// condition estimate (a NumericalError for a near-singular matrix), so it is kept there.
inline constexpr std::size_t kDenseRbfLimit = 200;

// A dense RBF system of more points than this is refused (ConfigError naming the memory it
// would take): its matrix and the precomputed operator would take 2 * 8 * n^2 bytes (1.0 GB at
// 8000) and the LU about (2/3) n^3 flops. Use rbf-wendland-c2 (sparse) or nearest-projection.
inline constexpr std::size_t kMaxDenseRbfPoints = 8000;

struct Options {
  Method method = Method::rbf_thin_plate;
  Constraint constraint = Constraint::consistent;
  // Wendland C2 only, m. 0 = automatic: kAutoSupportFactor times the largest distance from a
  // point of the system's point set (`from` when consistent, `to` when conservative) to its
  // nearest neighbour in that set, so that every point's support holds at least its
  // neighbours a few spacings away (about 2 * kAutoSupportFactor points on a curve).
  double support_radius = 0.0;
  bool polynomial = true;  // RBF: augment with the linear polynomial (1, x, y[, z])
  RbfSolver solver = RbfSolver::automatic;
};

inline constexpr double kAutoSupportFactor = 5.0;

Method method_from(const std::string& name);          // "nearest-neighbor", "nearest-projection",
                                                      // "rbf-wendland-c2", "rbf-thin-plate"
Constraint constraint_from(const std::string& name);  // "consistent", "conservative"
std::string to_string(Method method);
std::string to_string(Constraint constraint);
const std::vector<std::string>& method_names();  // for case-file errors
const std::vector<std::string>& constraint_names();

class Mapping {
 public:
  // Maps values given at the points of `from` to the points of `to`. Computed once here
  // (on the reference configuration), applied in every coupling iteration.
  Mapping(const PointCloud& from, const PointCloud& to, const Options& options);
  ~Mapping();
  Mapping(Mapping&&) noexcept;
  Mapping& operator=(Mapping&&) noexcept;

  // in: from_points() * components values (point-major); out resized to to_points()*components.
  void apply(std::span<const double> in, int components, std::vector<double>& out) const;

  std::size_t from_points() const;
  std::size_t to_points() const;
  double setup_seconds() const;  // wall time the constructor took
  const Options& options() const;
  // The Wendland support radius in use, m (the automatic one when options().support_radius is
  // 0); 0 for the other methods.
  double support_radius() const;
  // Linear polynomial terms kept (1 + the determined directions); 0 without polynomial.
  int polynomial_terms() const;
  bool sparse_solver() const;  // true when the RBF system went to the sparse LU

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace partita::coupler::mapping
