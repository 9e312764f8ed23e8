#include "partita/fem/linear_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>
#include <algorithm>
#include <optional>

#include "partita/common/error.hpp"

namespace partita::fem {

struct SparseDirectSolver::Impl {
  LinearSolverKind requested;
  LinearSolverKind active = LinearSolverKind::cholmod;
  // LL^T, simplicial or supernodal as CHOLMOD chooses (CHOLMOD_AUTO: supernodal when the
  // factorization's flops per nonzero of L reach Common->supernodal_switch, 40): the Turek-Hron
  // flag's 2556 DOFs factorize 1.5x faster simplicial, where the fixed supernodal choice spent
  // its time in small BLAS calls. The upper triangle (stype = +1): the factorization wants the
  // permuted matrix's upper part and gets it from an upper input with one transpose, from a lower
  // input with two (cholmod_transpose_sym was 10 % of a CSM3 step with Eigen::Lower).
  std::optional<Eigen::CholmodDecomposition<SparseMatrix, Eigen::Upper>> llt;
  std::optional<Eigen::UmfPackLU<SparseMatrix>> lu;
  SparseMatrix matrix;  // copy of the last factorized matrix, for the residual check
  bool factorized = false;
  int analyses = 0;
  int factorizations = 0;

  bool try_cholmod(const SparseMatrix& A) {
    if (!llt) {
      llt.emplace();
      // A non-SPD matrix is an expected event here (we switch to UMFPACK), not a warning to
      // print on stderr.
      llt->cholmod().print = 0;
      // LL^T also when simplicial (CHOLMOD's simplicial default is LDL^T, which factorizes an
      // indefinite matrix without complaint, and `automatic` would never move to LU).
      llt->cholmod().final_ll = 1;
      llt->analyzePattern(A);
      ++analyses;
    }
    llt->factorize(A);
    return llt->info() == Eigen::Success;
  }
  void umfpack(const SparseMatrix& A) {
    if (!lu) {
      lu.emplace();
      lu->analyzePattern(A);
      ++analyses;
    }
    lu->factorize(A);
    if (lu->info() != Eigen::Success) {
      throw NumericalError(
          "the stiffness matrix is singular (UMFPACK found a zero pivot). Likely causes: a "
          "rigid-body mode not removed by the Dirichlet conditions, a structural instability "
          "(buckling) at this load, or a material with zero stiffness");
    }
    active = LinearSolverKind::umfpack;
  }
};

SparseDirectSolver::SparseDirectSolver(LinearSolverKind kind) : impl_(std::make_unique<Impl>()) {
  impl_->requested = kind;
}
SparseDirectSolver::~SparseDirectSolver() = default;

void SparseDirectSolver::factorize(const SparseMatrix& A) {
  Impl& s = *impl_;
  // Same pattern as the last matrix (every Newton iteration): copy the values only.
  if (same_pattern(s.matrix, A)) {
    std::copy(A.valuePtr(), A.valuePtr() + A.nonZeros(), s.matrix.valuePtr());
  } else {
    s.matrix = A;
  }
  s.factorized = true;
  ++s.factorizations;
  if (s.requested == LinearSolverKind::umfpack ||
      (s.requested == LinearSolverKind::automatic && s.active == LinearSolverKind::umfpack)) {
    s.umfpack(A);
    return;
  }
  if (s.try_cholmod(A)) {
    s.active = LinearSolverKind::cholmod;
    return;
  }
  if (s.requested == LinearSolverKind::cholmod) {
    throw NumericalError(
        "CHOLMOD: the tangent stiffness is not positive definite (a limit or bifurcation "
        "point, or a rigid-body mode); use linear_solver = \"umfpack\" or \"automatic\"");
  }
  s.umfpack(A);
}

Eigen::VectorXd SparseDirectSolver::solve(const Eigen::VectorXd& b) const {
  const Impl& s = *impl_;
  if (!s.factorized) throw Error("internal: solve before factorize");
  Eigen::VectorXd x = s.active == LinearSolverKind::umfpack ? Eigen::VectorXd(s.lu->solve(b))
                                                            : Eigen::VectorXd(s.llt->solve(b));
  // A numerically singular matrix can factorize "successfully"; its solve residual shows it.
  const double bn = b.norm();
  const double rn = (s.matrix * x - b).norm();
  if (!x.allFinite() || (bn > 0.0 && rn > 1e-6 * bn)) {
    throw NumericalError("the linear solve failed (relative residual " + std::to_string(rn / bn) +
                         "): the stiffness matrix is numerically singular; a rigid-body mode "
                         "or a mechanism is likely");
  }
  return x;
}

LinearSolverKind SparseDirectSolver::active() const { return impl_->active; }
int SparseDirectSolver::symbolic_analyses() const { return impl_->analyses; }
int SparseDirectSolver::factorizations() const { return impl_->factorizations; }

}  // namespace partita::fem
