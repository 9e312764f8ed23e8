#include "partita/ns2d/sharp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>

#include "partita/common/error.hpp"
#include "grid_line.hpp"

namespace partita::ns2d {

namespace {

using Line = detail::GridLine;

// Where a side test changes along [0, 1]: `first(s)` holds at 0 and not at 1. Returns (lo, hi)
// after 48 halvings, first(lo) and !first(hi).
template <class Test>
std::pair<double, double> bisect(Test first) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < 48; ++it) {
    const double mid = 0.5 * (lo + hi);
    (first(mid) ? lo : hi) = mid;
  }
  return {lo, hi};
}

}  // namespace

std::vector<std::array<double, 2>> circle_outline(double cx, double cy, double r, double ds) {
  const int n = std::max(16, static_cast<int>(std::ceil(2.0 * std::numbers::pi * r / ds)));
  std::vector<std::array<double, 2>> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * k / n;
    out.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
  }
  return out;
}

SharpBody::SharpBody(const MacLayout& layout, const Operators& op,
                     std::vector<std::array<double, 2>> outline, bool quadratic,
                     std::vector<std::array<double, 2>> vertex_velocity)
    : outline_(std::move(outline)), velocity_(std::move(vertex_velocity)), quadratic_(quadratic),
      vol_u_(op.vol_u), vol_v_(op.vol_v) {
  if (outline_.size() < 3) throw Error("ns2d sharp body: the outline needs at least 3 vertices");
  if (!velocity_.empty() && velocity_.size() != outline_.size()) {
    throw Error("ns2d sharp body: " + std::to_string(velocity_.size()) +
                " vertex velocities for an outline of " + std::to_string(outline_.size()) +
                " vertices; give one (m/s) per vertex, or none for a body at rest");
  }
  for (std::size_t k = 0; k < velocity_.size(); ++k) {
    if (!std::isfinite(velocity_[k][0]) || !std::isfinite(velocity_[k][1])) {
      throw Error("ns2d sharp body: the velocity of outline vertex " + std::to_string(k) +
                  " is not finite");
    }
  }
  box_ = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const auto& p : outline_) {
    if (!std::isfinite(p[0]) || !std::isfinite(p[1])) {
      throw Error("ns2d sharp body: an outline vertex is not finite");
    }
    box_ = {std::min(box_[0], p[0]), std::max(box_[1], p[0]), std::min(box_[2], p[1]),
            std::max(box_[3], p[1])};
  }
  tol_ = 1e-9 * std::hypot(box_[1] - box_[0], box_[3] - box_[2]);
  // Horizontal bands of the outline's box, each listing the edges whose y-range (widened by
  // tol_) meets it: inside() reads only the band of its point, so a body is classified in
  // time about proportional to its faces, not faces x vertices (a moving body is classified
  // every step). The answer is the same as a loop over every edge.
  const std::size_t n = outline_.size();
  const int nb = static_cast<int>(std::clamp<std::size_t>(n / 2, 1, 4096));
  band_y0_ = box_[2] - tol_;
  band_h_ = (box_[3] - box_[2] + 2.0 * tol_) / nb;
  bands_.assign(static_cast<std::size_t>(nb), {});
  for (std::size_t k = 0, l = n - 1; k < n; l = k++) {
    const double lo = std::min(outline_[k][1], outline_[l][1]) - tol_;
    const double hi = std::max(outline_[k][1], outline_[l][1]) + tol_;
    const int b0 = band_of(lo), b1 = band_of(hi);
    for (int b = b0; b <= b1; ++b) {
      bands_[static_cast<std::size_t>(b)].push_back(static_cast<int>(k));
    }
  }
  classify(layout, true);
  classify(layout, false);
  if (solid_faces() + interface_faces() == 0) {
    std::ostringstream os;
    os << "ns2d sharp body: the outline (x " << box_[0] << " to " << box_[1] << " m, y "
       << box_[2] << " to " << box_[3]
       << " m) holds no face of the grid and touches none; refine the grid or check the body's "
          "position";
    throw Error(os.str());
  }
}

