#pragma once
// The two fixed linear systems of a time step, each factorized once and reused every step.
//
// PressureSolver: A phi = r with A = D G the MAC pressure Laplacian (operators.hpp). With W_c
//   the cell volumes, -W_c A = (W_c D) W_f^{-1} (W_c D)^T is symmetric positive semi-definite
//   (G = -W_f^{-1} D^T W_c); it is factorized once with CHOLMOD's simplicial Cholesky
//   (Chen, Davis, Hager, Rajamanickam 2008, doi:10.1145/1391989.1391995) and each solve
//   multiplies the right-hand side by W_c (on a uniform grid W_c is a constant and this is the
//   plain -A). When A is singular (no outflow: periodic or closed box) the constant null space
//   is removed by PINNING: cell 0 gets phi_0 = 0 (its row and column replaced by the identity).
//   This is exact for a compatible right-hand side (sum W_c r = 0, true for r = D u* because
//   W_c D telescopes to the boundary flux, which is zero without outflow): the dropped equation
//   is the negative sum of the others, because the rows of W_c A sum to -(G 1)^T W_f G = 0.
//
// HelmholtzSolver: (I - a L) x = r for one velocity component (Crank-Nicolson diffusion,
//   a = nu dt / 2). Prescribed faces keep x = r. Their columns are moved to the right-hand side,
//   and every row is weighted by its face's control volume (W_f L is symmetric; on a uniform
//   grid the weights are 1, and 1/2 on outflow faces, which carry half a volume); the
//   remaining matrix is symmetric positive definite and is factorized once per dt with
//   CHOLMOD (the constructor checks the symmetry).
#include <memory>

#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {

// What the time step needs of a pressure solver: PressureSolver (CHOLMOD, any grid) or
// FastPressureSolver (fast_poisson.hpp: transform + tridiagonal, one uniform direction).
class PressureSolverInterface {
 public:
  virtual ~PressureSolverInterface() = default;
  // Solves A phi = rhs (A = D G); throws NumericalError on a failed solve.
  virtual void solve(const Vec& rhs, Vec& phi) const = 0;
  // Seconds spent in the one-time setup (factorization, or pivots and transform plans).
  virtual double factorize_seconds() const = 0;
};

class PressureSolver final : public PressureSolverInterface {
 public:
  // `cell_weight`: the cell volumes W_c (any positive multiple).
  PressureSolver(const SpMat& laplacian, const Vec& cell_weight, bool singular);
  ~PressureSolver() override;
  PressureSolver(const PressureSolver&) = delete;
  PressureSolver& operator=(const PressureSolver&) = delete;

  // Solves A phi = rhs. Throws NumericalError on a failed solve.
  void solve(const Vec& rhs, Vec& phi) const override;
  double factorize_seconds() const override { return factorize_seconds_; }
  // Nonzeros of the Cholesky factor L (its memory: 12 bytes each, a double and an int index).
  long factor_nonzeros() const;
  // Numeric refactorization with a new matrix of the same sparsity pattern (the symbolic
  // analysis and fill-reducing ordering are kept): the variable-coefficient pressure matrix
  // D R^-1 G of the mixture density when the density changes. Returns the seconds it took.
  double refactor(const SpMat& laplacian);

 private:
  SpMat prepare(const SpMat& laplacian) const;  // -W_c A, symmetry checked, pinned
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Vec weight_;
  bool singular_;
  double factorize_seconds_ = 0.0;
};

class HelmholtzSolver {
 public:
  // Factorizes I - a L; `prescribed` marks faces with a given value, `row_weight` the weight
  // that symmetrizes each row (the face volumes, any positive multiple).
  // `mass` (optional, one value per face, > 0): solves (M - a L) x = r with M = diag(mass)
  // instead (the mixture density rho_bar/rho_f on the diagonal, solver.hpp).
  // `cg_tolerance` > 0: no factorization; each solve is a Jacobi-preconditioned conjugate
  // gradient (Eigen) to that relative residual, warm-started from the x passed in (when it has
  // the right size), and
  // refactor() only sets the diagonal to its value for the new mass (no factorization; the
  // matrix is bit for bit the one the constructor assembles for that mass, whatever was set
  // before). With the Jacobi scaling the spectrum lies in
  // [1 - g, 1 + g], g = S/(m_min + S) < 1, S = 2 a (1/hx^2 + 1/hy^2) (Gershgorin on a uniform
  // grid), condition number <= 1 + 2 S/m_min: few iterations while nu dt/h^2 is moderate.
  HelmholtzSolver(const SpMat& laplacian, double a, const std::vector<bool>& prescribed,
                  const Vec& row_weight, const Vec& mass = Vec(), double cg_tolerance = 0.0);
  ~HelmholtzSolver();
  HelmholtzSolver(const HelmholtzSolver&) = delete;
  HelmholtzSolver& operator=(const HelmholtzSolver&) = delete;

  void solve(const Vec& rhs, Vec& x) const;
  double coefficient() const { return a_; }
  // Numeric refactorization with a new mass diagonal (same pattern: the symbolic analysis is
  // kept). Returns the seconds it took.
  double refactor(const Vec& mass);
  int last_iterations() const { return iterations_; }  // CG iterations of the last solve

 private:
  SpMat assemble(const Vec& mass);  // W (M - a L) on the free faces; fills impl_->lift
  SpMat laplacian_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double a_;
  std::vector<bool> prescribed_;
  Vec weight_;
  double cg_tolerance_ = 0.0;
  mutable int iterations_ = 0;
};

}  // namespace partita::ns2d
