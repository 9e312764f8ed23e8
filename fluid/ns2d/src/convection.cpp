// Convection term div(u u) on the MAC grid with ghost values from the boundary conditions.
#include <vector>

#include "partita/ns2d/operators.hpp"

namespace partita::ns2d {
namespace {

// A face array with one ghost layer on every side: (i, j) for i in [-1, n1], j in [-1, n2].
class Padded {
 public:
  Padded(int n1, int n2) : n1_(n1), n2_(n2), d_(static_cast<std::size_t>((n1 + 2) * (n2 + 2))) {}
  double& operator()(int i, int j) { return d_[idx(i, j)]; }
  double operator()(int i, int j) const { return d_[idx(i, j)]; }
  int n1() const { return n1_; }
  int n2() const { return n2_; }

 private:
  std::size_t idx(int i, int j) const {
    return static_cast<std::size_t>((i + 1) + (n1_ + 2) * (j + 1));
  }
  int n1_, n2_;
  std::vector<double> d_;
};

double speed(const BoundaryConditions& bc, Side s) {
  return bc[s] == BoundaryKind::wall ? bc.wall_speed[static_cast<std::size_t>(s)] : 0.0;
}

Padded pad_u(const MacLayout& m, const Vec& u) {
  const auto& bc = m.bc();
  const int n1 = m.nux();
  const int n2 = m.nuy();
  Padded a(n1, n2);
  for (int j = 0; j < n2; ++j) {
    for (int i = 0; i < n1; ++i) a(i, j) = u[m.u_index(i, j)];
  }
  for (int j = 0; j < n2; ++j) {  // x ghosts (normal direction)
    if (bc.periodic_x()) {
      a(-1, j) = a(n1 - 1, j);
      a(n1, j) = a(0, j);
    } else {
      a(-1, j) = 2.0 * a(0, j) - a(1, j);
      a(n1, j) = bc[Side::east] == BoundaryKind::outflow ? a(n1 - 2, j)
                                                         : 2.0 * a(n1 - 1, j) - a(n1 - 2, j);
    }
  }
  for (int i = -1; i <= n1; ++i) {  // y ghosts (tangential): no slip 2 U_w - u
    if (bc.periodic_y()) {
      a(i, -1) = a(i, n2 - 1);
      a(i, n2) = a(i, 0);
    } else {
      a(i, -1) = 2.0 * speed(bc, Side::south) - a(i, 0);
      a(i, n2) = 2.0 * speed(bc, Side::north) - a(i, n2 - 1);
    }
  }
  return a;
}

Padded pad_v(const MacLayout& m, const Vec& v) {
  const auto& bc = m.bc();
  const int n1 = m.nvx();
  const int n2 = m.nvy();
  Padded a(n1, n2);
  for (int j = 0; j < n2; ++j) {
    for (int i = 0; i < n1; ++i) a(i, j) = v[m.v_index(i, j)];
  }
  for (int i = 0; i < n1; ++i) {  // y ghosts (normal direction)
    if (bc.periodic_y()) {
      a(i, -1) = a(i, n2 - 1);
      a(i, n2) = a(i, 0);
    } else {
      a(i, -1) = 2.0 * a(i, 0) - a(i, 1);
      a(i, n2) = 2.0 * a(i, n2 - 1) - a(i, n2 - 2);
    }
  }
  for (int j = -1; j <= n2; ++j) {  // x ghosts (tangential)
    if (bc.periodic_x()) {
      a(-1, j) = a(n1 - 1, j);
      a(n1, j) = a(0, j);
    } else {
      a(-1, j) = 2.0 * speed(bc, Side::west) - a(0, j);
      a(n1, j) = bc[Side::east] == BoundaryKind::outflow
                     ? a(n1 - 1, j)
                     : 2.0 * speed(bc, Side::east) - a(n1 - 1, j);
    }
  }
  return a;
}

}  // namespace

void convection(const MacLayout& m, const Vec& u, const Vec& v, double t, Vec& nu, Vec& nv) {
  Vec uu = u;
  Vec vv = v;
  apply_dirichlet(m, t, uu, vv);
  const Padded U = pad_u(m, uu);
  const Padded V = pad_v(m, vv);
  const double hx = m.grid().dx();
  const double hy = m.grid().dy();
  nu = Vec::Zero(m.n_u());
  nv = Vec::Zero(m.n_v());
  // u momentum at x-face (i, j): d(uu)/dx at cell centres, d(uv)/dy at the cell corners.
  // The v faces left/right of x-face i are cells i-1 and i.
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      if (m.u_dirichlet(i)) continue;
      const double ue = 0.5 * (U(i, j) + U(i + 1, j));
      const double uw = 0.5 * (U(i - 1, j) + U(i, j));
      const double un = 0.5 * (U(i, j) + U(i, j + 1));
      const double us = 0.5 * (U(i, j - 1) + U(i, j));
      const double vn = 0.5 * (V(i - 1, j + 1) + V(i, j + 1));
      const double vs = 0.5 * (V(i - 1, j) + V(i, j));
      nu[m.u_index(i, j)] = (ue * ue - uw * uw) / hx + (un * vn - us * vs) / hy;
    }
  }
  // v momentum at y-face (i, j): the u faces below/above are rows j-1 and j.
  for (int j = 0; j < m.nvy(); ++j) {
    if (m.v_dirichlet(j)) continue;
    for (int i = 0; i < m.nvx(); ++i) {
      const double vn = 0.5 * (V(i, j) + V(i, j + 1));
      const double vs = 0.5 * (V(i, j - 1) + V(i, j));
      const double ve = 0.5 * (V(i, j) + V(i + 1, j));
      const double vw = 0.5 * (V(i - 1, j) + V(i, j));
      const double ue = 0.5 * (U(i + 1, j - 1) + U(i + 1, j));
      const double uw = 0.5 * (U(i, j - 1) + U(i, j));
      nv[m.v_index(i, j)] = (ue * ve - uw * vw) / hx + (vn * vn - vs * vs) / hy;
    }
  }
}

}  // namespace partita::ns2d