bool SharpBody::inside(double x, double y) const {
  // Points on the outline (within tol_) count as inside: their target, 0, is exact there, and
  // edges on grid lines are then treated alike on both sides (a face on the top edge of the
  // flag is held like one on its bottom edge; the half-open crossing rule alone would leave
  // one of them free and bias the lift).
  if (x < box_[0] - tol_ || x > box_[1] + tol_ || y < box_[2] - tol_ || y > box_[3] + tol_) {
    return false;
  }
  bool in = false;
  const std::size_t n = outline_.size();
  for (const int e : bands_[static_cast<std::size_t>(band_of(y))]) {
    const auto k = static_cast<std::size_t>(e);
    const std::size_t l = k == 0 ? n - 1 : k - 1;
    const auto& a = outline_[k];
    const auto& b = outline_[l];
    const double ex = b[0] - a[0], ey = b[1] - a[1];
    // Farther than tol_ from the edge's box, hence from the edge (the test below is then false):
    // skipped, which makes a moving body's classification several times cheaper.
    const bool near = x >= std::min(a[0], b[0]) - tol_ && x <= std::max(a[0], b[0]) + tol_ &&
                      y >= std::min(a[1], b[1]) - tol_ && y <= std::max(a[1], b[1]) + tol_;
    if (near) {
      const double len2 = ex * ex + ey * ey;
      const double t =
          len2 > 0.0 ? std::clamp(((x - a[0]) * ex + (y - a[1]) * ey) / len2, 0.0, 1.0) : 0.0;
      if (std::hypot(x - a[0] - t * ex, y - a[1] - t * ey) <= tol_) return true;
    }
    if ((a[1] > y) == (b[1] > y)) continue;  // half-open in y: horizontal edges never count
    const double xc = a[0] + (y - a[1]) * ex / ey;
    if (x < xc) in = !in;
  }
  return in;
}

