// Gauss rules on the reference elements.
//  - lines, quads and hexahedra: Gauss-Legendre, n = floor(degree/2) + 1 points per direction;
//  - triangles: centroid (degree 1), 3 points at (1/6, 1/6) etc. (degree 2), Dunavant's 6-point
//    rule (degree 4; D. A. Dunavant, IJNME 21 (1985) 1129, doi:10.1002/nme.1620210612);
//  - tetrahedra: centroid (degree 1), the 4-point rule with a = (5 + 3 sqrt 5)/20 (degree 2);
//  - anything higher on simplices: collapsed-cube (Duffy) product Gauss rules, all weights > 0.
#include <cmath>
#include <map>
#include <mutex>
#include <utility>

#include "partita/common/error.hpp"
#include "partita/mesh/element.hpp"

namespace partita::mesh {

namespace {

// n-point Gauss-Legendre on [-1,1]: Newton iteration on P_n from Chebyshev guesses.
std::vector<std::pair<double, double>> gauss_legendre(int n) {
  std::vector<std::pair<double, double>> out(n);
  const double pi = std::acos(-1.0);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(pi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    out[i] = {x, 2.0 / ((1.0 - x * x) * dp * dp)};
  }
  return out;
}

std::vector<QuadraturePoint> line_rule(int degree) {
  std::vector<QuadraturePoint> q;
  for (auto [x, w] : gauss_legendre(degree / 2 + 1)) q.push_back({{x, 0, 0}, w});
  return q;
}

std::vector<QuadraturePoint> hex_rule(int degree) {
  std::vector<QuadraturePoint> q;
  const auto g = gauss_legendre(degree / 2 + 1);
  for (auto [z, wz] : g)
    for (auto [y, wy] : g)
      for (auto [x, wx] : g) q.push_back({{x, y, z}, wx * wy * wz});
  return q;
}

std::vector<QuadraturePoint> quad_rule(int degree) {
  std::vector<QuadraturePoint> q;
  const auto g = gauss_legendre(degree / 2 + 1);
  for (auto [y, wy] : g)
    for (auto [x, wx] : g) q.push_back({{x, y, 0}, wx * wy});
  return q;
}

// Gauss-Legendre mapped to [0,1].
std::vector<std::pair<double, double>> unit_gauss(int n) {
  auto g = gauss_legendre(n);
  for (auto& [x, w] : g) x = 0.5 * (x + 1.0), w *= 0.5;
  return g;
}

std::vector<QuadraturePoint> triangle_rule(int degree) {
  if (degree <= 1) return {{{1.0 / 3, 1.0 / 3, 0}, 0.5}};
  if (degree == 2) {
    const double a = 1.0 / 6, b = 2.0 / 3, w = 1.0 / 6;
    return {{{a, a, 0}, w}, {{b, a, 0}, w}, {{a, b, 0}, w}};
  }
  if (degree <= 4) {
    const double a = 0.445948490915965, wa = 0.5 * 0.223381589678011;
    const double b = 0.091576213509771, wb = 0.5 * 0.109951743655322;
    return {{{a, a, 0}, wa}, {{1 - 2 * a, a, 0}, wa}, {{a, 1 - 2 * a, 0}, wa},
            {{b, b, 0}, wb}, {{1 - 2 * b, b, 0}, wb}, {{b, 1 - 2 * b, 0}, wb}};
  }
  // Duffy: r = u, s = v (1-u), dr ds = (1-u) du dv; the Jacobian adds one degree in u.
  std::vector<QuadraturePoint> q;
  const auto g = unit_gauss((degree + 1) / 2 + 1);
  for (auto [u, wu] : g)
    for (auto [v, wv] : g) q.push_back({{u, v * (1 - u), 0}, wu * wv * (1 - u)});
  return q;
}

std::vector<QuadraturePoint> tet_rule(int degree) {
  if (degree <= 1) return {{{0.25, 0.25, 0.25}, 1.0 / 6}};
  if (degree == 2) {
    const double a = (5.0 + 3.0 * std::sqrt(5.0)) / 20.0, b = (5.0 - std::sqrt(5.0)) / 20.0;
    const double w = 1.0 / 24;
    return {{{b, b, b}, w}, {{a, b, b}, w}, {{b, a, b}, w}, {{b, b, a}, w}};
  }
  // Duffy: r = u, s = v (1-u), t = w (1-u)(1-v), Jacobian (1-u)^2 (1-v).
  std::vector<QuadraturePoint> q;
  const auto g = unit_gauss((degree + 2) / 2 + 1);
  for (auto [u, wu] : g)
    for (auto [v, wv] : g)
      for (auto [w, ww] : g)
        q.push_back(
            {{u, v * (1 - u), w * (1 - u) * (1 - v)}, wu * wv * ww * (1 - u) * (1 - u) * (1 - v)});
  return q;
}

}  // namespace

const std::vector<QuadraturePoint>& quadrature(ElementType type, int degree) {
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::vector<QuadraturePoint>> cache;
  int family = 0;
  switch (type) {
    case ElementType::point1:
      family = 0;
      break;
    case ElementType::line2:
    case ElementType::line3:
      family = 1;
      break;
    case ElementType::tri3:
    case ElementType::tri6:
      family = 2;
      break;
    case ElementType::quad4:
    case ElementType::quad8:
    case ElementType::quad9:
      family = 3;
      break;
    case ElementType::tet4:
    case ElementType::tet10:
      family = 4;
      break;
    case ElementType::hex8:
    case ElementType::hex20:
    case ElementType::hex27:
      family = 5;
      break;
  }
  const std::lock_guard<std::mutex> lock(mutex);
  auto key = std::make_pair(family, degree);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  std::vector<QuadraturePoint> q;
  switch (family) {
    case 0:
      q = {{{0, 0, 0}, 1.0}};
      break;
    case 1:
      q = line_rule(degree);
      break;
    case 2:
      q = triangle_rule(degree);
      break;
    case 3:
      q = quad_rule(degree);
      break;
    case 4:
      q = tet_rule(degree);
      break;
    default:
      q = hex_rule(degree);
      break;
  }
  return cache.emplace(key, std::move(q)).first->second;
}

}  // namespace partita::mesh
