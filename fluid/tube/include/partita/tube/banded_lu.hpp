#pragma once
// Banded LU with partial pivoting (the LINPACK dgbfa/dgbsl algorithm) for the tube's Newton
// systems. With the unknowns interleaved as (v_0, p_0, v_1, p_1, ..., v_N) and each equation
// placed at the position of "its" unknown (momentum j at v_j, mass i at p_i), the fluid
// Jacobian has bandwidth 2 and the monolithic one (tube law substituted) bandwidth 3, so a
// factorization costs O(N) flops: about 20 times faster than a general sparse LU at N = 100.
#include <Eigen/Sparse>
#include <vector>

namespace partita::tube {

class BandedLU {
 public:
  // Factorizes B = P_o A P_o^T, P_o the ordering: row/column k of A goes to order[k] of B.
  // Returns false when a pivot is exactly zero (A singular).
  bool factorize(const Eigen::SparseMatrix<double>& a, const std::vector<int>& order);
  // Solves A x = b with the last factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  int lower_bandwidth() const { return kl_; }
  int upper_bandwidth() const { return ku_; }

 private:
  double& at(int i, int j) { return ab_[static_cast<std::size_t>(i) * w_ + (j - i + kl_)]; }
  double at(int i, int j) const { return ab_[static_cast<std::size_t>(i) * w_ + (j - i + kl_)]; }
  int n_ = 0, kl_ = 0, ku_ = 0;
  std::size_t w_ = 0;  // stored band width 2 kl + ku + 1 (pivoting fills kl more superdiagonals)
  std::vector<double> ab_;
  std::vector<int> pivot_, order_;
};

}  // namespace partita::tube
