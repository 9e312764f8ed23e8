#include "iqn_ils.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "partita/common/error.hpp"
#include "support.hpp"

namespace partita::coupler {

namespace {
// Where a candidate column lives, so a filtered one can be deleted from storage.
struct Origin {
  int window;  // -1: the current window (index = its older iterate), else index into history_
  std::size_t index;
};
}  // namespace

IqnIls::IqnIls(const IqnIlsOptions& options) : opt_(options) {
  assert(opt_.initial_relaxation > 0.0 && opt_.initial_relaxation <= 1.0);
  assert(opt_.max_columns >= 1 && opt_.reused_windows >= 0 && opt_.filter_limit > 0.0);
}

void IqnIls::initialize(const std::vector<FieldBlock>& blocks) {
  Acceleration::initialize(blocks);
  size_ = -1;
  current_.clear();
  history_.clear();
  scales_.clear();
}

void IqnIls::start_window() {
  ++window_;
  iteration_ = 0;
  // Iterates of a window that was never ended (abandoned, repeated) must not mix with this one.
  current_.clear();
}

void IqnIls::update_scaling(const Eigen::VectorXd& r, const Eigen::VectorXd& x_out) {
  // Stored vectors were divided by the old factor: convert them to the new variables.
  scales_.update(r, x_out, [this](const FieldBlock& blk, double ratio) {
    for (auto& it : current_) {
      it.r.segment(blk.offset, blk.size) *= ratio;
      it.x_out.segment(blk.offset, blk.size) *= ratio;
    }
    for (auto& win : history_) {
      for (auto& col : win) {
        col.v.segment(blk.offset, blk.size) *= ratio;
        col.w.segment(blk.offset, blk.size) *= ratio;
      }
    }
  });
}

void IqnIls::limit_columns() {
  auto count = [this] {
    std::size_t n = current_.empty() ? 0 : current_.size() - 1;
    for (const auto& win : history_) n += win.size();
    return n;
  };
  const auto cap = static_cast<std::size_t>(opt_.max_columns);
  while (count() > cap) {
    if (!history_.empty()) {
      history_.back().pop_back();  // oldest column of the oldest window
      if (history_.back().empty()) history_.pop_back();
    } else {
      current_.erase(current_.begin());  // the oldest iterate of this window
    }
  }
}

Eigen::VectorXd IqnIls::relax(const Eigen::VectorXd& x_in, const Eigen::VectorXd& r) {
  columns_used_ = 0;
  omega_used_ = opt_.initial_relaxation;
  return x_in + opt_.initial_relaxation * r;
}

Eigen::VectorXd IqnIls::accelerate(const Eigen::VectorXd& x_in, const Eigen::VectorXd& x_out) {
  detail::require_size(x_in, x_out, size_, name());
  if (size_ < 0) {
    size_ = x_in.size();
    scales_.reset(detail::resolve_blocks(blocks_, size_, name()), opt_.scaling);
  }
  detail::require_finite(x_in, x_out, scales_.blocks(), name(), window_, iteration_);
  ++iteration_;
  const Eigen::VectorXd r = x_out - x_in;
  update_scaling(r, x_out);
  current_.push_back({scales_.scaled(r), scales_.scaled(x_out)});
  limit_columns();

  // Candidate columns, newest first: this window's differences to its latest iterate, then the
  // stored blocks of earlier windows.
  const Iterate& latest = current_.back();
  std::vector<const Eigen::VectorXd*> cand_v;
  std::vector<Column> fresh;
  std::vector<Origin> origin;
  fresh.reserve(current_.size());
  for (std::size_t i = current_.size() - 1; i-- > 0;) {
    fresh.push_back({latest.r - current_[i].r, latest.x_out - current_[i].x_out});
    origin.push_back({-1, i});
  }
  for (const auto& col : fresh) cand_v.push_back(&col.v);
  std::vector<const Eigen::VectorXd*> cand_w;
  for (const auto& col : fresh) cand_w.push_back(&col.w);
  for (std::size_t h = 0; h < history_.size(); ++h) {
    for (std::size_t j = 0; j < history_[h].size(); ++j) {
      cand_v.push_back(&history_[h][j].v);
      cand_w.push_back(&history_[h][j].w);
      origin.push_back({static_cast<int>(h), j});
    }
  }
  if (cand_v.empty()) return relax(x_in, r);

  const detail::FilteredQr qr = detail::filtered_qr(cand_v, size_, opt_.filter, opt_.filter_limit);
  const Eigen::MatrixXd& q = qr.q;
  const Eigen::MatrixXd& rr = qr.r;
  const std::vector<std::size_t>& kept = qr.kept;
  const std::vector<std::size_t>& dropped = qr.dropped;
  const auto m = size_;

  // Least squares V c = -r in scaled variables: c = -R^{-1} Q^T r.
  Eigen::VectorXd step;
  const auto p = static_cast<Eigen::Index>(kept.size());
  if (p > 0) {
    const Eigen::VectorXd rhs = -(q.leftCols(p).transpose() * latest.r);
    const Eigen::VectorXd c = rr.topLeftCorner(p, p).triangularView<Eigen::Upper>().solve(rhs);
    Eigen::VectorXd wc = Eigen::VectorXd::Zero(m);
    for (Eigen::Index j = 0; j < p; ++j) wc += c[j] * *cand_w[kept[static_cast<std::size_t>(j)]];
    step = scales_.unscaled(wc);
  }

  // Delete filtered columns from storage, from the back so indices stay valid.
  filtered_ += static_cast<int>(dropped.size());
  std::vector<std::size_t> drop_current;
  std::vector<std::vector<std::size_t>> drop_history(history_.size());
  for (std::size_t i : dropped) {
    if (origin[i].window < 0) {
      drop_current.push_back(origin[i].index);
    } else {
      drop_history[static_cast<std::size_t>(origin[i].window)].push_back(origin[i].index);
    }
  }
  std::sort(drop_current.rbegin(), drop_current.rend());
  for (std::size_t i : drop_current) {
    current_.erase(current_.begin() + static_cast<std::ptrdiff_t>(i));
  }
  for (std::size_t h = history_.size(); h-- > 0;) {
    auto& idx = drop_history[h];
    std::sort(idx.rbegin(), idx.rend());
    for (std::size_t j : idx) {
      history_[h].erase(history_[h].begin() + static_cast<std::ptrdiff_t>(j));
    }
    if (history_[h].empty()) history_.erase(history_.begin() + static_cast<std::ptrdiff_t>(h));
  }

  if (p == 0) return relax(x_in, r);
  columns_used_ = static_cast<int>(p);
  omega_used_ = std::numeric_limits<double>::quiet_NaN();
  return x_out + step;
}

void IqnIls::end_window() {
  if (opt_.reused_windows > 0 && current_.size() >= 2) {
    const Iterate& latest = current_.back();
    std::vector<Column> block;
    for (std::size_t i = current_.size() - 1; i-- > 0;) {
      block.push_back({latest.r - current_[i].r, latest.x_out - current_[i].x_out});
    }
    history_.push_front(std::move(block));
    while (history_.size() > static_cast<std::size_t>(opt_.reused_windows)) history_.pop_back();
  }
  current_.clear();
}

SavedState IqnIls::save() const {
  SavedState s;
  s["size"] = {static_cast<double>(size_)};
  s["scale"] = scales_.factors();
  s["scale_set"] = scales_.set_flags();
  s["omega_used"] = {omega_used_};
  s["columns_used"] = {static_cast<double>(columns_used_)};
  s["filtered_columns"] = {static_cast<double>(filtered_)};
  s["window"] = {static_cast<double>(window_)};
  s["reused_windows"] = {static_cast<double>(history_.size())};
  for (std::size_t h = 0; h < history_.size(); ++h) {
    const std::string key = "history." + std::to_string(h);
    auto& v = s[key + ".v"];
    auto& w = s[key + ".w"];
    for (const auto& col : history_[h]) {
      v.insert(v.end(), col.v.data(), col.v.data() + col.v.size());
      w.insert(w.end(), col.w.data(), col.w.data() + col.w.size());
    }
    s[key + ".columns"] = {static_cast<double>(history_[h].size())};
  }
  return s;
}

void IqnIls::load(const SavedState& state) {
  const std::string n = name();
  const auto size = detail::saved_integer(state, "size", -1, 1LL << 40, n);
  size_ = static_cast<Eigen::Index>(size);
  scales_.clear();
  current_.clear();
  history_.clear();
  if (size_ >= 0) {
    scales_.reset(detail::resolve_blocks(blocks_, size_, n), opt_.scaling);
    const auto nb = static_cast<std::ptrdiff_t>(scales_.blocks().size());
    const auto& factors = detail::saved_entry(state, "scale", nb, n);
    scales_.restore(factors, detail::saved_entry(state, "scale_set", nb, n));
  }
  omega_used_ = detail::saved_entry(state, "omega_used", 1, n)[0];
  columns_used_ = static_cast<int>(detail::saved_integer(state, "columns_used", 0, 1LL << 31, n));
  filtered_ = static_cast<int>(detail::saved_integer(state, "filtered_columns", 0, 1LL << 31, n));
  window_ = static_cast<int>(detail::saved_integer(state, "window", 0, 1LL << 31, n));
  iteration_ = 0;
  const auto windows = detail::saved_integer(state, "reused_windows", 0, opt_.reused_windows, n);
  if (windows > 0 && size_ < 0) {
    throw Error(n + " acceleration state: " + std::to_string(windows) +
                " reused windows but no vector size (a damaged checkpoint)");
  }
  for (long long h = 0; h < windows; ++h) {
    const std::string key = "history." + std::to_string(h);
    const auto k = detail::saved_integer(state, key + ".columns", 1, opt_.max_columns, n);
    const auto len = static_cast<std::ptrdiff_t>(k * size_);
    const auto& v = detail::saved_entry(state, key + ".v", len, n);
    const auto& w = detail::saved_entry(state, key + ".w", len, n);
    std::vector<Column> block;
    for (long long j = 0; j < k; ++j) {
      const auto at = static_cast<std::size_t>(j * size_);
      block.push_back({Eigen::Map<const Eigen::VectorXd>(v.data() + at, size_),
                       Eigen::Map<const Eigen::VectorXd>(w.data() + at, size_)});
    }
    history_.push_back(std::move(block));
  }
}

}  // namespace partita::coupler
