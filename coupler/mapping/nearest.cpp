// Nearest-neighbour and nearest-projection operators (de Boer, van Zuijlen & Bijl 2007,
// "Review of coupling methods for non-matching meshes", CMAME 196:1515-1525,
// doi:10.1016/j.cma.2006.03.017).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "operators.hpp"
#include "search.hpp"

namespace partita::coupler::mapping::detail {

SparseOperator nearest_neighbor(const PointCloud& src, const PointCloud& dst) {
  const int dim = src.dim;
  const KdTree tree(src.coords.data(), src.points(), dim);
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(dst.points());
  for (std::size_t i = 0; i < dst.points(); ++i) {
    const std::uint32_t j = tree.nearest(&dst.coords[i * static_cast<std::size_t>(dim)], nullptr);
    t.emplace_back(static_cast<int>(i), static_cast<int>(j), 1.0);
  }
  SparseOperator m(static_cast<Eigen::Index>(dst.points()),
                   static_cast<Eigen::Index>(src.points()));
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

SparseOperator nearest_projection(const PointCloud& src, const PointCloud& dst) {
  const int dim = src.dim;
  const auto nv = static_cast<std::size_t>(src.cell_vertices);
  const std::size_t cells = src.cells.size() / nv;
  const auto vertex = [&](std::size_t c, std::size_t k) {
    return &src.coords[static_cast<std::size_t>(dim) * src.cells[c * nv + k]];
  };
  // The nearest cell is found among those whose centroid lies within d0 + r_max of the point,
  // d0 the distance to the nearest centroid and r_max the largest centroid-to-vertex distance:
  // a cell at distance <= d0 has its centroid within d0 + its own radius.
  std::vector<double> centroid(cells * static_cast<std::size_t>(dim), 0.0);
  double r_max = 0.0;
  for (std::size_t c = 0; c < cells; ++c) {
    double* g = &centroid[c * static_cast<std::size_t>(dim)];
    for (std::size_t k = 0; k < nv; ++k)
      for (int d = 0; d < dim; ++d) g[d] += vertex(c, k)[d] / static_cast<double>(nv);
    for (std::size_t k = 0; k < nv; ++k) {
      double r2 = 0.0;
      for (int d = 0; d < dim; ++d) r2 += (vertex(c, k)[d] - g[d]) * (vertex(c, k)[d] - g[d]);
      r_max = std::max(r_max, std::sqrt(r2));
    }
  }
  const KdTree tree(centroid.data(), cells, dim);
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(dst.points() * nv);
  std::vector<std::uint32_t> candidates;
  for (std::size_t i = 0; i < dst.points(); ++i) {
    const double* p = &dst.coords[i * static_cast<std::size_t>(dim)];
    double d0 = 0.0;
    tree.nearest(p, &d0);
    candidates.clear();
    // The 1e-12 relative slack keeps the cell that defines d0 against rounding in within().
    tree.within(p, (std::sqrt(d0) + r_max) * (1.0 + 1e-12), candidates);
    std::sort(candidates.begin(), candidates.end());  // ties go to the lowest cell index
    double best = std::numeric_limits<double>::infinity(), best_w[3] = {0, 0, 0};
    std::size_t best_c = 0;
    for (const std::uint32_t c : candidates) {
      double w[3] = {0, 0, 0};
      if (nv == 2)
        closest_on_segment(p, vertex(c, 0), vertex(c, 1), dim, w);
      else
        closest_on_triangle(p, vertex(c, 0), vertex(c, 1), vertex(c, 2), w);
      double d2 = 0.0;
      for (int d = 0; d < dim; ++d) {
        double q = 0.0;
        for (std::size_t k = 0; k < nv; ++k) q += w[k] * vertex(c, k)[d];
        d2 += (p[d] - q) * (p[d] - q);
      }
      if (d2 < best) {
        best = d2;
        best_c = c;
        std::copy(w, w + 3, best_w);
      }
    }
    for (std::size_t k = 0; k < nv; ++k)
      if (best_w[k] != 0.0)
        t.emplace_back(static_cast<int>(i), static_cast<int>(src.cells[best_c * nv + k]),
                       best_w[k]);
  }
  SparseOperator m(static_cast<Eigen::Index>(dst.points()),
                   static_cast<Eigen::Index>(src.points()));
  m.setFromTriplets(t.begin(), t.end());  // a vertex shared twice in a cell would sum: refused
  return m;
}

}  // namespace partita::coupler::mapping::detail
