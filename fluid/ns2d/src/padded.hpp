// Face arrays with one ghost layer and the convection term built on them, shared by the explicit
// convection N(u) (convection.cpp) and its linearization about an advecting field
// (implicit_convection.cpp). One template gives both, so that the linearized operator applied to
// the advecting field itself is the explicit term to round-off, boundary rows included.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "partita/common/error.hpp"
#include "partita/ns2d/operators.hpp"

namespace partita::ns2d::detail {

// A face array with one ghost layer on every side: (i, j) for i in [-1, n1], j in [-1, n2].
template <class T>
class Padded {
 public:
  Padded(int n1, int n2) : n1_(n1), n2_(n2), d_(static_cast<std::size_t>((n1 + 2) * (n2 + 2))) {}
  T& operator()(int i, int j) { return d_[idx(i, j)]; }
  const T& operator()(int i, int j) const { return d_[idx(i, j)]; }
  int n1() const { return n1_; }
  int n2() const { return n2_; }

 private:
  std::size_t idx(int i, int j) const {
    return static_cast<std::size_t>((i + 1) + (n1_ + 2) * (j + 1));
  }
  int n1_, n2_;
  std::vector<T> d_;
};

// An affine combination c + sum_k w_k x[idx_k] of the unknown face values x: what a transported
// value (a face, a ghost, a mean of two) is in terms of the unknowns. At most kTerms distinct
// unknowns (a row of the convection operator has at most nine).
class Affine {
 public:
  static constexpr int kTerms = 16;
  Affine() = default;
  explicit Affine(double c) : c_(c) {}
  static Affine unknown(int index) {
    Affine a;
    a.n_ = 1;
    a.idx_[0] = index;
    a.w_[0] = 1.0;
    return a;
  }
  double constant() const { return c_; }
  int terms() const { return n_; }
  int index(int k) const { return idx_[static_cast<std::size_t>(k)]; }
  double weight(int k) const { return w_[static_cast<std::size_t>(k)]; }

  Affine& operator+=(const Affine& o) {
    c_ += o.c_;
    for (int k = 0; k < o.n_; ++k) add(o.idx_[static_cast<std::size_t>(k)], o.w_[static_cast<std::size_t>(k)]);
    return *this;
  }
  Affine& operator*=(double s) {
    c_ *= s;
    for (int k = 0; k < n_; ++k) w_[static_cast<std::size_t>(k)] *= s;
    return *this;
  }
  friend Affine operator+(Affine a, const Affine& b) { return a += b; }
  friend Affine operator-(Affine a, const Affine& b) { return a += (-1.0) * b; }
  friend Affine operator*(double s, Affine a) { return a *= s; }
  friend Affine operator*(Affine a, double s) { return a *= s; }
  friend Affine operator/(Affine a, double s) { return a *= 1.0 / s; }
  friend Affine operator+(double c, Affine a) {
    a.c_ += c;
    return a;
  }
  friend Affine operator-(double c, const Affine& a) { return c + (-1.0) * a; }

