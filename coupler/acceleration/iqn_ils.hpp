#pragma once
// Interface quasi-Newton with an approximation of the inverse Jacobian from a least-squares
// model (IQN-ILS), Degroote, Bathe & Vierendeels, Comput Struct 87 (2009) 793-801,
// doi:10.1016/j.compstruc.2008.11.013.
//
// Convention (the paper's): x^k is the input of H, x~^k = H(x^k) its output, r^k = x~^k - x^k.
// Columns are differences with respect to the latest iterate, newest first:
//   V = [r^k - r^{k-1}, ..., r^k - r^0],   W = [x~^k - x~^{k-1}, ..., x~^k - x~^0].
// We want r^{k+1} = 0, i.e. a change of residual dr = -r^k. Modelling dr in the span of V,
// dr = V c with c = argmin |V c + r^k|; the same combination of the outputs changes x~ by W c,
// and since x = x~ - r:  dx = W c - V c = W c + r^k, so
//   x^{k+1} = x^k + r^k + W c = x~^k + W c.
// Exactness on a linear map H(x) = A x + b: a column pair is (V, W) = ((A - I) D, A D) with D the
// matching differences of x, so W = V + D and (with B = I - A, B D = -V)
//   r^{k+1} = r^k - B (x^{k+1} - x^k) = r^k - B (r^k + V c + D c) = A (r^k + V c):
// the new residual is A times the least-squares residual. When V has n independent columns the
// least-squares residual is zero and so is r^{k+1}. The
// x-differences span the Krylov space K_k(A, r^0); for linear maps the method is equivalent to
// GMRES (Haelterman, Degroote, Van Heule & Vierendeels, SIAM J Numer Anal 47 (2010) 4660-4679,
// doi:10.1137/090750354),
// so x^{n+1} is the fixed point of an n-dimensional linear map: n + 1 calls to accelerate().
//
// Windows. Columns of the last `reused_windows` windows are kept (each window's block formed
// with that window's last iterate) and appended after the current window's columns; with them
// even the first iteration of a window is a quasi-Newton step. Otherwise (first window, or no
// columns left after filtering) the step is constant relaxation with initial_relaxation.
// Departure from the paper: a window that converged in one call contributes no column and does
// not count towards reused_windows; it carries no new information, and letting it push an
// informative older block out would make a converged run alternate between fast and slow
// windows. `max_columns` caps the total, dropping the oldest columns first.
//
// Filtering (the least-squares system loses rank as iterates converge or old columns repeat new
// ones). V is factorized column by column, newest first, by classical Gram-Schmidt with one
// re-orthogonalization ("twice is enough": Q orthonormal to rounding); column i's new direction
// has length |R_ii|. A dropped column is deleted from storage (V and W) for good.
//   qr1: drop if |R_ii| < filter_limit * |V|_F. preCICE's QR1 compares with |R|_F; for a thin QR
//        |R|_F = |V|_F, here of all candidate columns (one pass, no refactorization).
//   qr2: drop if |R_ii| < filter_limit * |v_i| (Haelterman, Bogaers, Scheufele, Uekermann &
//        Mehl, Comput Struct 171 (2016) 9-17, doi:10.1016/j.compstruc.2016.04.001): a column
//        whose new direction is a small part of itself; independent of the column's length.
//   none: no filter. With every filter a column with |R_ii| <= 100 eps |v_i| is dropped: it is
//        dependent to rounding, and keeping it would amplify rounding by ~1/eps in c.
//
// Scaling (parallel schemes stack fields of different units, e.g. displacement ~1e-3 m and
// force ~1e5 N; the least-squares fit and the filters would see only the large one). Each
// FieldBlock b is divided by a factor s_b, the norm of that block of r (scaling = "residual")
// or of H(x) (scaling = "value") at the first call of the first window, then fixed. V, W and r
// are stored and solved in the scaled variables; the step W c is multiplied back by s_b. The
// factor is fixed because stored columns of earlier iterations and windows must be in the same
// variables as new ones; re-scaling every window would mix units inside V. A block that is zero
// at that call keeps s_b = 1 until its first non-zero value, and the stored columns are then
// converted, so the fit stays consistent.
#include <deque>
#include <limits>
#include <string>
#include <vector>

#include "acceleration.hpp"
#include "least_squares.hpp"

namespace partita::coupler {

struct IqnIlsOptions {
  double initial_relaxation = 0.5;
  int max_columns = 100;
  int reused_windows = 10;
  QrFilter filter = QrFilter::qr2;
  double filter_limit = 1e-2;
  BlockScaling scaling = BlockScaling::value;
};

class IqnIls final : public Acceleration {
 public:
  explicit IqnIls(const IqnIlsOptions& options);
  void initialize(const std::vector<FieldBlock>& blocks) override;
  void start_window() override;
  Eigen::VectorXd accelerate(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out) override;
  void end_window() override;
  // NaN after a quasi-Newton step; initial_relaxation after a constant-relaxation fallback.
  double relaxation() const override { return omega_used_; }
  int columns() const override { return columns_used_; }
  std::string name() const override { return "iqn-ils"; }
  // The reused windows' columns V, W (scaled, newest window first, each m x k column-major),
  // the block scaling factors and which are fixed, the last step's relaxation and column count
  // (reported until the next accelerate()), and the counters. Between windows only: the current
  // window's iterates are not part of it.
  SavedState save() const override;
  void load(const SavedState& state) override;
  // Columns removed by the filter since the start (for logs and tests).
  int filtered_columns() const { return filtered_; }
  // The scaling factor of each block (1 where not yet set or scaling = "none").
  const std::vector<double>& scaling_factors() const { return scales_.factors(); }

 private:
  struct Iterate {
    Eigen::VectorXd r;      // scaled residual
    Eigen::VectorXd x_out;  // scaled H(x)
  };
  struct Column {
    Eigen::VectorXd v;  // scaled residual difference
    Eigen::VectorXd w;  // scaled output difference
  };

  void update_scaling(const Eigen::VectorXd& r, const Eigen::VectorXd& x_out);
  void limit_columns();
  Eigen::VectorXd relax(const Eigen::VectorXd& x_in, const Eigen::VectorXd& r);

  IqnIlsOptions opt_;
  Eigen::Index size_ = -1;
  detail::BlockScales scales_;    // holds the resolved blocks once size_ is known
  std::vector<Iterate> current_;  // this window, oldest first
  // Earlier windows, newest first; inside a window, columns newest first.
  std::deque<std::vector<Column>> history_;
  double omega_used_ = std::numeric_limits<double>::quiet_NaN();
  int columns_used_ = 0;
  int filtered_ = 0;
  int window_ = 0;
  int iteration_ = 0;
};

}  // namespace partita::coupler
