#pragma once
// Linear fixed-point maps H(x) = A x + b with a known fixed point, and the one-window driver,
// shared by the acceleration tests (test_acceleration.cpp, test_iqn_imvj.cpp).
#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <functional>

#include "coupler/acceleration/acceleration.hpp"

namespace partita::coupler::test {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct LinearMap {
  MatrixXd a;
  VectorXd b;
  VectorXd operator()(const VectorXd& x) const { return a * x + b; }
  VectorXd fixed_point() const {
    const auto n = a.rows();
    return (MatrixXd::Identity(n, n) - a).fullPivLu().solve(b);
  }
  // |(I - A)^{-1}|_2: converts a residual bound into an error bound, |x - x*| <= this * |r|.
  double inverse_norm() const {
    const auto n = a.rows();
    Eigen::JacobiSVD<MatrixXd> svd(MatrixXd::Identity(n, n) - a);
    return 1.0 / svd.singularValues().minCoeff();
  }
};

struct WindowRun {
  int calls = 0;  // accelerate() calls before the residual test passed
  bool converged = false;
  VectorXd x;           // the last input of H (the accepted iterate)
  double residual = 0;  // |H(x) - x| there
};

enum class Measure { relative_to_first, absolute };

// One window of the scheme: evaluate H, test |r| <= tol |r^0| (or <= tol), accelerate.
inline WindowRun iterate(Acceleration& acc, const std::function<VectorXd(const VectorXd&)>& h,
                         VectorXd x, double tol, int max_calls,
                         Measure measure = Measure::relative_to_first) {
  WindowRun run;
  acc.start_window();
  double r0 = -1.0;
  for (;;) {
    const VectorXd y = h(x);
    const double r = (y - x).norm();
    if (r0 < 0) r0 = r;
    run.x = x;
    run.residual = r;
    const double bound = measure == Measure::relative_to_first ? tol * r0 : tol;
    if (r <= bound) {
      run.converged = true;
      break;
    }
    if (run.calls == max_calls || !std::isfinite(r)) break;
    x = acc.accelerate(x, y);
    ++run.calls;
  }
  acc.end_window();
  return run;
}

// A = S diag(lambda) S^{-1} with S = I + 0.3 * (random), well conditioned and non-normal.
inline MatrixXd with_eigenvalues(const VectorXd& lambda, unsigned seed) {
  const auto n = lambda.size();
  std::srand(seed);
  const MatrixXd s = MatrixXd::Identity(n, n) + 0.3 / std::sqrt(double(n)) * MatrixXd::Random(n, n);
  return s * lambda.asDiagonal() * s.inverse();
}

// A symmetric A = Q diag(lambda) Q^T with a random orthogonal Q.
inline MatrixXd symmetric_with_eigenvalues(const VectorXd& lambda, unsigned seed, MatrixXd* q_out) {
  const auto n = lambda.size();
  std::srand(seed);
  Eigen::HouseholderQR<MatrixXd> qr(MatrixXd::Random(n, n));
  const MatrixXd q = qr.householderQ();
  if (q_out) *q_out = q;
  return q * lambda.asDiagonal() * q.transpose();
}

inline LinearMap divergent_map(int n) {
  // Eigenvalues of A on both sides of 1 and up to 3 in modulus: plain iteration diverges and no
  // scalar relaxation converges (the 1 - lambda have both signs).
  VectorXd lambda(n);
  for (int i = 0; i < n; ++i) lambda[i] = -3.0 + 5.5 * i / (n - 1);  // -3 ... 2.5
  for (int i = 0; i < n; ++i) {
    if (std::abs(lambda[i] - 1.0) < 0.2) lambda[i] += 0.35;
  }
  return LinearMap{with_eigenvalues(lambda, 11), VectorXd::LinSpaced(n, -1.0, 1.0)};
}

}  // namespace partita::coupler::test