 private:
  void add(int index, double w) {
    for (int k = 0; k < n_; ++k) {
      if (idx_[static_cast<std::size_t>(k)] == index) {
        w_[static_cast<std::size_t>(k)] += w;
        return;
      }
    }
    if (n_ == kTerms) throw Error("ns2d: internal error, a convection row has too many terms");
    idx_[static_cast<std::size_t>(n_)] = index;
    w_[static_cast<std::size_t>(n_)] = w;
    ++n_;
  }
  double c_ = 0.0;
  int n_ = 0;
  std::array<int, kTerms> idx_{};
  std::array<double, kTerms> w_{};
};

inline double wall_speed(const BoundaryConditions& bc, Side s) {
  return bc[s] == BoundaryKind::wall ? bc.wall_speed[static_cast<std::size_t>(s)] : 0.0;
}

// The x-face values with their ghosts from the boundary conditions; `value(i, j)` gives the
// interior face (i, j).
template <class T, class Value>
Padded<T> pad_u(const MacLayout& m, Value value) {
  const auto& bc = m.bc();
  const int n1 = m.nux();
  const int n2 = m.nuy();
  Padded<T> a(n1, n2);
  for (int j = 0; j < n2; ++j) {
    for (int i = 0; i < n1; ++i) a(i, j) = value(i, j);
  }
  for (int j = 0; j < n2; ++j) {  // x ghosts (normal direction)
    if (bc.periodic_x()) {
      a(-1, j) = a(n1 - 1, j);
      a(n1, j) = a(0, j);
    } else {
      // Pressure inlet: du/dx = 0, the mirror; otherwise the face is prescribed and the
      // ghost extrapolates linearly.
      a(-1, j) = bc.pressure_inlet() ? a(1, j) : 2.0 * a(0, j) - a(1, j);
      a(n1, j) = bc[Side::east] == BoundaryKind::outflow ? a(n1 - 2, j)
                                                         : 2.0 * a(n1 - 1, j) - a(n1 - 2, j);
    }
  }
  for (int i = -1; i <= n1; ++i) {  // y ghosts (tangential): no slip 2 U_w - u
    if (bc.periodic_y()) {
      a(i, -1) = a(i, n2 - 1);
      a(i, n2) = a(i, 0);
    } else {
      a(i, -1) = 2.0 * wall_speed(bc, Side::south) - a(i, 0);
      a(i, n2) = 2.0 * wall_speed(bc, Side::north) - a(i, n2 - 1);
    }
  }
  return a;
}

// The y-face values with their ghosts.
template <class T, class Value>
Padded<T> pad_v(const MacLayout& m, Value value) {
  const auto& bc = m.bc();
  const int n1 = m.nvx();
  const int n2 = m.nvy();
  Padded<T> a(n1, n2);
  for (int j = 0; j < n2; ++j) {
    for (int i = 0; i < n1; ++i) a(i, j) = value(i, j);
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
      a(-1, j) = 2.0 * wall_speed(bc, Side::west) - a(0, j);
      a(n1, j) = bc[Side::east] == BoundaryKind::outflow
                     ? a(n1 - 1, j)
                     : 2.0 * wall_speed(bc, Side::east) - a(n1 - 1, j);
    }
  }
  return a;
}

// The fluxes of one control volume: the term is (a0 q0 - a1 q1)/lx + (a2 q2 - a3 q3)/ly, the
// advecting velocities a_k at the volume's east, west, north and south sides (x-flux of the
// outflow face: its own velocity), q_k the transported ones there, lx and ly the lengths.
template <class T>
struct FluxTerms {
  std::array<double, 4> a;
  std::array<T, 4> q;
  double lx, ly;
  T value() const { return (a[0] * q[0] - a[1] * q[1]) / lx + (a[2] * q[2] - a[3] * q[3]) / ly; }
};

