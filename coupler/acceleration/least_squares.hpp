#pragma once
// The pieces IQN-ILS and IQN-IMVJ share (internal to coupler/acceleration): the column-by-column
// QR factorization of V with the filters, and the block scaling of stacked fields. The reasons
// for each filter and for fixed scaling factors are in iqn_ils.hpp.
#include <functional>
#include <vector>

#include "acceleration.hpp"

namespace partita::coupler {

enum class QrFilter { none, qr1, qr2 };
enum class BlockScaling { none, residual, value };

namespace detail {

// Thin QR of the candidate columns (newest first) by classical Gram-Schmidt with one
// re-orthogonalization, skipping the columns the filter drops. The first rank() columns of q
// and the leading rank() x rank() corner of r hold the factorization of the kept columns.
struct FilteredQr {
  Eigen::MatrixXd q;
  Eigen::MatrixXd r;
  std::vector<std::size_t> kept;     // indices into the candidates, in order
  std::vector<std::size_t> dropped;  // likewise
  Eigen::Index rank() const { return static_cast<Eigen::Index>(kept.size()); }
};

// Drops column i when |R_ii| <= 100 eps |v_i| (whatever the filter), and in addition
//   qr1: when |R_ii| < limit * |V|_F (all candidates),   qr2: when |R_ii| < limit * |v_i|.
FilteredQr filtered_qr(const std::vector<const Eigen::VectorXd*>& columns, Eigen::Index rows,
                       QrFilter filter, double limit);

// Block scaling factors, fixed once set (see iqn_ils.hpp, "Scaling").
class BlockScales {
 public:
  void reset(const std::vector<FieldBlock>& blocks, BlockScaling mode);
  // Sets the factor of every block not yet set from the norm of that block of r (residual) or
  // x_out (value), when that norm is positive and finite. Stored vectors were divided by the
  // old factor: convert(block, old / new) is called first so the caller can convert them.
  void update(const Eigen::VectorXd& r, const Eigen::VectorXd& x_out,
              const std::function<void(const FieldBlock&, double)>& convert);
  Eigen::VectorXd scaled(const Eigen::VectorXd& x) const;
  Eigen::VectorXd unscaled(const Eigen::VectorXd& x) const;
  const std::vector<FieldBlock>& blocks() const { return blocks_; }
  const std::vector<double>& factors() const { return scale_; }
  // For save(): 1 where set, else 0.
  std::vector<double> set_flags() const;
  void restore(const std::vector<double>& factors, const std::vector<double>& set_flags);
  void clear();

 private:
  std::vector<FieldBlock> blocks_;
  BlockScaling mode_ = BlockScaling::none;
  std::vector<double> scale_;
  std::vector<bool> set_;
};

}  // namespace detail
}  // namespace partita::coupler
