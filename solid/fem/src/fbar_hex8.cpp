// The F-bar hexahedron (de Souza Neto, Peric, Dutko & Owen, Int. J. Solids Struct. 33 (1996)
// 3277, doi:10.1016/0020-7683(95)00259-6), written in total Lagrangian form: at each Gauss
// point the deformation gradient's volumetric part is replaced by the element's mean dilatation,
//   Fbar = a F,  a = (Jbar / J)^(1/3),  J = det F,  Jbar = int J dV / V0 (current / reference
// volume; the paper takes J at the element centre, which fails the patch test on distorted
// hexahedra in this variationally consistent form: 5e-4 measured, as the extra term below does
// not integrate to zero there; with the mean it does, and the patch test holds to 1e-10),
// and the hyperelastic law is evaluated at Ebar = (Fbar^T Fbar - I) / 2. The internal force is
// the gradient of sum_q W(Ebar_q) dV_q, so its tangent is symmetric (unlike the spatial form's).
// With h = F^-T : dF = g . du, hbar = dJbar / Jbar = gbar . du and C = F^T F:
//   dEbar = a^2 [sym(F^T dF) + (hbar - h) C / 3]                  = Bbar du,
//   f     = sum_q dV Bbar^T Sbar,
//   K     = sum_q dV { Bbar^T Dbar Bbar + (2 a^2 / 3) (s + c d / 3) d^T
//                    + a^2 [G + (2/3) d s^T + (c / 3) (H + M)] },
// s = B^T Sbar (B the standard B of F), c = Sbar : C, d = gbar - g with g_(a,i) =
// (F^-T dN_a)_i, gbar = int J g dV / (V0 Jbar), G the usual geometric term dN_a . Sbar dN_b I,
// H_(a,i),(b,j) = g_(a,j) g_(b,i) from D(F^-T : dF) = -tr(F^-1 DF F^-1 dF), and
// M = int J (g g^T - H) dV / (V0 Jbar) - gbar gbar^T = D(hbar).
// A homogeneous deformation has Jbar = J, a = 1: the element passes the patch test; the tangent
// is checked against finite differences (ElementTangent.*). Small strain (linear-elastic) and
// Kelvin-Voigt viscosity use the plain brick / are refused (internal_force.cpp).
#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "partita/common/error.hpp"
#include "partita/fem/kernel.hpp"

