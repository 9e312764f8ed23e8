// The fluid's stress on a sharp body's outline (Solver::sharp_traction, solver.hpp): the
// traction -p n + mu (grad u + grad u^T) n in the current configuration, per outline segment,
// shared to the vertices, so a solid can take it as a follower load.
//
// Per segment (midpoint M, length L, unit tangent s, outward normal n = (s_y, -s_x) of a
// counter-clockwise outline) the wall values come from two probes along the normal,
// P_k = M + d_k n, d_1 = 1.5 h, d_2 = 3 h (h the larger spacing of M's cell), far enough that
// their bilinear stencils read fluid faces and coupled cells (solid faces and cells inside a
// body or decoupled are left out and the weights renormalized):
//   du/dn at the wall from the parabola through (0, u_B), (d1, u(P1)), (d2, u(P2)), u_B the
//     wall velocity at M (the same profile the quadratic targets assume);
//   du/ds = (u_b - u_a)/L from the vertex velocities (the wall's own motion);
//   grad u = du/dn n^T + du/ds s^T, so (grad u + grad u^T) n = du/dn + (du/dn . n) n + (du/ds . n)
//   s; p at the wall by linear extrapolation from the probes, p(P1) - d1 (p(P2) - p(P1))/(d2 - d1).
// A vertex takes half of each adjacent segment: force_k = sum L/2 t_seg, traction_k =
// force_k / (sum L/2). The pressure is the step's p^{n+1/2}, so the traction lags the
// configuration by half a step.
#include <algorithm>
#include <cmath>
#include <limits>

#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"

