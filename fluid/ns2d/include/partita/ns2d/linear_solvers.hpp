#pragma once
// The two fixed linear systems of a time step, each factorized once and reused every step.
//
// PressureSolver: A phi = r with A = D G the MAC pressure Laplacian (operators.hpp). -A is
//   symmetric positive semi-definite; it is factorized once with CHOLMOD's supernodal Cholesky
//   (Chen, Davis, Hager, Rajamanickam 2008, doi:10.1145/1391989.1391995). When A is singular
//   (no outflow: periodic or closed box) the constant null space is removed by PINNING: cell 0
//   gets phi_0 = 0 (its row and column replaced by the identity). This is exact for a
//   compatible right-hand side (sum r = 0, true for r = D u* because D telescopes to the
//   boundary flux, which is zero without outflow): the dropped equation is the negative sum of
//   the others.
//
// HelmholtzSolver: (I - a L) x = r for one velocity component (Crank-Nicolson diffusion,
//   a = nu dt / 2). Prescribed faces keep x = r. Their columns are moved to the right-hand side,
//   and the rows of outflow faces (a half control volume, mirrored ghost) are weighted by 1/2;
//   the remaining matrix is symmetric positive definite and is factorized once per dt with
//   CHOLMOD (the constructor checks the symmetry).
#include <memory>

#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {

class PressureSolver {
 public:
  PressureSolver(const SpMat& laplacian, bool singular);
  ~PressureSolver();
  PressureSolver(const PressureSolver&) = delete;
  PressureSolver& operator=(const PressureSolver&) = delete;

  // Solves A phi = rhs. Throws NumericalError on a failed solve.
  void solve(const Vec& rhs, Vec& phi) const;
  double factorize_seconds() const { return factorize_seconds_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool singular_;
  double factorize_seconds_ = 0.0;
};

class HelmholtzSolver {
 public:
  // Factorizes I - a L; `prescribed` marks faces with a given value, `row_weight` the weight
  // that symmetrizes each row (1, or 1/2 on outflow faces).
  HelmholtzSolver(const SpMat& laplacian, double a, const std::vector<bool>& prescribed,
                  const Vec& row_weight);
  ~HelmholtzSolver();
  HelmholtzSolver(const HelmholtzSolver&) = delete;
  HelmholtzSolver& operator=(const HelmholtzSolver&) = delete;

  void solve(const Vec& rhs, Vec& x) const;
  double coefficient() const { return a_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double a_;
  std::vector<bool> prescribed_;
  Vec weight_;
};

}  // namespace partita::ns2d