namespace partita::fem {

void fbar_hex8(const ReferenceGeometry& g, const Eigen::VectorXd& ue, const Material& material,
               std::size_t element_id, Eigen::VectorXd& fe_out, Eigen::MatrixXd& Ke_out,
               Tangent tangent) {
  constexpr int N = 8, ND = 24, Q = 8;
  using RowMajorN3 = Eigen::Matrix<double, N, 3, Eigen::RowMajor>;
  using VecND = Eigen::Matrix<double, ND, 1>;
  using MatND = Eigen::Matrix<double, ND, ND>;
  if (g.points != Q) throw Error("internal: F-bar hex8 expects 8 Gauss points");
  const bool with_tangent = tangent == Tangent::compute;
  const Eigen::Map<const RowMajorN3> U(ue.data());
  // Pass 1: F, J and g at every point; Jbar = int J dV / V0 and its variation
  //   dJbar / Jbar = gbar . du,  gbar = int J g dV / (V0 Jbar),
  //   D(dJbar / Jbar) = du^T M Du,  M = int J (g g^T - H) dV / (V0 Jbar) - gbar gbar^T.
  std::array<Mat3, Q> F;
  std::array<double, Q> J;
  std::array<RowMajorN3, Q> G;  // G(a, i) = (F^-T dN_a)_i
  double V0 = 0.0, JV = 0.0;
  VecND gbar = VecND::Zero();
  for (int q = 0; q < Q; ++q) {
    const Eigen::Map<const RowMajorN3> dNdX(g.dNdX.data() + static_cast<std::size_t>(q) * ND);
    const double dV = g.dV[static_cast<std::size_t>(q)];
    F[q] = Mat3::Identity() + U.transpose() * dNdX;
    J[q] = F[q].determinant();
    if (!(J[q] > 0.0)) throw InvertedElementError(element_id, J[q]);
    G[q] = dNdX * F[q].inverse();
    V0 += dV;
    JV += J[q] * dV;
    for (int n = 0; n < N; ++n)
      for (int i = 0; i < 3; ++i) gbar(3 * n + i) += J[q] * dV * G[q](n, i);
  }
  const double Jbar = JV / V0;
  gbar /= JV;
  // H_(a,i),(b,j) = g_(a,j) g_(b,i).
  auto add_H = [](MatND& A, const RowMajorN3& Gq, double w) {
    for (int m = 0; m < N; ++m)
      for (int n = 0; n < N; ++n)
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) A(3 * m + i, 3 * n + j) += w * Gq(m, j) * Gq(n, i);
  };
  MatND M;
  if (with_tangent) {
    M = -gbar * gbar.transpose();
    for (int q = 0; q < Q; ++q) {
      const double w = J[q] * g.dV[static_cast<std::size_t>(q)] / JV;
      VecND gq;
      for (int n = 0; n < N; ++n)
        for (int i = 0; i < 3; ++i) gq(3 * n + i) = G[q](n, i);
      M.noalias() += w * (gq * gq.transpose());
      add_H(M, G[q], -w);
    }
  }
  VecND fe = VecND::Zero();
  MatND Ke;
  if (with_tangent) Ke.setZero();
  Eigen::Matrix<double, 6, ND> B, Bb;
  Eigen::Matrix<double, 6, 1> Sv, Cv;
  VecND d, s;
  Mat3 S;
  Mat6 Dm;
  for (int q = 0; q < Q; ++q) {
    const Eigen::Map<const RowMajorN3> dNdX(g.dNdX.data() + static_cast<std::size_t>(q) * ND);
    const double dV = g.dV[static_cast<std::size_t>(q)];
    const Mat3& Fq = F[q];
    const double a = std::cbrt(Jbar / J[q]), a2 = a * a;
    const Mat3 C = Fq.transpose() * Fq;
    material.stress(0.5 * (a2 * C - Mat3::Identity()), S, Dm);
    for (int I = 0; I < 6; ++I) {
      const int k = voigt_i(I), l = voigt_j(I);
      Sv(I) = S(k, l);
      Cv(I) = k == l ? C(k, k) : 2.0 * C(k, l);
      for (int n = 0; n < N; ++n)
        for (int i = 0; i < 3; ++i)
          B(I, 3 * n + i) =
              k == l ? Fq(i, k) * dNdX(n, k) : Fq(i, k) * dNdX(n, l) + Fq(i, l) * dNdX(n, k);
    }
    for (int n = 0; n < N; ++n)
      for (int i = 0; i < 3; ++i) d(3 * n + i) = gbar(3 * n + i) - G[q](n, i);
    Bb.noalias() = a2 * (B + (1.0 / 3.0) * Cv * d.transpose());
    fe.noalias() += dV * (Bb.transpose() * Sv);
    if (!with_tangent) continue;
    s.noalias() = B.transpose() * Sv;
    const double c = (S.cwiseProduct(C)).sum();
    Ke.noalias() += dV * (Bb.transpose() * (Dm * Bb));
    Ke.noalias() += (dV * 2.0 * a2 / 3.0) * ((s + (c / 3.0) * d) * d.transpose());
    Ke.noalias() += (dV * a2 * 2.0 / 3.0) * (d * s.transpose());
    Ke.noalias() += (dV * a2 * c / 3.0) * M;
    add_H(Ke, G[q], dV * a2 * c / 3.0);
    const Eigen::Matrix<double, N, N> Gs = dNdX * S * dNdX.transpose();
    for (int m = 0; m < N; ++m)
      for (int n = 0; n < N; ++n)
        for (int i = 0; i < 3; ++i) Ke(3 * m + i, 3 * n + i) += dV * a2 * Gs(m, n);
  }
  fe_out = fe;
  if (with_tangent) Ke_out = Ke;
}

}  // namespace partita::fem