// The convection term div(a q) of the transported velocity q by the advecting velocity a on the
// MAC control volumes, a bilinear form: B(u, u) is the explicit term N(u). `AU`, `AV` are the
// advecting faces, `QU`, `QV` the transported ones (double or Affine), both padded with their
// ghosts. `row_u(index, FluxTerms)` and `row_v(index, FluxTerms)` receive each free face's
// fluxes, in a fixed order (rows of x-faces by j then i, then the y-faces).
template <class T, class RowU, class RowV>
void convection_terms(const MacLayout& m, const Padded<double>& AU, const Padded<double>& AV,
                      const Padded<T>& QU, const Padded<T>& QV, RowU row_u, RowV row_v) {
  const Widths X(m.grid(), true, m.bc().periodic_x());
  const Widths Y(m.grid(), false, m.bc().periodic_y());
  const bool outflow = m.bc()[Side::east] == BoundaryKind::outflow;
  const bool inlet = m.bc().pressure_inlet();
  // u momentum on the control volume of x-face (i, j), [xc_{i-1}, xc_i] x [yf_j, yf_{j+1}]:
  // u u through the cell centres (the mean of two faces is exact there), u v through the
  // corners. The transporting v is the mean over the volume's top (bottom) side, weighted by
  // the cell widths, so the volume's mass fluxes sum to the divergences of cells i-1 and i;
  // the transported u is interpolated linearly in y (the plain mean). The v faces left/right
  // of x-face i are cells i-1 and i.
  for (int j = 0; j < m.nuy(); ++j) {
    const double dyj = Y.cell(j);
    for (int i = 0; i < m.nux(); ++i) {
      if (m.u_dirichlet(i)) continue;
      const double wl = X.cell(i - 1) / (X.cell(i - 1) + X.cell(i));
      const double vn = wl * AV(i - 1, j + 1) + (1.0 - wl) * AV(i, j + 1);
      const double vs = wl * AV(i - 1, j) + (1.0 - wl) * AV(i, j);
      const T qn = 0.5 * QU(i, j) + 0.5 * QU(i, j + 1);
      const T qs = 0.5 * QU(i, j) + 0.5 * QU(i, j - 1);
      const double aw = 0.5 * (AU(i - 1, j) + AU(i, j));
      const T qw = 0.5 * (QU(i - 1, j) + QU(i, j));
      // The outflow face's volume is the half cell [xc_{nx-1}, xf_nx]: the momentum leaves
      // through the boundary with the face's own velocity, u_nx u_nx. (The mirrored ghost
      // would make this term vanish while the u v term does not, so that the volume's
      // fluxes no longer sum to u div u = 0: an energy source u^2 du/dx at the boundary,
      // amplified by dx/dy, that made runs with long outflow cells blow up.)
      // The pressure-inlet face is the mirror: half cell [xf_0, xc_0], momentum entering
      // with the face's own velocity. Its top and bottom are carried by cell 0's own v (the
      // mean with the ghost -v_0 would be 0), so that the half volume's mass fluxes sum to
      // cell 0's divergence, as an interior volume's sum to its two cells'.
      if (i == 0 && inlet) {
        const double ae = 0.5 * (AU(i, j) + AU(i + 1, j));
        const T qe = 0.5 * (QU(i, j) + QU(i + 1, j));
        row_u(m.u_index(i, j), FluxTerms<T>{{ae, AU(i, j), AV(0, j + 1), AV(0, j)},
                                            {qe, QU(i, j), qn, qs}, 0.5 * X.cell(0), dyj});
      } else if (i == m.nx() && outflow) {
        row_u(m.u_index(i, j), FluxTerms<T>{{AU(i, j), aw, vn, vs}, {QU(i, j), qw, qn, qs},
                                            0.5 * X.cell(i - 1), dyj});
      } else {
        const double ae = 0.5 * (AU(i, j) + AU(i + 1, j));
        const T qe = 0.5 * (QU(i, j) + QU(i + 1, j));
        row_u(m.u_index(i, j), FluxTerms<T>{{ae, aw, vn, vs}, {qe, qw, qn, qs}, X.face(i), dyj});
      }
    }
  }
  // v momentum on the control volume of y-face (i, j), [xf_i, xf_{i+1}] x [yc_{j-1}, yc_j]:
  // the same construction with x and y exchanged. The u faces below/above are rows j-1, j.
  for (int j = 0; j < m.nvy(); ++j) {
    if (m.v_dirichlet(j)) continue;
    const double wb = Y.cell(j - 1) / (Y.cell(j - 1) + Y.cell(j));
    const double dyf = Y.face(j);
    for (int i = 0; i < m.nvx(); ++i) {
      const double ue = wb * AU(i + 1, j - 1) + (1.0 - wb) * AU(i + 1, j);
      const double uw = wb * AU(i, j - 1) + (1.0 - wb) * AU(i, j);
      const T qe = 0.5 * QV(i, j) + 0.5 * QV(i + 1, j);
      const T qw = 0.5 * QV(i, j) + 0.5 * QV(i - 1, j);
      const double an = 0.5 * (AV(i, j) + AV(i, j + 1));
      const double as = 0.5 * (AV(i, j - 1) + AV(i, j));
      const T qn = 0.5 * (QV(i, j) + QV(i, j + 1));
      const T qs = 0.5 * (QV(i, j - 1) + QV(i, j));
      row_v(m.v_index(i, j), FluxTerms<T>{{ue, uw, an, as}, {qe, qw, qn, qs}, X.cell(i), dyf});
    }
  }
}

}  // namespace partita::ns2d::detail