void SharpBody::classify(const MacLayout& m, bool x_faces) {
  const Grid& g = m.grid();
  const bool px = m.bc().periodic_x();
  const bool py = m.bc().periodic_y();
  // x-faces sit at (xf_i, yc_j), y-faces at (xc_i, yf_j).
  const Line lx{g, true, x_faces, px};
  const Line ly{g, false, !x_faces, py};
  auto index = [&](int i, int j) {
    return x_faces ? m.u_index(lx.wrap(i), ly.wrap(j)) : m.v_index(lx.wrap(i), ly.wrap(j));
  };
  auto prescribed = [&](int i, int j) {
    return x_faces ? m.u_dirichlet(lx.wrap(i)) : m.v_dirichlet(ly.wrap(j));
  };
  const char* kind = x_faces ? "x-face" : "y-face";
  auto where = [&](int i, int j) {
    std::ostringstream os;
    os << kind << " at (" << lx.pos(i) << ", " << ly.pos(j) << ") m";
    return os.str();
  };
  // Index range holding the outline's box, two positions wider each side.
  auto range = [](const Line& l, double lo, double hi) {
    // Unwrapped indices a <= b with pos(a) <= lo and pos(b) >= hi where they exist.
    int a = 0, b = l.stored() - 1;
    if (l.periodic) {
      const int n = l.cells();
      const double len = l.pos(n) - l.pos(0);
      a = static_cast<int>(std::floor((lo - l.pos(0)) / len * n));
      b = static_cast<int>(std::ceil((hi - l.pos(0)) / len * n));
      while (l.pos(a) > lo) --a;
      while (l.pos(a + 1) <= lo) ++a;
      while (l.pos(b) < hi) ++b;
      while (l.pos(b - 1) >= hi) --b;
    } else {
      while (a < b && l.pos(a + 1) <= lo) ++a;
      while (b > a && l.pos(b - 1) >= hi) --b;
    }
    // A body across a whole period (a channel wall along a periodic direction): each stored
    // position once, neighbours wrapped.
    if (l.periodic && b - a + 5 > l.stored()) return std::array<int, 3>{0, l.stored() - 1, 1};
    return std::array<int, 3>{a - 2, b + 2, 0};
  };
  const auto ri = range(lx, box_[0], box_[1]);
  const auto rj = range(ly, box_[2], box_[3]);
  // In wrap mode the positions are those of one period; the body may cover them through any of
  // its periodic copies (a wall across the seam).
  auto in = [&](double x, double y) {
    const double px = ri[2] ? g.lx() : 0.0, py = rj[2] ? g.ly() : 0.0;
    const int kx0 = ri[2] ? static_cast<int>(std::floor((box_[0] - x) / px)) : 0;
    const int kx1 = ri[2] ? static_cast<int>(std::ceil((box_[1] - x) / px)) : 0;
    const int ky0 = rj[2] ? static_cast<int>(std::floor((box_[2] - y) / py)) : 0;
    const int ky1 = rj[2] ? static_cast<int>(std::ceil((box_[3] - y) / py)) : 0;
    for (int kx = kx0; kx <= kx1; ++kx) {
      for (int ky = ky0; ky <= ky1; ++ky) {
        if (inside(x + kx * px, y + ky * py)) return true;
      }
    }
    return false;
  };
  const int ni = ri[1] - ri[0] + 1;
  const int nj = rj[1] - rj[0] + 1;
  std::vector<char> solid(static_cast<std::size_t>(ni) * static_cast<std::size_t>(nj), 0);
  auto is_solid = [&](int i, int j) {
    if (ri[2]) i = lx.wrap(i);
    if (rj[2]) j = ly.wrap(j);
    if (i < ri[0] || i > ri[1] || j < rj[0] || j > rj[1]) return false;  // beyond the box
    return solid[static_cast<std::size_t>(i - ri[0]) + static_cast<std::size_t>(ni) *
                                                            static_cast<std::size_t>(j - rj[0])] !=
           0;
  };
  auto& solid_out = x_faces ? solid_u_ : solid_v_;
  auto& solid_val = x_faces ? solid_val_u_ : solid_val_v_;
  // In wrap mode the stored positions are those of one period: the outline's nearest point
  // may be one period away.
  const double wrap_x = ri[2] ? g.lx() : 0.0, wrap_y = rj[2] ? g.ly() : 0.0;
  auto& rows = x_faces ? iface_u_ : iface_v_;
  for (int j = rj[0]; j <= rj[1]; ++j) {
    for (int i = ri[0]; i <= ri[1]; ++i) {
      if (!lx.valid(i) || !ly.valid(j) || !in(lx.pos(i), ly.pos(j))) continue;
      solid[static_cast<std::size_t>(i - ri[0]) +
            static_cast<std::size_t>(ni) * static_cast<std::size_t>(j - rj[0])] = 1;
      // A wall, inflow or outflow face inside the body keeps its boundary value (a body may
      // join the domain's sides, as vessel walls do).
      if (!prescribed(i, j)) {
        solid_out.push_back(index(i, j));
        solid_val.push_back(component_at(lx.pos(i), ly.pos(j), x_faces, wrap_x, wrap_y));
      }
    }
  }
  // Interpolation across the grid line of the component only (x-faces along y, y-faces along
  // x): there the component is tangential to a wall parallel to the line. Along its own
  // direction a component is the wall-normal one; it is left free, and the solid face beyond
  // (value 0) closes its stencil: the normal velocity of a no-slip wall grows like n^2, so that
  // is second order too, and the cells beside a wall keep a free face, hence their pressure.
  const std::array<std::array<int, 2>, 2> dirs =
      x_faces ? std::array<std::array<int, 2>, 2>{{{0, 1}, {0, -1}}}
              : std::array<std::array<int, 2>, 2>{{{1, 0}, {-1, 0}}};
  for (int j = rj[0]; j <= rj[1]; ++j) {
    for (int i = ri[0]; i <= ri[1]; ++i) {
      if (is_solid(i, j) || !lx.valid(i) || !ly.valid(j) || prescribed(i, j)) continue;
      double best_a = std::numeric_limits<double>::infinity();
      Row best{index(i, j), -1, 0.0};
      const double xf = lx.pos(i), yf = ly.pos(j);
      for (const auto& d : dirs) {
        const int ii = i + d[0], jj = j + d[1];
        if (!is_solid(ii, jj)) continue;
        const double xi = lx.pos(ii), yi = ly.pos(jj);
        // Bisection of the inside test on F -> I: lo outside, hi inside.
        const auto [lo, hi] =
            bisect([&](double t) { return !in(xf + t * (xi - xf), yf + t * (yi - yf)); });
        const double fi = std::hypot(xi - xf, yi - yf);
        const double a = hi * fi;
        // I on the boundary itself (a face on an edge aligned with the grid): I's own target 0
        // is the exact condition there, and F is a free fluid face.
        if (lo >= 1.0 - 1e-9) continue;
        if (!(a < best_a)) continue;
        best_a = a;
        const int ei = i - d[0], ej = j - d[1];
        if (!lx.valid(ei) || !ly.valid(ej)) {
          throw Error("ns2d sharp body: the " + where(i, j) +
                      " next to the body has no face beyond it inside the grid (the body's edge "
                      "runs less than two cells from a side of the domain it does not cross); "
                      "move it, let it reach through that side, or refine the grid");
        }
        // E must be a free fluid face: outside, and with no body beyond it on this line (else
        // E would itself be forced, from F: the gap is two faces wide or less).
        const bool beyond = lx.valid(ei - d[0]) && ly.valid(ej - d[1]) &&
                            in(lx.pos(ei - d[0]), ly.pos(ej - d[1]));
        if (is_solid(ei, ej) || in(lx.pos(ei), ly.pos(ej)) || beyond) {
          throw Error("ns2d sharp body: the " + where(i, j) +
                      " lies in a gap of the body no more than two faces wide (body on both "
                      "sides along the grid line); refine the grid or close the gap");
        }
        const double fe = std::hypot(lx.pos(ei) - xf, ly.pos(ej) - yf);
        // The wall velocity at B = F + (a/|FI|) (I - F).
        const double ub = component_at(xf + hi * (xi - xf), yf + hi * (yi - yf), x_faces, wrap_x,
                                       wrap_y);
        if (a <= 1e-12 * fi) {
          best = Row{index(i, j), -1, 0.0};
          best.ub = ub;
        } else {
          best = Row{index(i, j), index(ei, ej), a / (a + fe)};
          best.ub = ub;
          // The quadratic reconstruction's second face E2 (sharp.hpp): beyond E on the line,
          // outside (`beyond` above) and not solid; one that a body forces is dropped by
          // Solver::add_sharp_body (keep_linear_where_forced), which knows every body.
          const int e2i = ei - d[0], e2j = ej - d[1];
          if (lx.valid(e2i) && ly.valid(e2j) && !is_solid(e2i, e2j)) {
            const double x1 = a + fe;
            const double x2 = x1 + std::hypot(lx.pos(e2i) - lx.pos(ei), ly.pos(e2j) - ly.pos(ej));
            best.outer2 = index(e2i, e2j);
            best.q1 = a * (x2 - a) / (x1 * (x2 - x1));
            best.q2 = -a * (x1 - a) / (x2 * (x2 - x1));
          }
        }
      }
      if (std::isfinite(best_a)) rows.push_back(best);
    }
  }
  // Cut faces (sharp.hpp, "continuity"): a forced face whose own stretch of its cell's side
  // (x-faces: y from yf_j to yf_{j+1}; y-faces: x from xf_i to xf_{i+1}) is crossed by the
  // outline carries, in the cells' continuity, the flux of the fluid part of that stretch: the
  // line through the crossing B (velocity 0) and a free face E beyond, integrated over the fluid
  // part of length L: flux / h_seg = k u_E, k = L^2 / (2 |EB| h_seg).
  const Line seg{g, !x_faces, true, x_faces ? py : px};
  std::vector<int> iface_faces;
  for (const auto& r : rows) iface_faces.push_back(r.face);
  std::sort(iface_faces.begin(), iface_faces.end());
  auto is_iface = [&](int i, int j) {
    return lx.valid(i) && ly.valid(j) &&
           std::binary_search(iface_faces.begin(), iface_faces.end(), index(i, j));
  };
  auto is_free = [&](int i, int j) {
    return lx.valid(i) && ly.valid(j) && !is_solid(i, j) && !is_iface(i, j) &&
           !in(lx.pos(i), ly.pos(j));
  };
  auto& cuts = x_faces ? cut_u_ : cut_v_;
  for (int j = rj[0]; j <= rj[1]; ++j) {
    for (int i = ri[0]; i <= ri[1]; ++i) {
      if (!lx.valid(i) || !ly.valid(j) || prescribed(i, j)) continue;
      const bool solid_c = is_solid(i, j);
      if (!solid_c && !is_iface(i, j)) continue;
      const int k = x_faces ? j : i;  // index across
      const double tc = x_faces ? ly.pos(j) : lx.pos(i);
      const double lo = seg.pos(k), hi = seg.pos(k + 1);
      auto at = [&](double t) {
        return x_faces ? in(lx.pos(i), t) : in(t, ly.pos(j));
      };
      int n_cut = 0;
      CutRow row{index(i, j), -1, 0.0};
      for (const int s : {1, -1}) {
        const double te = s > 0 ? hi : lo;
        if (at(te) == solid_c) continue;  // this half not crossed
        // Bisection on centre -> end: a on the centre's side.
        const auto [a, b] = bisect([&](double t) { return at(tc + t * (te - tc)) == solid_c; });
        const double tb = tc + 0.5 * (a + b) * (te - tc);
        ++n_cut;
        // The fluid part runs from B to the end on the fluid side; E is the first free face
        // that way (for a solid face: beyond the interface face next to it).
        const int sf = solid_c ? s : -s;
        const double tf = sf > 0 ? hi : lo;
        auto face = [&](int k) {
          return x_faces ? std::array<int, 2>{i, j + sf * k} : std::array<int, 2>{i + sf * k, j};
        };
        const auto f1 = face(1), f2 = face(2);
        std::array<int, 2> e{};
        if (is_free(f1[0], f1[1])) {
          e = f1;
        } else if (solid_c && is_iface(f1[0], f1[1]) && is_free(f2[0], f2[1])) {
          e = f2;
        } else {
          continue;
        }
        const auto [ei, ej] = e;
        const double te_pos = x_faces ? ly.pos(ej) : lx.pos(ei);
        const double len = std::abs(tf - tb);
        row = CutRow{index(i, j), index(ei, ej),
                     len * len / (2.0 * std::abs(te_pos - tb) * (hi - lo))};
        // A moving wall: the line through B (u_B) and E over the fluid part, u_B over the solid
        // part, flux / h_seg = u_B + k (u_E - u_B).
        if (!velocity_.empty()) {
          const double ub = x_faces ? component_at(lx.pos(i), tb, true, wrap_x, wrap_y)
                                    : component_at(tb, ly.pos(j), false, wrap_x, wrap_y);
          row.kb = (1.0 - row.k) * ub;
        }
      }
      // Crossed on both halves (a part of the body thinner than a cell) or no free face to
      // read: the face keeps its own value in the continuity.
      if (n_cut == 1 && row.outer >= 0) cuts.push_back(row);
    }
  }
}

