#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/element.hpp"

namespace partita::fem {

Probe locate_probe(const Mesh& mesh, const std::string& name,
                   const std::array<double, 3>& position) {
  double best = std::numeric_limits<double>::infinity();
  std::size_t node = 0;
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) {
      const double dx = mesh.nodes[i][k] - position[k];
      d2 += dx * dx;
      lo[k] = std::min(lo[k], mesh.nodes[i][k]);
      hi[k] = std::max(hi[k], mesh.nodes[i][k]);
    }
    if (d2 < best) {
      best = d2;
      node = i;
    }
  }
  double extent = 0.0;
  for (int k = 0; k < 3; ++k) extent = std::max(extent, hi[k] - lo[k]);
  if (mesh.nodes.empty() || std::sqrt(best) > 1e-8 * extent) {
    std::ostringstream msg;
    msg << "output point `" << name << "` at (" << position[0] << ", " << position[1] << ", "
        << position[2] << ") is not a mesh node (nearest node at distance " << std::sqrt(best)
        << " m); add a geometry Point there in the .geo so the mesh has a node at it";
    throw Error(msg.str());
  }
  return {name, node, position, {node}, {1.0}};
}

namespace {

// Reference coordinates xi of X inside an element (Newton on X(xi) = sum N_a(xi) X_a); false
// when Newton does not converge or xi lies outside the reference element (tolerance 1e-9).
bool inverse_map(ElementType type, const std::vector<std::array<double, 3>>& Xe,
                 const std::array<double, 3>& X, int d, std::vector<double>& N) {
  const int n = static_cast<int>(Xe.size());
  const bool simplex = type == ElementType::tri3 || type == ElementType::tri6 ||
                       type == ElementType::tet4 || type == ElementType::tet10;
  std::array<double, 3> xi{};
  if (simplex) xi = {1.0 / (d + 1), 1.0 / (d + 1), d == 3 ? 0.25 : 0.0};
  N.assign(static_cast<std::size_t>(n), 0.0);
  std::vector<double> dN(static_cast<std::size_t>(n * d));
  bool converged = false;
  for (int it = 0; it < 30 && !converged; ++it) {
    shape_functions(type, xi, N.data(), dN.data());
    Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    J.topLeftCorner(d, d).setZero();
    for (int a = 0; a < n; ++a)
      for (int i = 0; i < d; ++i) {
        r(i) += N[static_cast<std::size_t>(a)] * Xe[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)];
        for (int k = 0; k < d; ++k)
          J(i, k) += Xe[static_cast<std::size_t>(a)][static_cast<std::size_t>(i)] *
                     dN[static_cast<std::size_t>(a * d + k)];
      }
    for (int i = 0; i < d; ++i) r(i) -= X[static_cast<std::size_t>(i)];
    const Eigen::Vector3d dxi = J.fullPivLu().solve(-r);
    if (!dxi.allFinite()) return false;
    double step = 0.0;  // |dxi| (J is the identity outside the d x d block: dxi is 0 there)
    for (int k = 0; k < d; ++k) {
      xi[static_cast<std::size_t>(k)] += dxi(k);
      step += dxi(k) * dxi(k);
    }
    converged = step < 1e-26;
  }
  if (!converged) return false;
  const double tol = 1e-9;
  if (simplex) {
    double sum = 0.0;
    for (int k = 0; k < d; ++k) {
      if (xi[static_cast<std::size_t>(k)] < -tol) return false;
      sum += xi[static_cast<std::size_t>(k)];
    }
    if (sum > 1.0 + tol) return false;
  } else {
    for (int k = 0; k < d; ++k)
      if (std::abs(xi[static_cast<std::size_t>(k)]) > 1.0 + tol) return false;
  }
  shape_functions(type, xi, N.data(), dN.data());
  return true;
}

}  // namespace

