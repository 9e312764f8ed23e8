#include "iqn_imvj.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "partita/common/error.hpp"
#include "support.hpp"

namespace partita::coupler {

IqnImvj::IqnImvj(const IqnImvjOptions& options) : opt_(options) {
  assert(opt_.initial_relaxation > 0.0 && opt_.initial_relaxation <= 1.0);
  assert(opt_.max_columns >= 1 && opt_.chunk >= 1 && opt_.filter_limit > 0.0);
  assert(opt_.svd_truncation >= 0.0 && opt_.svd_max_rank >= 1);
}

void IqnImvj::check_dense_size(Eigen::Index n) const {
  if (opt_.restart != ImvjRestart::none || n <= kMaxDenseSize) return;
  const double mb = 8.0 * static_cast<double>(n) * static_cast<double>(n) / 1e6;
  throw Error("iqn-imvj acceleration: `restart = \"none\"` keeps the inverse Jacobian as a dense " +
              std::to_string(n) + " x " + std::to_string(n) + " matrix (" +
              std::to_string(static_cast<long long>(mb)) +
              " MB, written into every restart checkpoint); the limit is " +
              std::to_string(kMaxDenseSize) +
              " interface values. Set `coupling.acceleration.iqn-imvj.restart = \"svd\"`, which "
              "keeps a truncated low-rank Jacobian (or \"zero\"), or use kind = \"iqn-ils\".");
}

void IqnImvj::initialize(const std::vector<FieldBlock>& blocks) {
  Eigen::Index n = 0;
  for (const auto& b : blocks) n += std::max<Eigen::Index>(b.size, 0);
  check_dense_size(n);
  Acceleration::initialize(blocks);
  size_ = -1;
  current_.clear();
  scales_.clear();
  dense_.resize(0, 0);
  psi_.resize(0, 0);
  phi_.resize(0, 0);
}

void IqnImvj::start_window() {
  ++window_;
  iteration_ = 0;
  current_.clear();  // iterates of an abandoned window must not mix with this one
}

bool IqnImvj::has_jacobian() const { return dense_.size() > 0 || psi_.cols() > 0; }

Eigen::Index IqnImvj::jacobian_rank() const {
  return dense_.size() > 0 ? dense_.rows() : psi_.cols();
}

Eigen::VectorXd IqnImvj::apply_jacobian(const Eigen::VectorXd& v) const {
  if (dense_.size() > 0) return dense_ * v;
  if (psi_.cols() > 0) return psi_ * (phi_.transpose() * v);
  return Eigen::VectorXd::Zero(v.size());
}

Eigen::MatrixXd IqnImvj::apply_jacobian(const Eigen::MatrixXd& v) const {
  if (dense_.size() > 0) return dense_ * v;
  if (psi_.cols() > 0) return psi_ * (phi_.transpose() * v);
  return Eigen::MatrixXd::Zero(v.rows(), v.cols());
}

Eigen::MatrixXd IqnImvj::jacobian() const {
  const Eigen::Index n = std::max<Eigen::Index>(size_, 0);
  Eigen::MatrixXd j = apply_jacobian(Eigen::MatrixXd::Identity(n, n).eval());
  // J = S J_s S^{-1}: rows times the block factor, columns divided by it.
  for (std::size_t b = 0; b < scales_.blocks().size(); ++b) {
    const auto& blk = scales_.blocks()[b];
    j.middleRows(blk.offset, blk.size) *= scales_.factors()[b];
    j.middleCols(blk.offset, blk.size) /= scales_.factors()[b];
  }
  return j;
}

void IqnImvj::convert_scaling(const FieldBlock& blk, double ratio) {
  for (auto& it : current_) {
    it.r.segment(blk.offset, blk.size) *= ratio;
    it.x_out.segment(blk.offset, blk.size) *= ratio;
  }
  // J_s' = D J_s D^{-1}, D = ratio on the block.
  if (dense_.size() > 0) {
    dense_.middleRows(blk.offset, blk.size) *= ratio;
    dense_.middleCols(blk.offset, blk.size) /= ratio;
  }
  if (psi_.cols() > 0) {
    psi_.middleRows(blk.offset, blk.size) *= ratio;
    phi_.middleRows(blk.offset, blk.size) /= ratio;
  }
}

IqnImvj::Columns IqnImvj::window_columns() {
  Columns c;
  const Iterate& latest = current_.back();
  for (std::size_t i = current_.size() - 1; i-- > 0;) {
    c.v.push_back(latest.r - current_[i].r);
    c.w.push_back(latest.x_out - current_[i].x_out);
  }
  std::vector<const Eigen::VectorXd*> cand;
  for (const auto& v : c.v) cand.push_back(&v);
  c.qr = detail::filtered_qr(cand, size_, opt_.filter, opt_.filter_limit);
  // Candidate i is the difference to iterate current_.size() - 2 - i; erase from the oldest
  // end of the window so the indices still to be erased stay valid.
  filtered_ += static_cast<int>(c.qr.dropped.size());
  const std::size_t newest_older = current_.size() - 2;
  for (auto it = c.qr.dropped.rbegin(); it != c.qr.dropped.rend(); ++it) {
    current_.erase(current_.begin() + static_cast<std::ptrdiff_t>(newest_older - *it));
  }
  return c;
}

Eigen::VectorXd IqnImvj::accelerate(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out) {
  detail::require_size(x_in, x_out, size_, name());
  if (size_ < 0) {
    check_dense_size(x_in.size());
    size_ = x_in.size();
    scales_.reset(detail::resolve_blocks(blocks_, size_, name()), opt_.scaling);
  }
  detail::require_finite(x_in, x_out, scales_.blocks(), name(), window_, iteration_);
  ++iteration_;
  const Eigen::VectorXd r = x_out - x_in;
  scales_.update(r, x_out,
                 [this](const FieldBlock& blk, double ratio) { convert_scaling(blk, ratio); });
  current_.push_back({scales_.scaled(r), scales_.scaled(x_out)});
  while (current_.size() > static_cast<std::size_t>(opt_.max_columns) + 1)
    current_.erase(current_.begin());

  const Eigen::VectorXd r_s = current_.back().r;
  Eigen::VectorXd e = r_s;  // the part of r^k the window's columns leave unexplained
  Eigen::VectorXd wc = Eigen::VectorXd::Zero(size_);
  Eigen::Index p = 0;
  if (current_.size() >= 2) {
    const Columns cols = window_columns();
    p = cols.qr.rank();
    if (p > 0) {
      const auto q = cols.qr.q.leftCols(p);
      const Eigen::VectorXd qtr = q.transpose() * r_s;
      const Eigen::VectorXd c =
          -cols.qr.r.topLeftCorner(p, p).triangularView<Eigen::Upper>().solve(qtr);
      for (Eigen::Index j = 0; j < p; ++j)
        wc += c[j] * cols.w[cols.qr.kept[static_cast<std::size_t>(j)]];
      e -= q * qtr;
    }
  }
  columns_used_ = static_cast<int>(p);
  if (p == 0 && !has_jacobian()) {
    omega_used_ = opt_.initial_relaxation;
    return x_in + opt_.initial_relaxation * r;
  }
  omega_used_ = std::numeric_limits<double>::quiet_NaN();
  return x_out + scales_.unscaled(wc - apply_jacobian(e));
}

void IqnImvj::end_window() {
  if (current_.size() >= 2) {
    const Columns cols = window_columns();
    const Eigen::Index p = cols.qr.rank();
    if (p > 0) {
      Eigen::MatrixXd v(size_, p), w(size_, p);
      for (Eigen::Index j = 0; j < p; ++j) {
        const auto i = cols.qr.kept[static_cast<std::size_t>(j)];
        v.col(j) = cols.v[i];
        w.col(j) = cols.w[i];
      }
      const Eigen::MatrixXd w_tilde = w - apply_jacobian(v);
      // Z^T = R^{-1} Q^T (p x n), the pseudo-inverse of V.
      const Eigen::MatrixXd zt = cols.qr.r.topLeftCorner(p, p).triangularView<Eigen::Upper>().solve(
          cols.qr.q.leftCols(p).transpose());
      if (opt_.restart == ImvjRestart::none) {
        if (dense_.size() == 0) dense_ = Eigen::MatrixXd::Zero(size_, size_);
        dense_.noalias() += w_tilde * zt;
      } else {
        const Eigen::Index old = psi_.cols();
        psi_.conservativeResize(size_, old + p);
        phi_.conservativeResize(size_, old + p);
        psi_.rightCols(p) = w_tilde;
        phi_.rightCols(p) = zt.transpose();
        if (++chunk_windows_ >= opt_.chunk) restart();
      }
    }
  }
  current_.clear();
}

void IqnImvj::restart() {
  chunk_windows_ = 0;
  ++restarts_;
  if (opt_.restart == ImvjRestart::zero || psi_.cols() == 0) {
    psi_.resize(0, 0);
    phi_.resize(0, 0);
    return;
  }
  // Psi Phi^T = Qa (Ra Rb^T) Qb^T with thin QRs; the SVD of the small middle factor gives
  // that of J_prev.
  const Eigen::Index n = size_;
  const Eigen::Index k = std::min(n, psi_.cols());
  const Eigen::HouseholderQR<Eigen::MatrixXd> qa(psi_), qb(phi_);
  const Eigen::MatrixXd thin = Eigen::MatrixXd::Identity(n, k);
  const Eigen::MatrixXd q_a = qa.householderQ() * thin;
  const Eigen::MatrixXd q_b = qb.householderQ() * thin;
  const Eigen::MatrixXd r_a = qa.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd r_b = qb.matrixQR().topRows(k).triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(r_a * r_b.transpose(),
                                              Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::Index rank = 0;
  while (rank < s.size() && rank < opt_.svd_max_rank && s[rank] > 0.0 &&
         s[rank] > opt_.svd_truncation * s[0]) {
    ++rank;
  }
  psi_ = q_a * (svd.matrixU().leftCols(rank) * s.head(rank).asDiagonal());
  phi_ = q_b * svd.matrixV().leftCols(rank);
}

SavedState IqnImvj::save() const {
  SavedState s;
  s["size"] = {static_cast<double>(size_)};
  s["scale"] = scales_.factors();
  s["scale_set"] = scales_.set_flags();
  s["omega_used"] = {omega_used_};
  s["columns_used"] = {static_cast<double>(columns_used_)};
  s["filtered_columns"] = {static_cast<double>(filtered_)};
  s["window"] = {static_cast<double>(window_)};
  s["chunk_windows"] = {static_cast<double>(chunk_windows_)};
  s["restarts"] = {static_cast<double>(restarts_)};
  s["dense"] = {dense_.size() > 0 ? 1.0 : 0.0};
  s["jacobian"].assign(dense_.data(), dense_.data() + dense_.size());
  s["rank"] = {static_cast<double>(psi_.cols())};
  s["psi"].assign(psi_.data(), psi_.data() + psi_.size());
  s["phi"].assign(phi_.data(), phi_.data() + phi_.size());
  return s;
}

void IqnImvj::load(const SavedState& state) {
  const std::string n = name();
  size_ = static_cast<Eigen::Index>(detail::saved_integer(state, "size", -1, 1LL << 40, n));
  scales_.clear();
  current_.clear();
  if (size_ >= 0) {
    check_dense_size(size_);
    scales_.reset(detail::resolve_blocks(blocks_, size_, n), opt_.scaling);
    const auto nb = static_cast<std::ptrdiff_t>(scales_.blocks().size());
    const auto& factors = detail::saved_entry(state, "scale", nb, n);
    scales_.restore(factors, detail::saved_entry(state, "scale_set", nb, n));
  }
  omega_used_ = detail::saved_entry(state, "omega_used", 1, n)[0];
  columns_used_ = static_cast<int>(detail::saved_integer(state, "columns_used", 0, 1LL << 31, n));
  filtered_ = static_cast<int>(detail::saved_integer(state, "filtered_columns", 0, 1LL << 31, n));
  window_ = static_cast<int>(detail::saved_integer(state, "window", 0, 1LL << 31, n));
  chunk_windows_ =
      static_cast<int>(detail::saved_integer(state, "chunk_windows", 0, opt_.chunk - 1, n));
  restarts_ = static_cast<int>(detail::saved_integer(state, "restarts", 0, 1LL << 31, n));
  iteration_ = 0;
  const Eigen::Index m = std::max<Eigen::Index>(size_, 0);
  const bool dense = detail::saved_integer(state, "dense", 0, 1, n) == 1;
  if (dense && opt_.restart != ImvjRestart::none) {
    throw Error(n +
                " acceleration state: a dense Jacobian, but restart is not \"none\" (a "
                "checkpoint of a run with other restart options)");
  }
  const auto& j = detail::saved_entry(state, "jacobian", dense ? m * m : 0, n);
  dense_ = dense ? Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(j.data(), m, m))
                 : Eigen::MatrixXd();
  // The most columns a run with these options holds between windows (iqn_imvj.hpp, Memory).
  const long long max_rank = opt_.restart == ImvjRestart::none
                                 ? 0
                                 : static_cast<long long>(opt_.chunk) * opt_.max_columns +
                                       (opt_.restart == ImvjRestart::svd ? opt_.svd_max_rank : 0);
  const auto rank = static_cast<Eigen::Index>(detail::saved_integer(state, "rank", 0, max_rank, n));
  const auto& psi = detail::saved_entry(state, "psi", m * rank, n);
  const auto& phi = detail::saved_entry(state, "phi", m * rank, n);
  psi_ = Eigen::Map<const Eigen::MatrixXd>(psi.data(), m, rank);
  phi_ = Eigen::Map<const Eigen::MatrixXd>(phi.data(), m, rank);
  if (rank == 0) {
    psi_.resize(0, 0);
    phi_.resize(0, 0);
  }
}

}  // namespace partita::coupler