void SharpBody::compute_force(const Vec& u, const Vec& v, const Vec& u_last,
                              const Vec& v_last, double dt, Vec& gu, Vec& gv) {
  sum_ = {0.0, 0.0};
  auto apply = [&](const Vec& w, const Vec& w_last, const std::vector<int>& solid,
                   const std::vector<double>& held, const std::vector<Row>& rows, const Vec& vol,
                   Vec& g, double& sum) {
    for (std::size_t k = 0; k < solid.size(); ++k) {
      const int f = solid[k];
      const double a = (held[k] - w[f]) / dt;
      g[f] += a;
      sum += a * vol[f];
    }
    for (const auto& r : rows) {
      if (r.released) continue;
      const double a = (target(r, w_last) - w[r.face]) / dt;
      g[r.face] += a;
      sum += a * vol[r.face];
    }
  };
  apply(u, u_last, solid_u_, solid_val_u_, iface_u_, vol_u_, gu, sum_[0]);
  apply(v, v_last, solid_v_, solid_val_v_, iface_v_, vol_v_, gv, sum_[1]);
}

void SharpBody::add_cut_flux(const Vec& u, const Vec& v, const Vec& u_last, const Vec& v_last,
                             Vec& du, Vec& dv) const {
  if (!cut_continuity_) return;
  auto add = [](const Vec& w, const Vec& w_last, const std::vector<CutRow>& cuts, Vec& d) {
    for (const auto& c : cuts) {
      if (c.released) continue;
      d[c.face] += c.k * w_last[c.outer] + c.kb - w[c.face];
    }
  };
  add(u, u_last, cut_u_, du);
  add(v, v_last, cut_v_, dv);
}

