// Cauchy traction on the current boundary (Model::follower_traction_load): what a fluid computes
// on the deformed interface, force per current length, integrated over the current facets with
// the derivative of the facet's length in the tangent. And the boundary's segments
// (Model::boundary_segments) for a coupler that maps between non-matching interfaces.
#include <Eigen/Dense>
#include <algorithm>
#include <unordered_map>

#include "partita/common/error.hpp"
#include "partita/fem/element.hpp"
#include "partita/fem/model.hpp"

namespace partita::fem {

namespace {

// The facets (type, nodes) of a boundary group, in block order.
template <class F>
void for_each_facet(const PhysicalGroup& g, F&& f) {
  for (const auto& blk : g.blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      std::vector<std::size_t> nodes(
          blk.connectivity.begin() + static_cast<std::ptrdiff_t>(e * npe),
          blk.connectivity.begin() + static_cast<std::ptrdiff_t>((e + 1) * npe));
      f(blk.type, blk.ids[e], nodes);
    }
  }
}

}  // namespace

void Model::build_traction_curves() {
  traction_curves_.clear();
  if (dim() != 2) return;
  for (const auto& [name, g] : mesh_.groups) {
    if (g.dim != 1) continue;
    TractionCurve curve;
    for_each_facet(g, [&](ElementType type, std::size_t id, const std::vector<std::size_t>& nodes) {
      std::size_t k = 0;
      while (k < curve.shapes.size() && curve.shapes[k].type != type) ++k;
      if (k == curve.shapes.size()) {
        // Degree 2p: exact for a straight facet (|dx/dxi| constant), as nodal_traction_load.
        FacetShapes sh{type, {}, {}, {}};
        const auto n = static_cast<std::size_t>(nodes_per_element(type));
        for (const auto& qp : quadrature(type, quadrature_degree(type, Integrand::mass))) {
          sh.weights.push_back(qp.weight);
          sh.N.resize(sh.N.size() + n);
          sh.dN.resize(sh.dN.size() + n);
          shape_functions(type, qp.xi, sh.N.data() + sh.N.size() - n,
                          sh.dN.data() + sh.dN.size() - n);
        }
        curve.shapes.push_back(std::move(sh));
      }
      TractionFacet f{id, k, nodes, node_dofs(nodes), {}};
      f.slots = slots_for(f.dofs);
      curve.facets.push_back(std::move(f));
    });
    traction_curves_.emplace(name, std::move(curve));
  }
}

