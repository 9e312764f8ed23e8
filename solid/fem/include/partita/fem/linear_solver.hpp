#pragma once
// Sparse direct solves through SuiteSparse (Eigen's CholmodSupport / UmfPackSupport).
//
// Usage: SparseDirectSolver s(LinearSolverKind::automatic);
//        per Newton step: s.factorize(K); du = s.solve(-r);
// The symbolic analysis (fill-reducing ordering, elimination tree) is done on the first
// factorize() only; later calls reuse it, so the matrix must keep its sparsity pattern
// (Model guarantees that). `automatic` starts with CHOLMOD (LL^T, simplicial or supernodal as
// CHOLMOD's flop-count rule picks, for the SPD tangent of a stable equilibrium) and switches for good to UMFPACK (LU) the first time the
// matrix is not positive definite (e.g. compressive geometric stiffness past a limit point).
#include <Eigen/Core>
#include <memory>

#include "partita/fem/model.hpp"

namespace partita::fem {

enum class LinearSolverKind { automatic, cholmod, umfpack };

class SparseDirectSolver {
 public:
  explicit SparseDirectSolver(LinearSolverKind kind);
  ~SparseDirectSolver();
  SparseDirectSolver(const SparseDirectSolver&) = delete;
  SparseDirectSolver& operator=(const SparseDirectSolver&) = delete;

  // Throws NumericalError when the matrix is singular (with the likely cause).
  void factorize(const SparseMatrix& A);
  // Throws NumericalError when the solve residual shows a (numerically) singular matrix.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  LinearSolverKind active() const;  // cholmod or umfpack once factorized
  int symbolic_analyses() const;    // how many analyzePattern calls were made
  int factorizations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace partita::fem
