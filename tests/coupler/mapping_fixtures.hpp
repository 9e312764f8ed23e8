#pragma once
// Point sets for the mapping tests: curves and scattered points in 2D, a curved triangulated
// surface in 3D, the outline of Turek-Hron's flag, and points placed on the cells of another
// set (where projection is exact for linear fields).
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include "coupler/mapping/mapping.hpp"

namespace partita::coupler::mapping::test {

using Field = std::function<std::vector<double>(const double* x)>;

// n points on the circle of radius r about (cx, cy), starting at angle `phase`; closed polyline.
inline PointCloud circle(int n, double r, double phase, bool segments = true, double cx = 0.3,
                         double cy = 0.2) {
  PointCloud c;
  c.dim = 2;
  for (int i = 0; i < n; ++i) {
    const double t = phase + 2.0 * std::numbers::pi * i / n;
    c.coords.push_back(cx + r * std::cos(t));
    c.coords.push_back(cy + r * std::sin(t));
  }
  if (segments) {
    c.cell_vertices = 2;
    for (int i = 0; i < n; ++i) {
      c.cells.push_back(static_cast<std::uint32_t>(i));
      c.cells.push_back(static_cast<std::uint32_t>((i + 1) % n));
    }
  }
  return c;
}

// The outline of Turek-Hron's flag, 0.35 x 0.02 m, x in [0.25, 0.6], y in [0.19, 0.21]
// (Turek & Hron 2006), each side divided into equal parts no longer than h; closed polyline.
inline PointCloud flag_outline(double h, bool segments = true) {
  const std::array<std::array<double, 2>, 5> corner = {
      {{0.25, 0.19}, {0.6, 0.19}, {0.6, 0.21}, {0.25, 0.21}, {0.25, 0.19}}};
  PointCloud c;
  c.dim = 2;
  for (int s = 0; s < 4; ++s) {
    const double len = std::hypot(corner[s + 1][0] - corner[s][0], corner[s + 1][1] - corner[s][1]);
    const int parts = static_cast<int>(std::ceil(len / h - 1e-9));
    for (int k = 0; k < parts; ++k) {
      const double t = static_cast<double>(k) / parts;
      c.coords.push_back(corner[s][0] + t * (corner[s + 1][0] - corner[s][0]));
      c.coords.push_back(corner[s][1] + t * (corner[s + 1][1] - corner[s][1]));
    }
  }
  const auto n = static_cast<std::uint32_t>(c.points());
  if (segments) {
    c.cell_vertices = 2;
    for (std::uint32_t i = 0; i < n; ++i) {
      c.cells.push_back(i);
      c.cells.push_back((i + 1) % n);
    }
  }
  return c;
}

inline PointCloud scattered2d(int n, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud c;
  c.dim = 2;
  for (int i = 0; i < 2 * n; ++i) c.coords.push_back(u(g));
  return c;
}

// Surface z = 0.2 sin(2x) cos(3y) over [0,1]^2, an (n+1)^2 grid cut into 2 n^2 triangles.
inline PointCloud surface3d(int n) {
  PointCloud c;
  c.dim = 3;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = static_cast<double>(i) / n, y = static_cast<double>(j) / n;
      c.coords.insert(c.coords.end(), {x, y, 0.2 * std::sin(2 * x) * std::cos(3 * y)});
    }
  c.cell_vertices = 3;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (n + 1) + i), b = a + 1,
                 d = a + static_cast<std::uint32_t>(n + 1), e = d + 1;
      c.cells.insert(c.cells.end(), {a, b, e, a, e, d});
    }
  return c;
}

// n points at random barycentric positions in random cells of `mesh` (no cells of their own).
inline PointCloud points_on_cells(const PointCloud& mesh, int n, unsigned seed) {
  std::mt19937 g(seed);
  const auto nv = static_cast<std::size_t>(mesh.cell_vertices);
  std::uniform_int_distribution<std::size_t> pick(0, mesh.cells.size() / nv - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud c;
  c.dim = mesh.dim;
  for (int k = 0; k < n; ++k) {
    const std::size_t e = pick(g);
    double w[3] = {u(g), u(g), 0.0};
    if (nv == 2) {
      w[1] = 1.0 - w[0];
    } else {
      if (w[0] + w[1] > 1.0) w[0] = 1.0 - w[0], w[1] = 1.0 - w[1];
      w[2] = 1.0 - w[0] - w[1];
    }
    for (int d = 0; d < mesh.dim; ++d) {
      double x = 0.0;
      for (std::size_t v = 0; v < nv; ++v)
        x += w[v] * mesh.coords[static_cast<std::size_t>(mesh.dim) * mesh.cells[e * nv + v] +
                                static_cast<std::size_t>(d)];
      c.coords.push_back(x);
    }
  }
  return c;
}

// f at every point, point-major.
inline std::vector<double> sample(const PointCloud& c, const Field& f) {
  std::vector<double> v;
  for (std::size_t i = 0; i < c.points(); ++i) {
    const auto fi = f(&c.coords[i * static_cast<std::size_t>(c.dim)]);
    v.insert(v.end(), fi.begin(), fi.end());
  }
  return v;
}

inline double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

inline double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

inline std::vector<double> map(const PointCloud& from, const PointCloud& to, const Options& o,
                               const std::vector<double>& in, int components) {
  const Mapping m(from, to, o);
  std::vector<double> out;
  m.apply(in, components, out);
  return out;
}

inline Options options(Method method, Constraint constraint = Constraint::consistent,
                       RbfSolver solver = RbfSolver::automatic) {
  Options o;
  o.method = method;
  o.constraint = constraint;
  o.solver = solver;
  return o;
}

}  // namespace partita::coupler::mapping::test
