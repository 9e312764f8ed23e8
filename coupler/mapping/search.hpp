#pragma once
// Spatial search for the mappings: a k-d tree over a point set (nearest point, points within a
// radius), and the closest point of a segment or triangle with its barycentric coordinates.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace partita::coupler::mapping::detail {

// Balanced k-d tree built by median splits along the widest extent of each subset, so that
// points on a curve or surface (the usual interface) split as well as scattered ones.
// Build O(n log n); a query O(log n) for well-spread points.
class KdTree {
 public:
  // coords: point-major, n points of dimension dim; kept by pointer (must outlive the tree).
  KdTree(const double* coords, std::size_t n, int dim);
  // Index of the nearest point to p other than `skip` (the lowest index among equally near
  // ones) and its squared distance (infinity when there is no other point).
  static constexpr std::uint32_t kNone = 0xffffffffu;
  std::uint32_t nearest(const double* p, double* squared_distance,
                        std::uint32_t skip = kNone) const;
  // Appends to `out` the indices of the points within distance r of p (r inclusive).
  void within(const double* p, double r, std::vector<std::uint32_t>& out) const;

 private:
  void build(std::size_t lo, std::size_t hi);
  void nearest(const double* p, std::uint32_t skip, std::size_t lo, std::size_t hi,
               std::uint32_t& best, double& best_d2) const;
  void within(const double* p, double r2, std::size_t lo, std::size_t hi,
              std::vector<std::uint32_t>& out) const;
  double d2(const double* p, std::uint32_t i) const;

  const double* x_;
  int dim_;
  std::vector<std::uint32_t> index_;  // permutation: the tree's order
  std::vector<std::uint8_t> axis_;    // split axis of the node at each position
};

// Closest point of segment a-b to p: weights (wa, wb) >= 0, wa + wb = 1. dim 2 or 3.
void closest_on_segment(const double* p, const double* a, const double* b, int dim, double w[2]);
// Closest point of triangle a-b-c to p (3D): barycentric weights >= 0 summing to 1
// (Ericson, Real-Time Collision Detection, 2005, section 5.1.5).
void closest_on_triangle(const double* p, const double* a, const double* b, const double* c,
                         double w[3]);

}  // namespace partita::coupler::mapping::detail
