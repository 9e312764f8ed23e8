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
  const Widths X(m.grid(), true, m.bc().periodic_x());
  const Widths Y(m.grid(), false, m.bc().periodic_y());
  const bool outflow = m.bc()[Side::east] == BoundaryKind::outflow;
  nu = Vec::Zero(m.n_u());
  nv = Vec::Zero(m.n_v());
  // u momentum on the control volume of x-face (i, j), [xc_{i-1}, xc_i] x [yf_j, yf_{j+1}]:
  // u u through the cell centres (the mean of two faces is exact there), u v through the
  // corners. The transporting v is the mean over the volume's top (bottom) side, weighted by
  // the cell widths, so the volume's mass fluxes sum to the divergences of cells i-1 and i;
  // the transported u is interpolated linearly in y. The v faces left/right of x-face i are
  // cells i-1 and i.
  for (int j = 0; j < m.nuy(); ++j) {
    const double dyj = Y.cell(j);
    const double gn = 0.5, gs = 0.5;  // transported u at the corners: the plain mean
    for (int i = 0; i < m.nux(); ++i) {
      if (m.u_dirichlet(i)) continue;
      const double wl = X.cell(i - 1) / (X.cell(i - 1) + X.cell(i));
      const double ue = 0.5 * (U(i, j) + U(i + 1, j));
      const double uw = 0.5 * (U(i - 1, j) + U(i, j));
      const double un = gn * U(i, j) + (1.0 - gn) * U(i, j + 1);
      const double us = gs * U(i, j) + (1.0 - gs) * U(i, j - 1);
      const double vn = wl * V(i - 1, j + 1) + (1.0 - wl) * V(i, j + 1);
      const double vs = wl * V(i - 1, j) + (1.0 - wl) * V(i, j);
      // The outflow face's volume is the half cell [xc_{nx-1}, xf_nx]: the momentum leaves
      // through the boundary with the face's own velocity, u_nx u_nx. (The mirrored ghost
      // would make this term vanish while the u v term does not, so that the volume's
      // fluxes no longer sum to u div u = 0: an energy source u^2 du/dx at the boundary,
      // amplified by dx/dy, that made runs with long outflow cells blow up.)
      const double xflux = (i == m.nx() && outflow)
                               ? (U(i, j) * U(i, j) - uw * uw) / (0.5 * X.cell(i - 1))
                               : (ue * ue - uw * uw) / X.face(i);
      nu[m.u_index(i, j)] = xflux + (un * vn - us * vs) / dyj;
    }
  }
  // v momentum on the control volume of y-face (i, j), [xf_i, xf_{i+1}] x [yc_{j-1}, yc_j]:
  // the same construction with x and y exchanged. The u faces below/above are rows j-1, j.
  for (int j = 0; j < m.nvy(); ++j) {
    if (m.v_dirichlet(j)) continue;
    const double wb = Y.cell(j - 1) / (Y.cell(j - 1) + Y.cell(j));
    const double dyf = Y.face(j);
    for (int i = 0; i < m.nvx(); ++i) {
      const double dxi = X.cell(i);
      const double ge = 0.5, gw = 0.5;  // transported v at the corners: the plain mean
      const double vn = 0.5 * (V(i, j) + V(i, j + 1));
      const double vs = 0.5 * (V(i, j - 1) + V(i, j));
      const double ve = ge * V(i, j) + (1.0 - ge) * V(i + 1, j);
      const double vw = gw * V(i, j) + (1.0 - gw) * V(i - 1, j);
      const double ue = wb * U(i + 1, j - 1) + (1.0 - wb) * U(i + 1, j);
      const double uw = wb * U(i, j - 1) + (1.0 - wb) * U(i, j);
      nv[m.v_index(i, j)] = (ue * ve - uw * vw) / dxi + (vn * vn - vs * vs) / dyf;
    }
  }
}

}  // namespace partita::ns2d