void SharpBody::add_projection_force(const Vec& gx_phi, const Vec& gy_phi) {
  auto add = [](const Vec& g, const std::vector<int>& solid, const std::vector<Row>& rows,
                const Vec& vol, double& sum) {
    for (const int f : solid) sum += g[f] * vol[f];
    for (const auto& r : rows) {
      if (!r.released) sum += g[r.face] * vol[r.face];
    }
  };
  add(gx_phi, solid_u_, iface_u_, vol_u_, sum_[0]);
  add(gy_phi, solid_v_, iface_v_, vol_v_, sum_[1]);
}

void SharpBody::check_apart(const SharpBody& other, const MacLayout& m) const {
  auto check = [&m](const SharpBody& a, const SharpBody& b, bool x_faces) {
    const auto& sa = x_faces ? a.solid_u_ : a.solid_v_;
    const auto& ra = x_faces ? a.iface_u_ : a.iface_v_;
    const auto& sb = x_faces ? b.solid_u_ : b.solid_v_;
    const auto& rb = x_faces ? b.iface_u_ : b.iface_v_;
    std::vector<int> forced(sb.begin(), sb.end());
    for (const auto& r : rb) forced.push_back(r.face);
    std::sort(forced.begin(), forced.end());
    auto hit = [&](int f) { return f >= 0 && std::binary_search(forced.begin(), forced.end(), f); };
    int clash = -1;
    for (const int f : sa) clash = (clash < 0 && hit(f)) ? f : clash;
    for (const auto& r : ra) {
      if (clash < 0 && hit(r.face)) clash = r.face;
      if (clash < 0 && hit(r.outer)) clash = r.outer;
    }
    for (const auto& c : x_faces ? a.cut_u_ : a.cut_v_) {
      if (clash < 0 && hit(c.outer)) clash = c.outer;
    }
    if (clash < 0) return;
    const auto& g = m.grid();
    const int nrow = x_faces ? m.nux() : m.nvx();
    const int i = clash % nrow, j = clash / nrow;
    std::ostringstream os;
    os << "ns2d sharp bodies: two bodies are less than two cells apart: both force, or one "
          "forces and the other interpolates from, the "
       << (x_faces ? "x-face" : "y-face") << " at (" << (x_faces ? g.xf(i) : g.xc(i)) << ", "
       << (x_faces ? g.yc(j) : g.yf(j)) << ") m; refine the grid or merge them into one outline";
    throw Error(os.str());
  };
  for (bool x : {true, false}) {
    check(*this, other, x);
    check(other, *this, x);
  }
}