namespace partita::ns2d {

namespace {

// Stored positions along one direction: pos(i), i = 0..count-1, a period `period` (> 0 when
// periodic: pos(count) = pos(0) + period).
struct Axis {
  std::vector<double> pos;
  double period = 0.0;
  // Lower index i, upper index i1 and the fraction theta in [0, 1] of x between them; false
  // when x lies outside a non-periodic axis.
  bool bracket(double x, int& i, int& i1, double& theta) const {
    const int n = static_cast<int>(pos.size());
    if (period > 0.0) {
      x = pos[0] + std::fmod(std::fmod(x - pos[0], period) + period, period);
    } else if (x < pos[0] || x > pos[static_cast<std::size_t>(n - 1)]) {
      return false;
    }
    const auto it = std::upper_bound(pos.begin(), pos.end(), x);
    i = std::max(0, static_cast<int>(it - pos.begin()) - 1);
    if (period <= 0.0 && i >= n - 1) i = n - 2;
    i1 = i + 1;
    double hi_pos = 0.0;
    if (i1 >= n) {
      i1 = 0;
      hi_pos = pos[0] + period;
    } else {
      hi_pos = pos[static_cast<std::size_t>(i1)];
    }
    theta = (x - pos[static_cast<std::size_t>(i)]) / (hi_pos - pos[static_cast<std::size_t>(i)]);
    return true;
  }
};

// Bilinear interpolation of a field stored on (ax x ay) with value(i, j) and valid(i, j);
// NaN when no corner is valid.
template <class Value, class Valid>
double bilinear(const Axis& ax, const Axis& ay, double x, double y, Value value, Valid valid) {
  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;
  double tx = 0.0, ty = 0.0;
  if (!ax.bracket(x, i0, i1, tx) || !ay.bracket(y, j0, j1, ty)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  double sum = 0.0, wsum = 0.0;
  const int is[2] = {i0, i1};
  const int js[2] = {j0, j1};
  const double wx[2] = {1.0 - tx, tx};
  const double wy[2] = {1.0 - ty, ty};
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      const double w = wx[a] * wy[b];
      if (w <= 0.0 || !valid(is[a], js[b])) continue;
      sum += w * value(is[a], js[b]);
      wsum += w;
    }
  }
  return wsum > 1e-6 ? sum / wsum : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

SharpTraction Solver::sharp_traction(std::size_t index, double rho) const {
  if (index >= sharp_.size()) {
    throw Error("ns2d: sharp_traction: no sharp body " + std::to_string(index) + " (there are " +
                std::to_string(sharp_.size()) + ")");
  }
  const auto& m = layout_;
  const auto& g = m.grid();
  const SharpBody& body = *sharp_[index];
  const bool px = m.bc().periodic_x(), py = m.bc().periodic_y();
  auto axis = [](int n, auto pos, double period) {
    Axis a;
    a.period = period;
    for (int i = 0; i < n; ++i) a.pos.push_back(pos(i));
    return a;
  };
  const Axis ux = axis(
      m.nux(), [&](int i) { return g.xf(i); }, px ? g.lx() : 0.0);
  const Axis uy = axis(
      g.ny(), [&](int j) { return g.yc(j); }, py ? g.ly() : 0.0);
  const Axis vx = axis(
      g.nx(), [&](int i) { return g.xc(i); }, px ? g.lx() : 0.0);
  const Axis vy = axis(
      m.nvy(), [&](int j) { return g.yf(j); }, py ? g.ly() : 0.0);
  const Axis& cx = vx;
  const Axis& cy = uy;
  // Solid faces of every body (held at the body's velocity: not the fluid's profile) and the
  // cells inside this body or decoupled are left out of the stencils.
  auto solid_u = [&](int i, int j) {
    const auto f = static_cast<std::size_t>(m.u_index(i, j));
    return !sharp_fu_.empty() && sharp_fu_[f] == 1;
  };
  auto solid_v = [&](int i, int j) {
    const auto f = static_cast<std::size_t>(m.v_index(i, j));
    return !sharp_fv_.empty() && sharp_fv_[f] == 1;
  };
  auto cell_ok = [&](int i, int j) {
    const int c = m.p_index(i, j);
    if (!decoupled_.empty() && decoupled_[static_cast<std::size_t>(c)]) return false;
    return !body.inside(g.xc(i), g.yc(j));
  };
  auto u_at = [&](double x, double y) {
    return std::array<double, 2>{
        bilinear(
            ux, uy, x, y, [&](int i, int j) { return u_[m.u_index(i, j)]; },
            [&](int i, int j) { return !solid_u(i, j); }),
        bilinear(
            vx, vy, x, y, [&](int i, int j) { return v_[m.v_index(i, j)]; },
            [&](int i, int j) { return !solid_v(i, j); })};
  };
  auto p_at = [&](double x, double y) {
    return bilinear(
        cx, cy, x, y, [&](int i, int j) { return p_[m.p_index(i, j)]; }, cell_ok);
  };
  const auto& pts = body.outline();
  const auto& vel = body.vertex_velocity();
  const std::size_t n = pts.size();
  SharpTraction out;
  out.traction.assign(n, {0.0, 0.0});
  out.force.assign(n, {0.0, 0.0});
  out.length.assign(n, 0.0);
  int lost = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t l = (k + 1) % n;
    const double ex = pts[l][0] - pts[k][0], ey = pts[l][1] - pts[k][1];
    const double len = std::hypot(ex, ey);
    if (len <= 0.0) continue;
    const double sx = ex / len, sy = ey / len;
    const double nx = sy, ny = -sx;  // outward for a counter-clockwise outline
    const double mx = 0.5 * (pts[k][0] + pts[l][0]), my = 0.5 * (pts[k][1] + pts[l][1]);
    std::array<double, 2> ub{0.0, 0.0}, ds{0.0, 0.0};
    if (!vel.empty()) {
      ub = {0.5 * (vel[k][0] + vel[l][0]), 0.5 * (vel[k][1] + vel[l][1])};
      ds = {(vel[l][0] - vel[k][0]) / len, (vel[l][1] - vel[k][1]) / len};
    }
    int ci = 0, ci1 = 0, cj = 0, cj1 = 0;
    double tx = 0.0, ty = 0.0;
    double h = std::max(g.max_hx(), g.max_hy());
    if (cx.bracket(mx, ci, ci1, tx) && cy.bracket(my, cj, cj1, ty)) {
      const int i = tx < 0.5 ? ci : ci1, j = ty < 0.5 ? cj : cj1;
      h = std::max(g.hx(i), g.hy(j));
    }
    const double d1 = 1.5 * h, d2 = 3.0 * h;
    const auto u1 = u_at(mx + d1 * nx, my + d1 * ny);
    const auto u2 = u_at(mx + d2 * nx, my + d2 * ny);
    const double p1 = p_at(mx + d1 * nx, my + d1 * ny);
    const double p2 = p_at(mx + d2 * nx, my + d2 * ny);
    std::array<double, 2> dn{0.0, 0.0};
    bool ok = true;
    for (int c = 0; c < 2; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      if (std::isfinite(u1[cu]) && std::isfinite(u2[cu])) {
        dn[cu] =
            ((u1[cu] - ub[cu]) * d2 * d2 - (u2[cu] - ub[cu]) * d1 * d1) / (d1 * d2 * (d2 - d1));
      } else if (std::isfinite(u1[cu])) {
        dn[cu] = (u1[cu] - ub[cu]) / d1;
      } else {
        ok = false;
      }
    }
    double pw = 0.0;
    if (std::isfinite(p1) && std::isfinite(p2)) {
      pw = p1 - d1 * (p2 - p1) / (d2 - d1);
    } else if (std::isfinite(p1) || std::isfinite(p2)) {
      pw = std::isfinite(p1) ? p1 : p2;
    } else {
      ok = false;
    }
    if (!ok) {  // a probe with no fluid around it (a gap of a cell): this segment is left out
      ++lost;
      continue;
    }
    const double dnn = dn[0] * nx + dn[1] * ny;
    const double dsn = ds[0] * nx + ds[1] * ny;
    const double tr[2] = {rho * (-pw * nx + nu_ * (dn[0] + dnn * nx + dsn * sx)),
                          rho * (-pw * ny + nu_ * (dn[1] + dnn * ny + dsn * sy))};
    for (const std::size_t v : {k, l}) {
      out.force[v][0] += 0.5 * len * tr[0];
      out.force[v][1] += 0.5 * len * tr[1];
      out.length[v] += 0.5 * len;
    }
    out.total[0] += len * tr[0];
    out.total[1] += len * tr[1];
  }
  if (lost > 0 && static_cast<std::size_t>(lost) == n) {
    throw Error("ns2d: sharp_traction: no segment of sharp body " + std::to_string(index) +
                " has fluid within three cells along its normal; refine the grid");
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (out.length[k] > 0.0) {
      out.traction[k] = {out.force[k][0] / out.length[k], out.force[k][1] / out.length[k]};
    }
  }
  return out;
}

}  // namespace partita::ns2d
