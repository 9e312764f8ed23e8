#include "least_squares.hpp"

#include <cmath>
#include <limits>

namespace partita::coupler::detail {

namespace {
// Below this |R_ii| / |v_i| a column is dependent to rounding whatever the filter (iqn_ils.hpp).
constexpr double kRankGuard = 100.0 * std::numeric_limits<double>::epsilon();
}  // namespace

FilteredQr filtered_qr(const std::vector<const Eigen::VectorXd*>& columns, Eigen::Index rows,
                       QrFilter filter, double limit) {
  double frobenius = 0.0;
  for (const auto* v : columns) frobenius += v->squaredNorm();
  frobenius = std::sqrt(frobenius);

  const auto p_max = static_cast<Eigen::Index>(columns.size());
  FilteredQr f;
  f.q.resize(rows, p_max);
  f.r = Eigen::MatrixXd::Zero(p_max, p_max);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const Eigen::VectorXd& v = *columns[i];
    const auto p = f.rank();
    Eigen::VectorXd u = v;
    Eigen::VectorXd h = Eigen::VectorXd::Zero(p);
    if (p > 0) {
      for (int pass = 0; pass < 2; ++pass) {
        const Eigen::VectorXd g = f.q.leftCols(p).transpose() * u;
        u -= f.q.leftCols(p) * g;
        h += g;
      }
    }
    const double rho = u.norm();
    const double length = v.norm();
    bool drop = !(rho > kRankGuard * length);
    if (filter == QrFilter::qr1) drop = drop || rho < limit * frobenius;
    if (filter == QrFilter::qr2) drop = drop || rho < limit * length;
    if (drop) {
      f.dropped.push_back(i);
      continue;
    }
    f.q.col(p) = u / rho;
    f.r.col(p).head(p) = h;
    f.r(p, p) = rho;
    f.kept.push_back(i);
  }
  return f;
}

void BlockScales::reset(const std::vector<FieldBlock>& blocks, BlockScaling mode) {
  blocks_ = blocks;
  mode_ = mode;
  scale_.assign(blocks.size(), 1.0);
  set_.assign(blocks.size(), mode == BlockScaling::none);
}

void BlockScales::clear() {
  blocks_.clear();
  scale_.clear();
  set_.clear();
}

void BlockScales::update(const Eigen::VectorXd& r, const Eigen::VectorXd& x_out,
                         const std::function<void(const FieldBlock&, double)>& convert) {
  const Eigen::VectorXd& source = mode_ == BlockScaling::residual ? r : x_out;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    if (set_[b]) continue;
    const auto& blk = blocks_[b];
    const double norm = source.segment(blk.offset, blk.size).norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) continue;
    convert(blk, scale_[b] / norm);
    scale_[b] = norm;
    set_[b] = true;
  }
}

Eigen::VectorXd BlockScales::scaled(const Eigen::VectorXd& x) const {
  Eigen::VectorXd s = x;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    s.segment(blocks_[b].offset, blocks_[b].size) /= scale_[b];
  }
  return s;
}

Eigen::VectorXd BlockScales::unscaled(const Eigen::VectorXd& x) const {
  Eigen::VectorXd s = x;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    s.segment(blocks_[b].offset, blocks_[b].size) *= scale_[b];
  }
  return s;
}

std::vector<double> BlockScales::set_flags() const {
  std::vector<double> f;
  f.reserve(set_.size());
  for (bool b : set_) f.push_back(b ? 1.0 : 0.0);
  return f;
}

void BlockScales::restore(const std::vector<double>& factors,
                          const std::vector<double>& set_flags) {
  scale_ = factors;
  set_.clear();
  for (double b : set_flags) set_.push_back(b != 0.0);
}

}  // namespace partita::coupler::detail
