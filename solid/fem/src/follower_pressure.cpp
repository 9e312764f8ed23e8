// Follower pressure on boundary groups (Model::add_follower_pressure): the facets, the side
// their outward normal points to, and their contribution to the residual and the tangent.
#include <Eigen/Dense>
#include <algorithm>
#include <unordered_map>

#include "partita/common/error.hpp"
#include "partita/fem/model.hpp"

namespace partita::fem {

void Model::add_follower_pressure(const std::string& group, double pressure) {
  const PhysicalGroup& g = mesh_.group(group);
  if (dim() != 2) throw Error("follower pressure is implemented for 2D meshes only (so far)");
  if (g.dim != 1) throw Error("pressure group `" + group + "` must be a boundary curve group");
  if (elements_.empty()) throw Error("internal: add material regions before pressure loads");
  std::unordered_map<std::size_t, std::vector<std::size_t>> elements_of;  // node -> elements
  for (std::size_t e = 0; e < elements_.size(); ++e)
    for (std::size_t n : elements_[e].nodes) elements_of[n].push_back(e);
  for (const auto& blk : g.blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    for (std::size_t k = 0; k < blk.ids.size(); ++k) {
      PressureFacet f{blk.type, {}, pressure, 1.0, {}};
      f.nodes.assign(blk.connectivity.begin() + static_cast<std::ptrdiff_t>(k * npe),
                     blk.connectivity.begin() + static_cast<std::ptrdiff_t>((k + 1) * npe));
      // The body element holding both end nodes of the facet.
      const Element* owner = nullptr;
      for (std::size_t e : elements_of[f.nodes[0]]) {
        const auto& en = elements_[e].nodes;
        if (std::find(en.begin(), en.end(), f.nodes[1]) != en.end()) owner = &elements_[e];
      }
      if (!owner) {
        throw Error("pressure group `" + group + "`: facet " + std::to_string(blk.ids[k]) +
                    " is not on the boundary of any material region");
      }
      // Outward: R tau (R = [[0, 1], [-1, 0]]) points away from the owner's centroid.
      const Eigen::MatrixXd X = coordinates(f.nodes);
      const Eigen::MatrixXd Xe = coordinates(owner->nodes);
      const Eigen::Vector2d tau = X.row(1) - X.row(0);
      const Eigen::Vector2d normal(tau(1), -tau(0));
      const Eigen::Vector2d out = X.colwise().mean().transpose() - Xe.colwise().mean().transpose();
      f.outward_sign = normal.dot(out) >= 0.0 ? 1.0 : -1.0;
      pressures_.push_back(std::move(f));
    }
  }
}

void Model::assemble_pressure(const Eigen::VectorXd& u, Eigen::VectorXd& f_int, SparseMatrix* K,
                              double load_factor) const {
  Eigen::VectorXd fe;
  Eigen::MatrixXd Ke;
  for (const auto& f : pressures_) {
    const auto dofs = node_dofs(f.nodes);
    Eigen::MatrixXd x = coordinates(f.nodes);
    for (Eigen::Index a = 0; a < x.rows(); ++a)
      for (Eigen::Index c = 0; c < 2; ++c) x(a, c) += u(dofs[static_cast<std::size_t>(2 * a + c)]);
    follower_pressure_2d(f.type, x, load_factor * f.pressure, f.outward_sign, fe, Ke);
    const auto n = static_cast<Eigen::Index>(dofs.size());
    for (Eigen::Index i = 0; i < n; ++i) f_int(dofs[static_cast<std::size_t>(i)]) -= fe(i);
    if (!K) continue;
    double* values = K->valuePtr();
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const int s = f.slots[static_cast<std::size_t>(j * n + i)];
        if (s >= 0) values[s] -= Ke(i, j);
      }
  }
}

}  // namespace partita::fem
