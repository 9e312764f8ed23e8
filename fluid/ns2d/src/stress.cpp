// Fluid stress at a point of the MAC field and the outline geometry of a point polygon
// (partita/ns2d/stress.hpp).
#include "partita/ns2d/stress.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "partita/common/error.hpp"

namespace partita::ns2d {

namespace {

// The bracketing interval [k, k+1] of x among n increasing sample coordinates c(0..n-1), and the
// weight of k+1 in [0, 1] (held at the ends).
struct Bracket {
  int k = 0;
  double t = 0.0;
};
template <class Coord>
Bracket bracket(double x, int n, Coord c) {
  if (n < 2 || x <= c(0)) return {0, 0.0};
  if (x >= c(n - 1)) return {std::max(0, n - 2), n < 2 ? 0.0 : 1.0};
  int lo = 0, hi = n - 1;  // c(lo) < x < c(hi)
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (c(mid) <= x ? lo : hi) = mid;
  }
  return {lo, (x - c(lo)) / (c(lo + 1) - c(lo))};
}

}  // namespace

double StressSampler::velocity_u(const Vec& u, double x, double y) const {
  const Grid& g = layout_.grid();
  const bool px = layout_.bc().periodic_x();
  // x-faces i = 0..nx (face nx is face 0 when periodic), rows at the cell centres.
  const Bracket bx = bracket(x, g.nx() + 1, [&](int i) { return g.xf(i); });
  const Bracket by = bracket(y, g.ny(), [&](int j) { return g.yc(j); });
  auto at = [&](int i, int j) { return u[layout_.u_index(px && i == g.nx() ? 0 : i, j)]; };
  const int j1 = std::min(by.k + 1, g.ny() - 1);
  return (1 - bx.t) * ((1 - by.t) * at(bx.k, by.k) + by.t * at(bx.k, j1)) +
         bx.t * ((1 - by.t) * at(bx.k + 1, by.k) + by.t * at(bx.k + 1, j1));
}

double StressSampler::velocity_v(const Vec& v, double x, double y) const {
  const Grid& g = layout_.grid();
  const bool py = layout_.bc().periodic_y();
  const Bracket bx = bracket(x, g.nx(), [&](int i) { return g.xc(i); });
  const Bracket by = bracket(y, g.ny() + 1, [&](int j) { return g.yf(j); });
  auto at = [&](int i, int j) { return v[layout_.v_index(i, py && j == g.ny() ? 0 : j)]; };
  const int i1 = std::min(bx.k + 1, g.nx() - 1);
  return (1 - bx.t) * ((1 - by.t) * at(bx.k, by.k) + by.t * at(bx.k, by.k + 1)) +
         bx.t * ((1 - by.t) * at(i1, by.k) + by.t * at(i1, by.k + 1));
}

double StressSampler::pressure(const Vec& p, double x, double y) const {
  const Grid& g = layout_.grid();
  const Bracket bx = bracket(x, g.nx(), [&](int i) { return g.xc(i); });
  const Bracket by = bracket(y, g.ny(), [&](int j) { return g.yc(j); });
  const int i1 = std::min(bx.k + 1, g.nx() - 1), j1 = std::min(by.k + 1, g.ny() - 1);
  auto at = [&](int i, int j) { return p[layout_.p_index(i, j)]; };
  return (1 - bx.t) * ((1 - by.t) * at(bx.k, by.k) + by.t * at(bx.k, j1)) +
         bx.t * ((1 - by.t) * at(i1, by.k) + by.t * at(i1, j1));
}

std::array<double, 3> StressSampler::stress(const Vec& u, const Vec& v, const Vec& p, double rho,
                                            double nu, double x, double y) const {
  const Grid& g = layout_.grid();
  // The local cell widths at (x, y): the central differences span one cell either way.
  const Bracket cx = bracket(x, g.nx() + 1, [&](int i) { return g.xf(i); });
  const Bracket cy = bracket(y, g.ny() + 1, [&](int j) { return g.yf(j); });
  const double hx = g.hx(std::min(cx.k, g.nx() - 1)), hy = g.hy(std::min(cy.k, g.ny() - 1));
  const double dudx = (velocity_u(u, x + hx, y) - velocity_u(u, x - hx, y)) / (2 * hx);
  const double dudy = (velocity_u(u, x, y + hy) - velocity_u(u, x, y - hy)) / (2 * hy);
  const double dvdx = (velocity_v(v, x + hx, y) - velocity_v(v, x - hx, y)) / (2 * hx);
  const double dvdy = (velocity_v(v, x, y + hy) - velocity_v(v, x, y - hy)) / (2 * hy);
  const double P = rho * pressure(p, x, y), mu = rho * nu;
  return {-P + 2 * mu * dudx, mu * (dudy + dvdx), -P + 2 * mu * dvdy};
}

namespace {

double signed_area2(const std::vector<double>& xy) {  // twice the signed area
  const std::size_t n = xy.size() / 2;
  double a = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t l = (k + 1) % n;
    a += xy[2 * k] * xy[2 * l + 1] - xy[2 * l] * xy[2 * k + 1];
  }
  return a;
}

void check_outline(const std::vector<double>& xy) {
  if (xy.size() % 2 != 0 || xy.size() < 6)
    throw Error("outline geometry: needs at least 3 points (x, y pairs); got " +
                std::to_string(xy.size()) + " numbers");
  if (!(std::abs(signed_area2(xy)) > 0.0))
    throw Error("outline geometry: the " + std::to_string(xy.size() / 2) +
                " points enclose no area, so no outward side is defined");
}

}  // namespace

std::vector<double> outline_normals(const std::vector<double>& xy) {
  check_outline(xy);
  const std::size_t n = xy.size() / 2;
  const double side = signed_area2(xy) > 0.0 ? 1.0 : -1.0;  // counter-clockwise: right of t
  std::vector<double> nrm(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = (k + n - 1) % n, b = (k + 1) % n;
    const double tx = xy[2 * b] - xy[2 * a], ty = xy[2 * b + 1] - xy[2 * a + 1];
    const double len = std::hypot(tx, ty);
    if (!(len > 0.0))
      throw Error("outline geometry: the neighbours of point " + std::to_string(k) +
                  " coincide, so its normal is undefined");
    nrm[2 * k] = side * ty / len;
    nrm[2 * k + 1] = -side * tx / len;
  }
  return nrm;
}

std::vector<double> outline_weights(const std::vector<double>& xy) {
  check_outline(xy);
  const std::size_t n = xy.size() / 2;
  std::vector<double> chord(n), w(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t l = (k + 1) % n;
    chord[k] = std::hypot(xy[2 * l] - xy[2 * k], xy[2 * l + 1] - xy[2 * k + 1]);
  }
  for (std::size_t k = 0; k < n; ++k) w[k] = 0.5 * (chord[(k + n - 1) % n] + chord[k]);
  return w;
}

}  // namespace partita::ns2d
