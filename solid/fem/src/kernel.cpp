#include "partita/fem/kernel.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "partita/fem/element.hpp"

namespace partita::fem {

namespace {

// Reference gradients at a quadrature point: dNdX (nodes x dim) and the volume factor |det J|
// (for the mass and dead loads, built once; internal_force.cpp keeps its own per element).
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
