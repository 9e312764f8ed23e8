#pragma once
// Constant relaxation  x^{k+1} = x^k + omega r^k,  r^k = H(x^k) - x^k.
//
// On a linear map H(x) = A x + b the error obeys e^{k+1} = (I - omega (I - A)) e^k, so the
// iteration converges iff |1 - omega (1 - lambda)| < 1 for every eigenvalue lambda of A. For
// Dirichlet-Neumann FSI the added-mass eigenvalues are real and negative (lambda <= 0), and a
// fixed omega < 2 / (1 - lambda_min) is needed; the optimum is 2 / (2 - lambda_min - lambda_max).
// kind "none" is the same class with omega = 1 (the plain block Gauss-Seidel / Jacobi iteration).
#include <string>

#include "acceleration.hpp"

namespace partita::coupler {

class ConstantRelaxation final : public Acceleration {
 public:
  // `name` is "none" (omega must be 1) or "constant".
  ConstantRelaxation(double omega, std::string name);
  void initialize(const std::vector<FieldBlock>& blocks) override;
  void start_window() override;
  Eigen::VectorXd accelerate(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out) override;
  double relaxation() const override { return omega_; }
  std::string name() const override { return name_; }
  SavedState save() const override;
  void load(const SavedState& state) override;

 private:
  double omega_;
  std::string name_;
  std::vector<FieldBlock> resolved_;
  Eigen::Index size_ = -1;
  int window_ = 0;
  int iteration_ = 0;
};

}  // namespace partita::coupler
