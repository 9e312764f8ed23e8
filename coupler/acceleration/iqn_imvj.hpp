#pragma once
// Interface quasi-Newton with an inverse Jacobian built from multiple secant conditions and
// carried from window to window (IQN-IMVJ): Bogaers, Kok, Reddy & Franz, Quasi-Newton methods
// for implicit black-box FSI coupling, CMAME 279 (2014) 113-132, doi:10.1016/j.cma.2014.06.033;
// Lindner, Mehl, Scheufele & Uekermann, A comparison of various quasi-Newton schemes for
// partitioned fluid-structure interaction, SISC 37(5) (2015) C250-C272 (the x~ form used here);
// Scheufele & Mehl, Robust multisecant quasi-Newton variants for parallel fluid-structure
// simulations and other multiphysics applications, SISC 39(5) (2017) S404-S433 (restarts).
//
// Convention and columns as IQN-ILS (iqn_ils.hpp): x^k the input of H, x~^k = H(x^k),
// r^k = x~^k - x^k, V = [r^k - r^{k-1}, ...], W = [x~^k - x~^{k-1}, ...] of the current window.
// J approximates the inverse Jacobian dx~/dr, and the step is  x^{k+1} = x~^k - J r^k.
// Within a window J is the matrix nearest to J_prev (Frobenius) that meets the secant
// conditions J V = W:
//   J = J_prev + (W - J_prev V) (V^T V)^{-1} V^T = J_prev + W~ Z^T,  Z^T = R^{-1} Q^T  (V = Q R).
// J is never formed inside a window: with c = -R^{-1} Q^T r^k (the IQN-ILS coefficients) and
// e = r^k + V c = r^k - Q Q^T r^k (the least-squares residual),
//   x^{k+1} = x~^k + W c - J_prev e.
// So J_prev acts only on the part of r^k the window's columns cannot explain; J_prev = 0 is
// IQN-ILS without reused windows. At end_window() J_prev += W~ Z^T with the window's last
// columns (filtered as in the iterations), so the next window starts from it: even its first
// step is x~^0 - J_prev r^0. Constant relaxation (initial_relaxation) only where J_prev = 0 and
// there are no columns: the first call of the first window and after an RS-0 restart.
// Exactness on a linear map H(x) = A x + b: dx~ = A (A - I)^{-1} dr, so once V holds n
// independent columns J V = W fixes J = W V^{-1}, the true inverse Jacobian, whatever J_prev
// was: at most n + 1 calls in a window, and the following windows of the same A converge in
// one call (the step from the true J is exact).
//
// Memory (restart, chunk). n is the interface vector size.
//   none: J_prev is a dense n x n matrix: 8 n^2 bytes, written into every restart checkpoint,
//         2 n^2 flops per call and 2 n^2 k per window end (k columns). Refused above
//         kMaxDenseSize = 2500 (50 MB; the 2D Turek-Hron flag with both fields stacked is
//         ~2400) with an error that points to restart = "svd".
//   zero: (RS-0) J_prev = Psi Phi^T, Psi, Phi n x p, each window appending its W~ and Z
//         (p grows by the window's k columns). After `chunk` windows that added columns, J_prev
//         is dropped (J_prev = 0) and the next window starts with constant relaxation.
//   svd:  (RS-SVD) as zero, but at the restart J_prev is replaced by its truncated SVD
//         Psi Phi^T = U S Y^T: singular values s_i > svd_truncation * s_0 are kept, at most
//         svd_max_rank of them; Psi = U S, Phi = Y. Computed without forming J: thin QRs
//         Psi = Qa Ra, Phi = Qb Rb, then the SVD of the small p x p matrix Ra Rb^T.
//   Bounded memory: between windows p <= svd_max_rank + (chunk - 1) * max_columns (svd),
//   (chunk - 1) * max_columns (zero).
// Departure (as in IQN-ILS): a window that converged in one call adds no columns and does not
// count towards `chunk`; otherwise a well-learned J would be dropped by windows that needed it.
//
// Filtering and scaling: as IQN-ILS (least_squares.hpp). J is stored in the scaled variables
// (x~_s = S^{-1} x~, r_s = S^{-1} r, so J_s = S^{-1} J S); a block whose factor is set late
// converts it: the block's rows of J (of Psi) times old/new, its columns (rows of Phi) divided.
#include <limits>
#include <string>
#include <vector>

