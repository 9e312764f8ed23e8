// The total Lagrangian internal force and tangent of one element (kernel.hpp), from reference
// geometry computed once per element. The element matrices are fixed-size Eigen types per
// element type (quad9: 18 x 18, hex27: 81 x 81), so a Newton iteration allocates nothing per element and the
// small products B^T D B run as unrolled loops rather than Eigen's general (cache-blocked)
// matrix product, which dominated the dynamic-size version's profile.
#include <Eigen/Dense>
#include <cmath>
#include <type_traits>

#include "partita/fem/element.hpp"
#include "partita/fem/kernel.hpp"

namespace partita::fem {

// fbar_hex8.cpp
void fbar_hex8(const ReferenceGeometry& g, const Eigen::VectorXd& ue, const Material& material,
               std::size_t element_id, Eigen::VectorXd& fe, Eigen::MatrixXd& Ke, Tangent tangent);

namespace {

constexpr int kStrain2D[3] = {0, 1, 3};  // Voigt rows 11, 22, 12 (plane strain)
constexpr int kStrain3D[6] = {0, 1, 2, 3, 4, 5};

template <int D>
using SquareD = Eigen::Matrix<double, D, D>;

// One element with N nodes in D dimensions (Bonet & Wood ch. 8-9, see kernel.hpp):
//   f_a += dV B_a^T S,   K_ab += dV (B_a^T D B_b + (dN_a/dX . S dN_b/dX) I)  (+ Kelvin-Voigt).
template <int N, int D>
void element_internal_force(const ReferenceGeometry& g, const Eigen::VectorXd& ue,
                            const Material& material, std::size_t element_id,
                            Eigen::VectorXd& fe_out, Eigen::MatrixXd& Ke_out, Tangent tangent,
                            const Viscosity* visc) {
  constexpr int ND = N * D;
  constexpr int NS = D == 2 ? 3 : 6;
  const int* rows = D == 2 ? kStrain2D : kStrain3D;
  using RowMajorND = Eigen::Matrix<double, N, D, Eigen::RowMajor>;
  const bool finite = material.kinematics() == Kinematics::finite_strain;
  const bool viscous = visc && visc->eta > 0.0 && visc->ve;
  const bool with_tangent = tangent == Tangent::compute;

  Eigen::Matrix<double, ND, 1> fe = Eigen::Matrix<double, ND, 1>::Zero();
  Eigen::Matrix<double, ND, ND> Ke;
  if (with_tangent) Ke.setZero();
  const Eigen::Map<const RowMajorND> U(ue.data());
  Eigen::Matrix<double, NS, ND> B, Bdot, DB;
  Eigen::Matrix<double, NS, 1> Sv, W;  // Voigt weights: S_v = eta W dE/dt (engineering shears)
  for (int I = 0; I < NS; ++I) W(I) = voigt_i(rows[I]) == voigt_j(rows[I]) ? 2.0 : 1.0;
  Eigen::Matrix<double, NS, NS> Dr;
  Mat3 S, E;
  Mat6 Dm;
  for (int q = 0; q < g.points; ++q) {
    const Eigen::Map<const RowMajorND> dNdX(g.dNdX.data() + static_cast<std::size_t>(q) * ND);
    const double dV = g.dV[static_cast<std::size_t>(q)];
    Mat3 H = Mat3::Zero();  // grad_X u
    H.template topLeftCorner<D, D>() = U.transpose() * dNdX;
    Mat3 F = Mat3::Identity();
    if (finite) {
      F += H;
      const double detF = F.determinant();
      if (!(detF > 0.0)) throw InvertedElementError(element_id, detF);
      E = 0.5 * (F.transpose() * F - Mat3::Identity());
    } else {
      E = 0.5 * (H + H.transpose());
    }
    material.stress(E, S, Dm);
    Mat3 Fdot = Mat3::Zero();  // grad_X v
    if (viscous) {
      const Eigen::Map<const RowMajorND> V(visc->ve->data());
      Fdot.template topLeftCorner<D, D>() = V.transpose() * dNdX;
      const Mat3 Edot = finite ? Mat3(0.5 * (F.transpose() * Fdot + Fdot.transpose() * F))
                               : Mat3(0.5 * (Fdot + Fdot.transpose()));
      S += 2.0 * visc->eta * Edot;
    }
    for (int I = 0; I < NS; ++I) {
      const int k = voigt_i(rows[I]), l = voigt_j(rows[I]);
      Sv(I) = S(k, l);
      for (int a = 0; a < N; ++a) {
        for (int i = 0; i < D; ++i) {
          B(I, a * D + i) =
              (k == l) ? F(i, k) * dNdX(a, k) : F(i, k) * dNdX(a, l) + F(i, l) * dNdX(a, k);
          if (viscous)
            Bdot(I, a * D + i) = (k == l) ? Fdot(i, k) * dNdX(a, k)
                                          : Fdot(i, k) * dNdX(a, l) + Fdot(i, l) * dNdX(a, k);
        }
      }
    }
    fe.noalias() += dV * (B.transpose() * Sv);
    if (!with_tangent) continue;
    for (int I = 0; I < NS; ++I)
      for (int J = 0; J < NS; ++J) Dr(I, J) = D == 2 ? Dm(rows[I], rows[J]) : Dm(I, J);
    // lazyProduct: Eigen would send an 18 x 3 x 18 fixed-size product to its cache-blocked
    // GEMM kernel (gebp), slower at this size than the plain triple loop.
    DB.noalias() = dV * Dr.lazyProduct(B);
    Ke.noalias() += B.transpose().lazyProduct(DB);
    if (viscous) {
      DB = finite ? Eigen::Matrix<double, NS, ND>(Bdot + visc->dv_du * B)
                  : Eigen::Matrix<double, NS, ND>(visc->dv_du * B);
      DB = (dV * visc->eta) * (W.asDiagonal() * DB);
      Ke.noalias() += B.transpose().lazyProduct(DB);
    }
    if (finite) {
      const SquareD<N> G = (dNdX * S.template topLeftCorner<D, D>()).lazyProduct(dNdX.transpose());
      for (int b = 0; b < N; ++b)
        for (int a = 0; a < N; ++a)
          for (int i = 0; i < D; ++i) Ke(a * D + i, b * D + i) += dV * G(a, b);
    }
  }
  fe_out = fe;
  if (with_tangent) Ke_out = Ke;
}

}  // namespace

ReferenceGeometry reference_geometry(ElementType type, const Eigen::MatrixXd& Xe,
                                     std::size_t element_id) {
  const int n = static_cast<int>(Xe.rows()), d = static_cast<int>(Xe.cols());
  const auto& points = quadrature(type, quadrature_degree(type, Integrand::stiffness));
  ReferenceGeometry g;
  g.type = type;
  g.nodes = n;
  g.dim = d;
  g.points = static_cast<int>(points.size());
  g.dNdX.resize(points.size() * static_cast<std::size_t>(n * d));
  g.dV.resize(points.size());
  Eigen::VectorXd N(n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dN(n, d);
  for (std::size_t q = 0; q < points.size(); ++q) {
    shape_functions(type, points[q].xi, N.data(), dN.data());
    const Eigen::MatrixXd J = Xe.transpose() * dN;  // dX/dxi, dim x dim
    const double detJ = J.determinant();
    if (!(std::abs(detJ) > 0.0)) {
      throw Error("element " + std::to_string(element_id) +
                  " is degenerate in the reference mesh (det dX/dxi = 0); remesh");
    }
    // Clockwise node order only flips the sign of det J; gradients stay correct.
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        g.dNdX.data() + q * static_cast<std::size_t>(n * d), n, d) = dN * J.inverse();
    g.dV[q] = std::abs(detJ) * points[q].weight;
  }
  return g;
}

void internal_force(ElementType type, const Eigen::MatrixXd& Xe, const Eigen::VectorXd& ue,
                    const Material& material, std::size_t element_id, Eigen::VectorXd& fe,
                    Eigen::MatrixXd& Ke, Tangent tangent, const Viscosity* viscosity) {
  internal_force(reference_geometry(type, Xe, element_id), ue, material, element_id, fe, Ke,
                 tangent, viscosity);
}

void internal_force(const ReferenceGeometry& g, const Eigen::VectorXd& ue, const Material& material,
                    std::size_t element_id, Eigen::VectorXd& fe, Eigen::MatrixXd& Ke,
                    Tangent tangent, const Viscosity* visc) {
  if (ue.size() != g.nodes * g.dim || (visc && visc->ve && visc->ve->size() != ue.size()))
    throw Error("internal: internal_force of element " + std::to_string(element_id) + " got " +
                std::to_string(ue.size()) + " displacements for " + std::to_string(g.nodes) +
                " nodes in " + std::to_string(g.dim) + "D");
  using T = ElementType;
  const auto run = [&](auto n_tag, auto d_tag) {
    constexpr int N = decltype(n_tag)::value, D = decltype(d_tag)::value;
    if (g.nodes != N || g.dim != D)
      throw Error("internal: element " + std::to_string(element_id) + " of type " +
                  element_name(g.type) + " has " + std::to_string(g.nodes) + " nodes in " +
                  std::to_string(g.dim) + "D");
    element_internal_force<N, D>(g, ue, material, element_id, fe, Ke, tangent, visc);
  };
  using Two = std::integral_constant<int, 2>;
  using Three = std::integral_constant<int, 3>;
  switch (g.type) {
    case T::tri3:
      return run(std::integral_constant<int, 3>{}, Two{});
    case T::tri6:
      return run(std::integral_constant<int, 6>{}, Two{});
    case T::quad4:
      return run(std::integral_constant<int, 4>{}, Two{});
    case T::quad8:
      return run(std::integral_constant<int, 8>{}, Two{});
    case T::quad9:
      return run(std::integral_constant<int, 9>{}, Two{});
    case T::tet4:
      return run(std::integral_constant<int, 4>{}, Three{});
    case T::tet10:
      return run(std::integral_constant<int, 10>{}, Three{});
    case T::hex8:
      if (material.kinematics() == Kinematics::finite_strain) {
        if (visc && visc->eta > 0.0)
          throw Error("element " + std::to_string(element_id) +
                      ": Kelvin-Voigt viscosity is not implemented for the F-bar hex8; use "
                      "hex20 or hex27 (mesh.order = 2), or viscosity = 0");
        if (g.dim != 3 || g.nodes != 8)
          throw Error("internal: hex8 element " + std::to_string(element_id) + " is not 3D");
        return fbar_hex8(g, ue, material, element_id, fe, Ke, tangent);
      }
      return run(std::integral_constant<int, 8>{}, Three{});
    case T::hex20:
      return run(std::integral_constant<int, 20>{}, Three{});
    case T::hex27:
      return run(std::integral_constant<int, 27>{}, Three{});
    default:
      throw Error("internal: no internal-force kernel for " + element_name(g.type) +
                  " elements (element " + std::to_string(element_id) +
                  "); a body element must be a triangle, quadrilateral, tetrahedron or hexahedron");
  }
}

}  // namespace partita::fem
