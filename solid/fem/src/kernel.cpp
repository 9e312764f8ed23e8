#include "partita/fem/kernel.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "partita/fem/element.hpp"

namespace partita::fem {

namespace {

constexpr int kStrain2D[3] = {0, 1, 3};  // Voigt rows 11, 22, 12 (plane strain)
constexpr int kStrain3D[6] = {0, 1, 2, 3, 4, 5};

// Reference gradients at a quadrature point: dNdX (nodes x dim) and the volume factor |det J|.
void reference_gradients(ElementType type, const Eigen::MatrixXd& Xe, const QuadraturePoint& qp,
                         Eigen::VectorXd& N, Eigen::MatrixXd& dNdX, double& dV,
                         std::size_t element_id) {
  const int n = static_cast<int>(Xe.rows()), d = static_cast<int>(Xe.cols());
  N.resize(n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dN(n, d);
  shape_functions(type, qp.xi, N.data(), dN.data());
  const Eigen::MatrixXd J = Xe.transpose() * dN;  // dX/dxi, dim x dim
  const double detJ = J.determinant();
  if (!(std::abs(detJ) > 0.0)) {
    throw Error("element " + std::to_string(element_id) +
                " is degenerate in the reference mesh (det dX/dxi = 0); remesh");
  }
  // Clockwise node order only flips the sign of det J; gradients stay correct.
  dNdX = dN * J.inverse();
  dV = std::abs(detJ) * qp.weight;
}

}  // namespace

InvertedElementError::InvertedElementError(std::size_t id, double det)
    : NumericalError("element " + std::to_string(id) + " inverted: det F = " + std::to_string(det) +
                     " <= 0 at a quadrature point. Likely causes: a load step too large "
                     "(raise load_steps), a mesh too coarse for the deformation, or a "
                     "material far outside its range"),
      element_id(id),
      det_f(det) {}

void internal_force(ElementType type, const Eigen::MatrixXd& Xe, const Eigen::VectorXd& ue,
                    const Material& material, std::size_t element_id, Eigen::VectorXd& fe,
                    Eigen::MatrixXd& Ke, Tangent tangent, const Viscosity* visc) {
  const int n = static_cast<int>(Xe.rows()), d = static_cast<int>(Xe.cols());
  const int ndof = n * d;
  const int nstr = d == 2 ? 3 : 6;
  const int* rows = d == 2 ? kStrain2D : kStrain3D;
  const bool finite = material.kinematics() == Kinematics::finite_strain;
  fe.setZero(ndof);
  if (tangent == Tangent::compute) Ke.setZero(ndof, ndof);

  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> U(
      ue.data(), n, d);
  Eigen::VectorXd N;
  const bool viscous = visc && visc->eta > 0.0 && visc->ve;
  Eigen::MatrixXd dNdX, B(nstr, ndof), Bdot(nstr, ndof), Dr(nstr, nstr);
  Eigen::VectorXd W(nstr);  // Voigt weights: S_v = eta W dE/dt (engineering shears)
  for (int I = 0; I < nstr; ++I) W(I) = voigt_i(rows[I]) == voigt_j(rows[I]) ? 2.0 : 1.0;
  Eigen::VectorXd Sv(nstr);
  Mat3 S, E;
  Mat6 D;
  for (const auto& qp : quadrature(type, quadrature_degree(type, Integrand::stiffness))) {
    double dV = 0.0;
    reference_gradients(type, Xe, qp, N, dNdX, dV, element_id);
    Mat3 H = Mat3::Zero();  // grad_X u
    H.topLeftCorner(d, d) = U.transpose() * dNdX;
    Mat3 F = Mat3::Identity();
    if (finite) {
      F += H;
      const double detF = F.determinant();
      if (!(detF > 0.0)) throw InvertedElementError(element_id, detF);
      E = 0.5 * (F.transpose() * F - Mat3::Identity());
    } else {
      E = 0.5 * (H + H.transpose());
    }
    material.stress(E, S, D);
    Mat3 Fdot = Mat3::Zero();  // grad_X v
    if (viscous) {
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
          V(visc->ve->data(), n, d);
      Fdot.topLeftCorner(d, d) = V.transpose() * dNdX;
      const Mat3 Edot = finite ? Mat3(0.5 * (F.transpose() * Fdot + Fdot.transpose() * F))
                               : Mat3(0.5 * (Fdot + Fdot.transpose()));
      S += 2.0 * visc->eta * Edot;
    }
    for (int I = 0; I < nstr; ++I) {
      const int k = voigt_i(rows[I]), l = voigt_j(rows[I]);
      Sv(I) = S(k, l);
      for (int a = 0; a < n; ++a) {
        for (int i = 0; i < d; ++i) {
          B(I, a * d + i) =
              (k == l) ? F(i, k) * dNdX(a, k) : F(i, k) * dNdX(a, l) + F(i, l) * dNdX(a, k);
          Bdot(I, a * d + i) = (k == l) ? Fdot(i, k) * dNdX(a, k)
                                        : Fdot(i, k) * dNdX(a, l) + Fdot(i, l) * dNdX(a, k);
        }
      }
    }
    fe.noalias() += dV * (B.transpose() * Sv);
    if (tangent == Tangent::skip) continue;
    for (int I = 0; I < nstr; ++I)
      for (int J = 0; J < nstr; ++J) Dr(I, J) = D(rows[I], rows[J]);
    Ke.noalias() += dV * (B.transpose() * Dr * B);
    if (viscous) {
      const Eigen::MatrixXd dEdot =
          finite ? Eigen::MatrixXd(Bdot + visc->dv_du * B) : Eigen::MatrixXd(visc->dv_du * B);
      Ke.noalias() += dV * visc->eta * (B.transpose() * W.asDiagonal() * dEdot);
    }
    if (finite) {
      const Eigen::MatrixXd G = dNdX * S.topLeftCorner(d, d) * dNdX.transpose();
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
          for (int i = 0; i < d; ++i) Ke(a * d + i, b * d + i) += dV * G(a, b);
    }
  }
}

void consistent_mass(ElementType type, const Eigen::MatrixXd& Xe, double density,
                     Eigen::MatrixXd& Me) {
  const int n = static_cast<int>(Xe.rows()), d = static_cast<int>(Xe.cols());
  Me.setZero(n * d, n * d);
  Eigen::VectorXd N;
  Eigen::MatrixXd dNdX;
  for (const auto& qp : quadrature(type, quadrature_degree(type, Integrand::mass))) {
    double dV = 0.0;
    reference_gradients(type, Xe, qp, N, dNdX, dV, 0);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int i = 0; i < d; ++i) Me(a * d + i, b * d + i) += density * N(a) * N(b) * dV;
  }
}

void volume_load(ElementType type, const Eigen::MatrixXd& Xe, const Eigen::Vector3d& b,
                 Eigen::VectorXd& fe) {
  const int n = static_cast<int>(Xe.rows()), d = static_cast<int>(Xe.cols());
  fe.setZero(n * d);
  Eigen::VectorXd N;
  Eigen::MatrixXd dNdX;
  for (const auto& qp : quadrature(type, quadrature_degree(type, Integrand::mass))) {
    double dV = 0.0;
    reference_gradients(type, Xe, qp, N, dNdX, dV, 0);
    for (int a = 0; a < n; ++a)
      for (int i = 0; i < d; ++i) fe(a * d + i) += N(a) * b(i) * dV;
  }
}

void facet_load(ElementType type, const Eigen::MatrixXd& Xe, const Eigen::Vector3d& t,
                Eigen::VectorXd& fe) {
  const int n = static_cast<int>(Xe.rows()), d = static_cast<int>(Xe.cols());
  const int rd = reference_dim(type);
  fe.setZero(n * d);
  Eigen::VectorXd N(n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dN(n, rd);
  for (const auto& qp : quadrature(type, quadrature_degree(type, Integrand::mass))) {
    shape_functions(type, qp.xi, N.data(), dN.data());
    const Eigen::MatrixXd T = Xe.transpose() * dN;  // tangents, d x rd
    double dA = 0.0;
    if (rd == 1) {
      dA = T.col(0).norm();
    } else {
      Eigen::Vector3d a = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
      a.head(d) = T.col(0);
      c.head(d) = T.col(1);
      dA = a.cross(c).norm();
    }
    dA *= qp.weight;
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < d; ++i) fe(k * d + i) += N(k) * t(i) * dA;
  }
}

void follower_pressure_2d(ElementType type, const Eigen::MatrixXd& x, double pressure,
                          double outward_sign, Eigen::VectorXd& fe, Eigen::MatrixXd& Ke) {
  const int n = static_cast<int>(x.rows());
  fe.setZero(2 * n);
  Ke.setZero(2 * n, 2 * n);
  Eigen::VectorXd N(n), dN(n);
  Eigen::Matrix2d R;
  R << 0.0, 1.0, -1.0, 0.0;
  const double c = -pressure * outward_sign;
  for (const auto& qp : quadrature(type, quadrature_degree(type, Integrand::mass) + 1)) {
    shape_functions(type, qp.xi, N.data(), dN.data());
    const Eigen::Vector2d tau = x.transpose() * dN;
    const Eigen::Vector2d Rt = R * tau;
    for (int a = 0; a < n; ++a) {
      fe.segment<2>(2 * a) += c * qp.weight * N(a) * Rt;
      for (int b = 0; b < n; ++b) Ke.block<2, 2>(2 * a, 2 * b) += c * qp.weight * N(a) * dN(b) * R;
    }
  }
}

}  // namespace partita::fem