#include "acceleration.hpp"
#include "least_squares.hpp"

namespace partita::coupler {

enum class ImvjRestart { none, zero, svd };

struct IqnImvjOptions {
  double initial_relaxation = 0.5;
  int max_columns = 100;  // per window; the oldest iterates of the window go first
  QrFilter filter = QrFilter::qr2;
  double filter_limit = 1e-2;
  BlockScaling scaling = BlockScaling::value;
  ImvjRestart restart = ImvjRestart::svd;
  int chunk = 8;                 // windows with columns between restarts (zero, svd)
  double svd_truncation = 1e-4;  // svd: keep s_i > svd_truncation * s_0
  int svd_max_rank = 100;        // svd: and at most this many
};

class IqnImvj final : public Acceleration {
 public:
  // restart = "none" refuses interface vectors with more entries than this (see above).
  static constexpr Eigen::Index kMaxDenseSize = 2500;

  explicit IqnImvj(const IqnImvjOptions& options);
  // Throws partita::Error when restart = "none" and the blocks exceed kMaxDenseSize.
  void initialize(const std::vector<FieldBlock>& blocks) override;
  void start_window() override;
  Eigen::VectorXd accelerate(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out) override;
  void end_window() override;
  // NaN after a quasi-Newton step; initial_relaxation after a constant-relaxation fallback.
  double relaxation() const override { return omega_used_; }
  // The current window's columns in the last step.
  int columns() const override { return columns_used_; }
  std::string name() const override { return "iqn-imvj"; }
  // J_prev (dense n x n column-major, or Psi and Phi n x p), the block scaling factors, the
  // last step's relaxation and column count, the restart counters. Between windows only.
  SavedState save() const override;
  void load(const SavedState& state) override;

  // For logs and tests: columns of Psi (restart zero, svd), n when a dense J_prev is held,
  // 0 when J_prev = 0; restarts done; columns removed by the filter.
  Eigen::Index jacobian_rank() const;
  int restarts() const { return restarts_; }
  int filtered_columns() const { return filtered_; }
  // J_prev in the unscaled variables (n x n; tests and diagnostics, O(n^2) memory).
  Eigen::MatrixXd jacobian() const;

 private:
  struct Iterate {
    Eigen::VectorXd r;      // scaled residual
    Eigen::VectorXd x_out;  // scaled H(x)
  };
  // The window's columns, newest first, after the filter (dropped iterates are erased).
  struct Columns {
    std::vector<Eigen::VectorXd> v, w;
    detail::FilteredQr qr;
  };

  void check_dense_size(Eigen::Index n) const;
  void convert_scaling(const FieldBlock& blk, double ratio);
  Columns window_columns();
  bool has_jacobian() const;
  Eigen::VectorXd apply_jacobian(const Eigen::VectorXd& v) const;
  Eigen::MatrixXd apply_jacobian(const Eigen::MatrixXd& v) const;
  void restart();

  IqnImvjOptions opt_;
  Eigen::Index size_ = -1;
  detail::BlockScales scales_;
  std::vector<Iterate> current_;  // this window, oldest first
  Eigen::MatrixXd dense_;         // restart = none: J_prev (empty until the first update)
  Eigen::MatrixXd psi_, phi_;     // restart = zero, svd: J_prev = psi_ phi_^T
  double omega_used_ = std::numeric_limits<double>::quiet_NaN();
  int columns_used_ = 0;
  int filtered_ = 0;
  int window_ = 0;
  int iteration_ = 0;
  int chunk_windows_ = 0;  // windows that added columns since the last restart
  int restarts_ = 0;
};

}  // namespace partita::coupler