void SharpBody::mark_forced(std::vector<char>& u, std::vector<char>& v) const {
  for (const int f : solid_u_) u[static_cast<std::size_t>(f)] = 1;
  for (const auto& r : iface_u_) u[static_cast<std::size_t>(r.face)] = 2;
  for (const int f : solid_v_) v[static_cast<std::size_t>(f)] = 1;
  for (const auto& r : iface_v_) v[static_cast<std::size_t>(r.face)] = 2;
}

void SharpBody::keep_linear_where_forced(const std::vector<char>& u, const std::vector<char>& v) {
  for (auto& r : iface_u_) {
    if (r.outer2 >= 0 && u[static_cast<std::size_t>(r.outer2)] != 0) r.outer2 = -1;
  }
  for (auto& r : iface_v_) {
    if (r.outer2 >= 0 && v[static_cast<std::size_t>(r.outer2)] != 0) r.outer2 = -1;
  }
}

void SharpBody::release(const std::vector<char>& u, const std::vector<char>& v) {
  for (auto& r : iface_u_) r.released = u[static_cast<std::size_t>(r.face)] != 0;
  for (auto& r : iface_v_) r.released = v[static_cast<std::size_t>(r.face)] != 0;
  for (auto& c : cut_u_) c.released = u[static_cast<std::size_t>(c.face)] != 0;
  for (auto& c : cut_v_) c.released = v[static_cast<std::size_t>(c.face)] != 0;
}

std::size_t SharpBody::cut_faces() const {
  std::size_t n = 0;
  if (!cut_continuity_) return 0;
  for (const auto* cuts : {&cut_u_, &cut_v_}) {
    for (const auto& c : *cuts) n += c.released ? 0 : 1;
  }
  return n;
}

std::size_t SharpBody::released_faces() const {
  std::size_t n = 0;
  for (const auto* rows : {&iface_u_, &iface_v_}) {
    for (const auto& r : *rows) n += r.released ? 1 : 0;
  }
  return n;
}

void SharpBody::measure_slip(const Vec& u, const Vec& v) {
  double s = 0.0;
  auto miss = [&](const Vec& w, const std::vector<int>& solid, const std::vector<double>& held,
                  const std::vector<Row>& rows) {
    for (std::size_t k = 0; k < solid.size(); ++k) {
      s = std::max(s, std::abs(w[solid[k]] - held[k]));
    }
    for (const auto& r : rows) {
      if (r.released) continue;
      s = std::max(s, std::abs(w[r.face] - target(r, w)));
    }
  };
  miss(u, solid_u_, solid_val_u_, iface_u_);
  miss(v, solid_v_, solid_val_v_, iface_v_);
  slip_ = s;
}

