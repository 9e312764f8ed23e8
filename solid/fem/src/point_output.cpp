#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"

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
  return {name, node, position};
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
