#include "partita/mesh/lumped.hpp"

#include <array>
#include <cmath>
#include <string>

#include "partita/common/error.hpp"
#include "partita/mesh/element.hpp"

namespace partita::mesh {

void element_lumped_volumes(ElementType type, const double* X, int dim, std::size_t element_id,
                            double* w) {
  const int n = nodes_per_element(type);
  if (reference_dim(type) != dim || (dim != 2 && dim != 3)) {
    throw Error("element " + std::to_string(element_id) + " (" + element_name(type) +
                ") is not a " + std::to_string(dim) +
                "D element: lumped volumes are for the body's own (surface or volume) elements");
  }
  std::vector<double> N(static_cast<std::size_t>(n)), dN(static_cast<std::size_t>(n * dim));
  std::vector<double> diag(static_cast<std::size_t>(n), 0.0);
  double volume = 0.0;
  for (const auto& qp : quadrature(type, quadrature_degree(type, Integrand::mass))) {
    shape_functions(type, qp.xi, N.data(), dN.data());
    // J_ij = dX_i / dxi_j = sum_a X_a,i dN_a/dxi_j
    std::array<std::array<double, 3>, 3> J{};
    for (int a = 0; a < n; ++a)
      for (int i = 0; i < dim; ++i)
        for (int j = 0; j < dim; ++j) J[i][j] += X[a * dim + i] * dN[a * dim + j];
    const double det = dim == 2 ? J[0][0] * J[1][1] - J[0][1] * J[1][0]
                                : J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                                      J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                                      J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    if (!(std::abs(det) > 0.0)) {
      throw Error("element " + std::to_string(element_id) +
                  " is degenerate in the reference mesh (det dX/dxi = 0); remesh");
    }
    const double dV = std::abs(det) * qp.weight;  // clockwise nodes only flip the sign
    volume += dV;
    for (int a = 0; a < n; ++a) diag[static_cast<std::size_t>(a)] += N[a] * N[a] * dV;
  }
  double sum = 0.0;
  for (double m : diag) sum += m;
  for (int a = 0; a < n; ++a) w[a] = diag[static_cast<std::size_t>(a)] * volume / sum;
}

std::vector<double> lumped_volumes(const Mesh& mesh, const PhysicalGroup& group) {
  std::vector<double> out(mesh.nodes.size(), 0.0);
  const int d = mesh.dim;
  std::vector<double> X, w;
  for (const auto& blk : group.blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    X.resize(npe * static_cast<std::size_t>(d));
    w.resize(npe);
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      for (std::size_t a = 0; a < npe; ++a)
        for (int k = 0; k < d; ++k)
          X[a * static_cast<std::size_t>(d) + static_cast<std::size_t>(k)] =
              mesh.nodes[blk.connectivity[e * npe + a]][static_cast<std::size_t>(k)];
      element_lumped_volumes(blk.type, X.data(), d, blk.ids[e], w.data());
      for (std::size_t a = 0; a < npe; ++a) out[blk.connectivity[e * npe + a]] += w[a];
    }
  }
  return out;
}

}  // namespace partita::mesh
