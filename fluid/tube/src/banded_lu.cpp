#include "partita/tube/banded_lu.hpp"

#include <algorithm>
#include <cmath>

namespace partita::tube {

bool BandedLU::factorize(const Eigen::SparseMatrix<double>& a, const std::vector<int>& order) {
  n_ = static_cast<int>(a.rows());
  order_ = order;
  kl_ = ku_ = 0;
  for (int c = 0; c < a.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, c); it; ++it) {
      const int d =
          order_[static_cast<std::size_t>(it.col())] - order_[static_cast<std::size_t>(it.row())];
      kl_ = std::max(kl_, -d);
      ku_ = std::max(ku_, d);
    }
  }
  w_ = static_cast<std::size_t>(2 * kl_ + ku_ + 1);
  ab_.assign(static_cast<std::size_t>(n_) * w_, 0.0);
  pivot_.assign(static_cast<std::size_t>(n_), 0);
  for (int c = 0; c < a.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, c); it; ++it) {
      at(order_[static_cast<std::size_t>(it.row())], order_[static_cast<std::size_t>(it.col())]) +=
          it.value();
    }
  }
  for (int k = 0; k < n_; ++k) {
    const int last_row = std::min(n_ - 1, k + kl_);
    const int last_col = std::min(n_ - 1, k + kl_ + ku_);
    int p = k;
    for (int i = k + 1; i <= last_row; ++i) {
      if (std::abs(at(i, k)) > std::abs(at(p, k))) p = i;
    }
    pivot_[static_cast<std::size_t>(k)] = p;
    if (at(p, k) == 0.0) return false;
    if (p != k) {
      for (int j = k; j <= last_col; ++j) std::swap(at(k, j), at(p, j));
    }
    const double inv = 1.0 / at(k, k);
    for (int i = k + 1; i <= last_row; ++i) {
      const double l = at(i, k) * inv;
      at(i, k) = l;  // multiplier, kept in place (LINPACK: not permuted by later interchanges)
      if (l == 0.0) continue;
      for (int j = k + 1; j <= last_col; ++j) at(i, j) -= l * at(k, j);
    }
  }
  return true;
}

Eigen::VectorXd BandedLU::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd y(n_);
  for (int k = 0; k < n_; ++k) y[order_[static_cast<std::size_t>(k)]] = b[k];
  for (int k = 0; k < n_; ++k) {
    const int p = pivot_[static_cast<std::size_t>(k)];
    if (p != k) std::swap(y[k], y[p]);
    const int last_row = std::min(n_ - 1, k + kl_);
    for (int i = k + 1; i <= last_row; ++i) y[i] -= at(i, k) * y[k];
  }
  for (int k = n_ - 1; k >= 0; --k) {
    const int last_col = std::min(n_ - 1, k + kl_ + ku_);
    double s = y[k];
    for (int j = k + 1; j <= last_col; ++j) s -= at(k, j) * y[j];
    y[k] = s / at(k, k);
  }
  Eigen::VectorXd x(n_);
  for (int k = 0; k < n_; ++k) x[k] = y[order_[static_cast<std::size_t>(k)]];
  return x;
}

}  // namespace partita::tube
