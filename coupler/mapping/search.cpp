#include "search.hpp"

#include <algorithm>
#include <limits>

namespace partita::coupler::mapping::detail {

KdTree::KdTree(const double* coords, std::size_t n, int dim)
    : x_(coords), dim_(dim), index_(n), axis_(n, 0) {
  for (std::size_t i = 0; i < n; ++i) index_[i] = static_cast<std::uint32_t>(i);
  build(0, n);
}

double KdTree::d2(const double* p, std::uint32_t i) const {
  const double* q = x_ + static_cast<std::size_t>(dim_) * i;
  double s = 0.0;
  for (int k = 0; k < dim_; ++k) s += (p[k] - q[k]) * (p[k] - q[k]);
  return s;
}

void KdTree::build(std::size_t lo, std::size_t hi) {
  if (hi - lo <= 1) return;
  double lower[3], upper[3];
  for (int k = 0; k < dim_; ++k) {
    lower[k] = std::numeric_limits<double>::infinity();
    upper[k] = -lower[k];
  }
  for (std::size_t i = lo; i < hi; ++i) {
    const double* q = x_ + static_cast<std::size_t>(dim_) * index_[i];
    for (int k = 0; k < dim_; ++k) {
      lower[k] = std::min(lower[k], q[k]);
      upper[k] = std::max(upper[k], q[k]);
    }
  }
  int axis = 0;
  for (int k = 1; k < dim_; ++k)
    if (upper[k] - lower[k] > upper[axis] - lower[axis]) axis = k;
  const std::size_t mid = lo + (hi - lo) / 2;
  const auto* x = x_;
  const int dim = dim_;
  std::nth_element(index_.begin() + static_cast<std::ptrdiff_t>(lo),
                   index_.begin() + static_cast<std::ptrdiff_t>(mid),
                   index_.begin() + static_cast<std::ptrdiff_t>(hi),
                   [x, dim, axis](std::uint32_t a, std::uint32_t b) {
                     return x[static_cast<std::size_t>(dim) * a + axis] <
                            x[static_cast<std::size_t>(dim) * b + axis];
                   });
  axis_[mid] = static_cast<std::uint8_t>(axis);
  build(lo, mid);
  build(mid + 1, hi);
}

std::uint32_t KdTree::nearest(const double* p, double* squared_distance, std::uint32_t skip) const {
  std::uint32_t best = kNone;
  double best_d2 = std::numeric_limits<double>::infinity();
  nearest(p, skip, 0, index_.size(), best, best_d2);
  if (squared_distance) *squared_distance = best_d2;
  return best;
}

void KdTree::nearest(const double* p, std::uint32_t skip, std::size_t lo, std::size_t hi,
                     std::uint32_t& best, double& best_d2) const {
  if (lo >= hi) return;
  const std::size_t mid = lo + (hi - lo) / 2;
  const std::uint32_t i = index_[mid];
  const double d = d2(p, i);
  if (i != skip && (d < best_d2 || (d == best_d2 && i < best))) {
    best_d2 = d;
    best = i;
  }
  if (hi - lo == 1) return;
  const int axis = axis_[mid];
  const double diff = p[axis] - x_[static_cast<std::size_t>(dim_) * i + axis];
  if (diff < 0) {
    nearest(p, skip, lo, mid, best, best_d2);
    if (diff * diff <= best_d2) nearest(p, skip, mid + 1, hi, best, best_d2);
  } else {
    nearest(p, skip, mid + 1, hi, best, best_d2);
    if (diff * diff <= best_d2) nearest(p, skip, lo, mid, best, best_d2);
  }
}

void KdTree::within(const double* p, double r, std::vector<std::uint32_t>& out) const {
  within(p, r * r, 0, index_.size(), out);
}

void KdTree::within(const double* p, double r2, std::size_t lo, std::size_t hi,
                    std::vector<std::uint32_t>& out) const {
  if (lo >= hi) return;
  const std::size_t mid = lo + (hi - lo) / 2;
  const std::uint32_t i = index_[mid];
  if (d2(p, i) <= r2) out.push_back(i);
  if (hi - lo == 1) return;
  const int axis = axis_[mid];
  const double diff = p[axis] - x_[static_cast<std::size_t>(dim_) * i + axis];
  if (diff <= 0 || diff * diff <= r2) within(p, r2, lo, mid, out);
  if (diff >= 0 || diff * diff <= r2) within(p, r2, mid + 1, hi, out);
}

void closest_on_segment(const double* p, const double* a, const double* b, int dim, double w[2]) {
  double ab2 = 0.0, apab = 0.0;
  for (int k = 0; k < dim; ++k) {
    ab2 += (b[k] - a[k]) * (b[k] - a[k]);
    apab += (p[k] - a[k]) * (b[k] - a[k]);
  }
  // ab2 > 0: zero-length cells are refused when the mapping is built.
  const double t = std::clamp(apab / ab2, 0.0, 1.0);
  w[0] = 1.0 - t;
  w[1] = t;
}

namespace {
double dot3(const double* u, const double* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; }
}  // namespace

void closest_on_triangle(const double* p, const double* a, const double* b, const double* c,
                         double w[3]) {
  double ab[3], ac[3], ap[3], bp[3], cp[3];
  for (int k = 0; k < 3; ++k) {
    ab[k] = b[k] - a[k];
    ac[k] = c[k] - a[k];
    ap[k] = p[k] - a[k];
    bp[k] = p[k] - b[k];
    cp[k] = p[k] - c[k];
  }
  auto set = [w](double wa, double wb, double wc) {
    w[0] = wa;
    w[1] = wb;
    w[2] = wc;
  };
  const double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
  if (d1 <= 0 && d2 <= 0) return set(1, 0, 0);  // vertex region a
  const double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
  if (d3 >= 0 && d4 <= d3) return set(0, 1, 0);  // vertex region b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {  // edge ab
    const double v = d1 / (d1 - d3);
    return set(1 - v, v, 0);
  }
  const double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
  if (d6 >= 0 && d5 <= d6) return set(0, 0, 1);  // vertex region c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {  // edge ac
    const double v = d2 / (d2 - d6);
    return set(1 - v, 0, v);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {  // edge bc
    const double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return set(0, 1 - v, v);
  }
  const double denom = 1.0 / (va + vb + vc);  // interior: > 0 for a non-degenerate triangle
  const double v = vb * denom, u = vc * denom;
  set(1 - v - u, v, u);
}

}  // namespace partita::coupler::mapping::detail