std::array<double, 2> SharpBody::body_force(double rho) const {
  // F = -rho sum g V + rho d/dt int_body u dA (Uhlmann 2005, eq. 13); the second term is 0 for
  // a body at rest, so this is then the forcing sum itself.
  return {-rho * sum_[0] + rho * inertia_[0], -rho * sum_[1] + rho * inertia_[1]};
}

std::array<double, 2> SharpBody::velocity_at(double x, double y) const {
  if (velocity_.empty()) return {0.0, 0.0};
  double best = std::numeric_limits<double>::infinity();
  std::array<double, 2> out{0.0, 0.0};
  const std::size_t n = outline_.size();
  // Edge (k, k-1) of band list entry k (bands_, inside()).
  auto visit = [&](int e) {
    const auto k = static_cast<std::size_t>(e);
    const std::size_t l = k == 0 ? n - 1 : k - 1;
    const auto& a = outline_[k];
    const auto& b = outline_[l];
    const double ex = b[0] - a[0], ey = b[1] - a[1];
    const double len2 = ex * ex + ey * ey;
    const double t = len2 > 0.0 ? std::clamp(((x - a[0]) * ex + (y - a[1]) * ey) / len2, 0.0, 1.0)
                                : 0.0;
    const double d2 = std::pow(x - a[0] - t * ex, 2) + std::pow(y - a[1] - t * ey, 2);
    if (d2 < best) {
      best = d2;
      out = {(1.0 - t) * velocity_[k][0] + t * velocity_[l][0],
             (1.0 - t) * velocity_[k][1] + t * velocity_[l][1]};
    }
  };
  // Bands outward from the point's: an edge not yet visited lies wholly in bands not yet
  // visited, so farther than their vertical gap; stop once both gaps exceed the best distance.
  const int nb = static_cast<int>(bands_.size());
  const int b0 = band_of(y);
  auto gap = [&](int b) {
    const double lo = band_y0_ + b * band_h_, hi = lo + band_h_;
    return std::max({0.0, lo - y, y - hi});
  };
  for (int r = 0; r <= nb; ++r) {
    bool any = false;
    for (const int b : {b0 - r, b0 + r}) {
      if (b < 0 || b >= nb || (r == 0 && b != b0)) continue;
      if (r > 0 && std::pow(gap(b), 2) > best) continue;
      any = true;
      for (const int e : bands_[static_cast<std::size_t>(b)]) visit(e);
      if (r == 0) break;
    }
    if (!any && r > 0) break;
  }
  return out;
}

double SharpBody::component_at(double x, double y, bool x_faces, double wrap_x,
                               double wrap_y) const {
  if (velocity_.empty()) return 0.0;
  // Shift (x, y) by whole periods towards the outline's box (a body across a periodic seam).
  auto shift = [](double p, double lo, double hi, double period) {
    if (period <= 0.0) return p;
    const double mid = 0.5 * (lo + hi);
    return p + period * std::round((mid - p) / period);
  };
  const auto v =
      velocity_at(shift(x, box_[0], box_[1], wrap_x), shift(y, box_[2], box_[3], wrap_y));
  return x_faces ? v[0] : v[1];
}

std::array<double, 2> SharpBody::held_momentum() const {
  // int x dA = (1/6) sum (x_k + x_l) c_k, int y dA = (1/6) sum (y_k + y_l) c_k,
  // c_k = x_k y_l - x_l y_k (l = k + 1), differentiated along the vertex velocities.
  if (velocity_.empty()) return {0.0, 0.0};
  double mx = 0.0, my = 0.0;
  const std::size_t n = outline_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t l = (k + 1) % n;
    const auto& a = outline_[k];
    const auto& b = outline_[l];
    const auto& va = velocity_[k];
    const auto& vb = velocity_[l];
    const double c = a[0] * b[1] - b[0] * a[1];
    const double dc = va[0] * b[1] + a[0] * vb[1] - vb[0] * a[1] - b[0] * va[1];
    mx += (va[0] + vb[0]) * c + (a[0] + b[0]) * dc;
    my += (va[1] + vb[1]) * c + (a[1] + b[1]) * dc;
  }
  return {mx / 6.0, my / 6.0};
}

}  // namespace partita::ns2d