Probe locate_point(const Mesh& mesh, const std::string& name,
                   const std::array<double, 3>& position) {
  try {
    return locate_probe(mesh, name, position);
  } catch (const Error& not_a_node) {
    const int d = mesh.dim;
    std::vector<std::array<double, 3>> Xe;
    std::vector<double> N;
    for (const auto& [group_name, g] : mesh.groups) {
      if (g.dim != d) continue;
      for (const auto& blk : g.blocks) {
        const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
        for (std::size_t e = 0; e < blk.ids.size(); ++e) {
          Xe.clear();
          bool outside = false;
          for (int k = 0; k < d && !outside; ++k) {
            double lo = 1e300, hi = -1e300;
            for (std::size_t a = 0; a < npe; ++a) {
              const double x = mesh.nodes[blk.connectivity[e * npe + a]][static_cast<std::size_t>(k)];
              lo = std::min(lo, x);
              hi = std::max(hi, x);
            }
            const double margin = 1e-9 * (hi - lo);
            outside = position[static_cast<std::size_t>(k)] < lo - margin ||
                      position[static_cast<std::size_t>(k)] > hi + margin;
          }
          if (outside) continue;
          for (std::size_t a = 0; a < npe; ++a) Xe.push_back(mesh.nodes[blk.connectivity[e * npe + a]]);
          if (!inverse_map(blk.type, Xe, position, d, N)) continue;
          Probe p{name, 0, position, {}, {}};
          double best = -1.0;
          for (std::size_t a = 0; a < npe; ++a) {
            p.nodes.push_back(blk.connectivity[e * npe + a]);
            p.weights.push_back(N[a]);
            if (N[a] > best) best = N[a], p.node = p.nodes.back();
          }
          return p;
        }
      }
    }
    std::ostringstream msg;
    msg << "output point `" << name << "` at (" << position[0] << ", " << position[1] << ", "
        << position[2] << ") is neither a mesh node nor inside a body element (of a "
        << (d == 2 ? "surface" : "volume") << " group); give a point in the body";
    throw Error(msg.str() + " (" + not_a_node.what() + ")");
  }
}

}  // namespace partita::fem

namespace partita::fem {

PeriodicStats periodic_stats(const std::vector<double>& t, const std::vector<double>& y,
                             const std::optional<std::array<double, 2>>& window) {
  struct Peak {
    double t, y;
  };
  // Local extrema of sign * y, refined by the vertex of the parabola through three samples;
  // only those at times in [lo, hi].
  auto peaks = [&](double sign, double lo, double hi) {
    std::vector<Peak> out;
    for (std::size_t i = 1; i + 1 < y.size(); ++i) {
      const double a = sign * y[i - 1], b = sign * y[i], c = sign * y[i + 1];
      if (!(b > a && b >= c)) continue;
      const double d = a - 2 * b + c;
      const double off = d != 0.0 ? 0.5 * (a - c) / d : 0.0;
      const double tp = t[i] + off * (t[i + 1] - t[i]);
      const double eps = 1e-9 * (std::abs(lo) + std::abs(hi));  // the window's own end peaks
      if (tp < lo - eps || tp > hi + eps) continue;
      out.push_back({tp, sign * (b - 0.25 * (a - c) * off)});
    }
    return out;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const auto mx = peaks(1.0, -1e300, 1e300);
  if (mx.size() < 2)
    throw Error("periodic_stats: the signal has fewer than two maxima; run longer");
  PeriodicStats s;
  s.last_period = {mx[mx.size() - 2].t, mx.back().t};
  s.frequency = 1.0 / (s.last_period[1] - s.last_period[0]);
  s.periods = static_cast<int>(mx.size()) - 1;
  s.mean_frequency = s.periods / (mx.back().t - mx.front().t);
  const auto win = window ? *window : s.last_period;
  const auto wmax = peaks(1.0, win[0], win[1]), wmin = peaks(-1.0, win[0], win[1]);
  if (wmax.empty() || wmin.empty()) {
    throw Error("periodic_stats: no maximum or minimum inside the last period");
  }
  double ymax = -inf, ymin = inf;
  for (const auto& p : wmax) ymax = std::max(ymax, p.y);
  for (const auto& p : wmin) ymin = std::min(ymin, p.y);
  s.mean = 0.5 * (ymax + ymin);
  s.amplitude = 0.5 * (ymax - ymin);
  return s;
}

}  // namespace partita::fem