void Model::follower_traction_load(const std::string& group, const Eigen::VectorXd& u,
                                   const Eigen::VectorXd& t, Eigen::VectorXd& f,
                                   SparseMatrix* dfdu) const {
  if (!finalized_) throw Error("internal: Model::follower_traction_load before finalize");
  const PhysicalGroup& g = mesh_.group(group);
  if (dim() != 2 || g.dim != 1)
    throw Error("follower traction group `" + group +
                "` must be a boundary curve of a 2D mesh (follower traction is 2D only, so far)");
  const auto nd = static_cast<Eigen::Index>(num_dofs());
  if (t.size() != nd || u.size() != nd)
    throw Error("internal: follower_traction_load needs u and t on all " + std::to_string(nd) +
                " DOFs");
  f.setZero(nd);
  if (dfdu) reset_to_pattern(*dfdu);
  const TractionCurve& curve = traction_curves_.at(group);
  // Facets have 2 or 3 nodes (line2, line3): element arrays on the stack.
  constexpr int kMax = 3;
  for (const TractionFacet& facet : curve.facets) {
    const FacetShapes& sh = curve.shapes[facet.shapes];
    const int n = static_cast<int>(facet.nodes.size());
    if (n > kMax)
      throw Error("internal: follower traction on a facet of " + std::to_string(n) + " nodes");
    const std::vector<int>& dofs = facet.dofs;
    Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMax, 2> x(n, 2);  // current coordinates
    for (int a = 0; a < n; ++a)
      for (int c = 0; c < 2; ++c)
        x(a, c) =
            mesh_.nodes[facet.nodes[static_cast<std::size_t>(a)]][static_cast<std::size_t>(c)] +
            u(dofs[static_cast<std::size_t>(2 * a + c)]);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kMax, 1> fe =
        Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kMax, 1>::Zero(2 * n);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2 * kMax, 2 * kMax> Ke =
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2 * kMax, 2 * kMax>::Zero(2 * n,
                                                                                           2 * n);
    for (std::size_t q = 0; q < sh.weights.size(); ++q) {
      const double* N = sh.N.data() + q * static_cast<std::size_t>(n);
      const double* dN = sh.dN.data() + q * static_cast<std::size_t>(n);
      Eigen::Vector2d tau = Eigen::Vector2d::Zero();  // dx/dxi
      for (int b = 0; b < n; ++b) tau += dN[b] * x.row(b).transpose();
      const double J = tau.norm();  // current length per unit xi
      if (!(J > 0.0))
        throw NumericalError("follower traction on `" + group + "`: facet " +
                             std::to_string(facet.id) + " has collapsed to zero length");
      Eigen::Vector2d tq = Eigen::Vector2d::Zero();  // the traction at the quadrature point
      for (int b = 0; b < n; ++b)
        for (int c = 0; c < 2; ++c) tq(c) += N[b] * t(dofs[static_cast<std::size_t>(2 * b + c)]);
      // f_a = int N_a t J dxi;  d J / d x_b = tau / J dN_b.
      const double w = sh.weights[q];
      for (int a = 0; a < n; ++a)
        for (int c = 0; c < 2; ++c) {
          fe(2 * a + c) += w * N[a] * tq(c) * J;
          for (int b = 0; b < n; ++b)
            for (int k = 0; k < 2; ++k)
              Ke(2 * a + c, 2 * b + k) += w * N[a] * tq(c) * tau(k) / J * dN[b];
        }
    }
    for (int i = 0; i < 2 * n; ++i) f(dofs[static_cast<std::size_t>(i)]) += fe(i);
    if (!dfdu) continue;
    double* values = dfdu->valuePtr();
    for (int j = 0; j < 2 * n; ++j)
      for (int i = 0; i < 2 * n; ++i) {
        const int s = facet.slots[static_cast<std::size_t>(j * 2 * n + i)];
        if (s >= 0) values[s] += Ke(i, j);
      }
  }
}

std::vector<std::array<std::size_t, 2>> Model::boundary_segments(const std::string& group) const {
  const PhysicalGroup& g = mesh_.group(group);
  if (dim() != 2 || g.dim != 1)
    throw Error("group `" + group + "`: segments are those of a boundary curve of a 2D mesh");
  std::unordered_map<std::size_t, std::vector<std::size_t>> elements_of;  // node -> elements
  for (std::size_t e = 0; e < elements_.size(); ++e)
    for (std::size_t n : elements_[e].nodes) elements_of[n].push_back(e);
  std::vector<std::array<std::size_t, 2>> out;
  for_each_facet(g, [&](ElementType, std::size_t id, const std::vector<std::size_t>& nodes) {
    const Element* owner = nullptr;
    for (std::size_t e : elements_of[nodes[0]]) {
      const auto& en = elements_[e].nodes;
      if (std::find(en.begin(), en.end(), nodes[1]) != en.end()) owner = &elements_[e];
    }
    if (!owner)
      throw Error("group `" + group + "`: facet " + std::to_string(id) +
                  " is not on the boundary of any material region");
    // Counterclockwise about the body (the body on the left of each segment, the outward
    // normal (tau_y, -tau_x)): flip the facet when its tangent has the body on its right.
    const Eigen::MatrixXd X = coordinates(nodes);
    const Eigen::Vector2d tau = X.row(1) - X.row(0);
    const Eigen::Vector2d out_dir =
        X.colwise().mean().transpose() - coordinates(owner->nodes).colwise().mean().transpose();
    const bool flip = Eigen::Vector2d(tau(1), -tau(0)).dot(out_dir) < 0.0;
    // gmsh line2: (end0, end1); line3: (end0, end1, mid), split at the midside node.
    std::vector<std::size_t> chain = {nodes[0]};
    if (nodes.size() == 3) chain.push_back(nodes[2]);
    chain.push_back(nodes[1]);
    if (flip) std::reverse(chain.begin(), chain.end());
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) out.push_back({chain[k], chain[k + 1]});
  });
  return out;
}

}  // namespace partita::fem
