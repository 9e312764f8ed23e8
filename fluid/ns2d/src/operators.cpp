#include "partita/ns2d/operators.hpp"

#include <vector>

namespace partita::ns2d {

Widths::Widths(const Grid& g, bool along_x, bool periodic)
    : n_(along_x ? g.nx() : g.ny()), periodic_(periodic) {
  w_.resize(static_cast<std::size_t>(n_) + 2);
  for (int i = 0; i < n_; ++i) w_[static_cast<std::size_t>(i) + 1] = along_x ? g.hx(i) : g.hy(i);
  w_.front() = periodic ? w_[static_cast<std::size_t>(n_)] : w_[1];
  w_.back() = periodic ? w_[1] : w_[static_cast<std::size_t>(n_)];
}

double Widths::cell(int i) const { return w_[static_cast<std::size_t>(i + 1)]; }

namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

int wrap(int i, int n) { return (i % n + n) % n; }

// Tangential speed of a side: the wall's sliding speed, zero on an inflow or a pressure inlet.
double tangential(const BoundaryConditions& bc, Side s) {
  return bc[s] == BoundaryKind::wall ? bc.wall_speed[static_cast<std::size_t>(s)] : 0.0;
}

// Velocity Laplacian for u (x-faces), flux form, with the ghost rules of the header.
void laplacian_u(const MacLayout& m, const Widths& X, const Widths& Y, Triplets& t, Vec& b) {
  const auto& bc = m.bc();
  const int nx = m.nx();
  const int ny = m.ny();
  const bool px = bc.periodic_x();
  const bool py = bc.periodic_y();
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      if (m.u_dirichlet(i)) continue;
      const int r = m.u_index(i, j);
      double diag = 0.0;
      // x direction: fluxes through the centres of cells i-1 and i, over dxf_i.
      const double cw = 1.0 / (X.cell(i - 1) * X.face(i));
      const double ce = 1.0 / (X.cell(i) * X.face(i));
      if (px) {
        t.emplace_back(r, m.u_index(wrap(i - 1, nx), j), cw);
        t.emplace_back(r, m.u_index(wrap(i + 1, nx), j), ce);
      } else if (i == nx) {  // outflow face: mirrored ghost u_{nx+1} = u_{nx-1}
        t.emplace_back(r, m.u_index(i - 1, j), cw + ce);
      } else if (i == 0) {  // pressure-inlet face: mirrored ghost u_{-1} = u_1
        t.emplace_back(r, m.u_index(i + 1, j), cw + ce);
      } else {
        t.emplace_back(r, m.u_index(i - 1, j), cw);
        t.emplace_back(r, m.u_index(i + 1, j), ce);
      }
      diag -= cw + ce;
      // y direction: fluxes through the cell corners yf_j and yf_{j+1}, over dy_j.
      const double cs = 1.0 / (Y.face(j) * Y.cell(j));
      const double cn = 1.0 / (Y.face(j + 1) * Y.cell(j));
      diag -= cs + cn;
      if (py) {
        t.emplace_back(r, m.u_index(i, wrap(j - 1, ny)), cs);
        t.emplace_back(r, m.u_index(i, wrap(j + 1, ny)), cn);
      } else {
        if (j > 0) {
          t.emplace_back(r, m.u_index(i, j - 1), cs);
        } else {  // south wall ghost 2 U_s - u_0 at the mirrored centre
          diag -= cs;
          b[r] += 2.0 * cs * tangential(bc, Side::south);
        }
        if (j < ny - 1) {
          t.emplace_back(r, m.u_index(i, j + 1), cn);
        } else {
          diag -= cn;
          b[r] += 2.0 * cn * tangential(bc, Side::north);
        }
      }
      t.emplace_back(r, r, diag);
    }
  }
}

void laplacian_v(const MacLayout& m, const Widths& X, const Widths& Y, Triplets& t, Vec& b) {
  const auto& bc = m.bc();
  const int nx = m.nx();
  const int ny = m.ny();
  const bool px = bc.periodic_x();
  const bool py = bc.periodic_y();
  for (int j = 0; j < m.nvy(); ++j) {
    if (m.v_dirichlet(j)) continue;
    for (int i = 0; i < nx; ++i) {
      const int r = m.v_index(i, j);
      const double cs = 1.0 / (Y.cell(j - 1) * Y.face(j));
      const double cn = 1.0 / (Y.cell(j) * Y.face(j));
      const double cw = 1.0 / (X.face(i) * X.cell(i));
      const double ce = 1.0 / (X.face(i + 1) * X.cell(i));
      double diag = -cs - cn - cw - ce;
      if (py) {
        t.emplace_back(r, m.v_index(i, wrap(j - 1, ny)), cs);
        t.emplace_back(r, m.v_index(i, wrap(j + 1, ny)), cn);
      } else {
        t.emplace_back(r, m.v_index(i, j - 1), cs);
        t.emplace_back(r, m.v_index(i, j + 1), cn);
      }
      if (px) {
        t.emplace_back(r, m.v_index(wrap(i - 1, nx), j), cw);
        t.emplace_back(r, m.v_index(wrap(i + 1, nx), j), ce);
      } else {
        if (i > 0) {
          t.emplace_back(r, m.v_index(i - 1, j), cw);
        } else {  // west wall or inflow: ghost 2 V_w - v_0 (V_w = 0 on an inflow)
          diag -= cw;
          b[r] += 2.0 * cw * tangential(bc, Side::west);
        }
        if (i < nx - 1) {
          t.emplace_back(r, m.v_index(i + 1, j), ce);
        } else if (bc[Side::east] == BoundaryKind::outflow) {
          diag += ce;  // dv/dx = 0: ghost v_nx = v_{nx-1}, no flux
        } else {
          diag -= ce;
          b[r] += 2.0 * ce * tangential(bc, Side::east);
        }
      }
      t.emplace_back(r, r, diag);
    }
  }
}

}  // namespace

Operators build_operators(const MacLayout& m) {
  const int nx = m.nx();
  const int ny = m.ny();
  const bool px = m.bc().periodic_x();
  const bool py = m.bc().periodic_y();
  const Widths X(m.grid(), true, px);
  const Widths Y(m.grid(), false, py);
  const bool outflow = m.bc()[Side::east] == BoundaryKind::outflow;
  const bool inlet = m.bc().pressure_inlet();
  Operators op;

  // Control volumes.
  op.vol_u.resize(m.n_u());
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      const double wx = (outflow && i == nx)  ? 0.5 * X.cell(nx - 1)
                        : (inlet && i == 0) ? 0.5 * X.cell(0)
                                            : X.face(i);
      op.vol_u[m.u_index(i, j)] = wx * Y.cell(j);
    }
  }
  op.vol_v.resize(m.n_v());
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) op.vol_v[m.v_index(i, j)] = X.cell(i) * Y.face(j);
  }
  op.vol_p.resize(m.n_p());
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) op.vol_p[m.p_index(i, j)] = X.cell(i) * Y.cell(j);
  }

  Triplets t;
  op.bc_u = Vec::Zero(m.n_u());
  laplacian_u(m, X, Y, t, op.bc_u);
  op.lap_u.resize(m.n_u(), m.n_u());
  op.lap_u.setFromTriplets(t.begin(), t.end());
  t.clear();
  op.bc_v = Vec::Zero(m.n_v());
  laplacian_v(m, X, Y, t, op.bc_v);
  op.lap_v.resize(m.n_v(), m.n_v());
  op.lap_v.setFromTriplets(t.begin(), t.end());

  // Divergence.
  Triplets du, dv;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int c = m.p_index(i, j);
      const double ax = 1.0 / X.cell(i);
      const double ay = 1.0 / Y.cell(j);
      du.emplace_back(c, m.u_index(i, j), -ax);
      du.emplace_back(c, m.u_index(px ? wrap(i + 1, nx) : i + 1, j), ax);
      dv.emplace_back(c, m.v_index(i, j), -ay);
      dv.emplace_back(c, m.v_index(i, py ? wrap(j + 1, ny) : j + 1), ay);
    }
  }
  op.div_u.resize(m.n_p(), m.n_u());
  op.div_u.setFromTriplets(du.begin(), du.end());
  op.div_v.resize(m.n_p(), m.n_v());
  op.div_v.setFromTriplets(dv.begin(), dv.end());

  // Gradient, G = -W_f^{-1} D^T W_c on the free faces.
  Triplets gx, gy;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      if (m.u_dirichlet(i)) continue;
      const int r = m.u_index(i, j);
      if (px) {
        const double a = 1.0 / X.face(i);
        gx.emplace_back(r, m.p_index(i, j), a);
        gx.emplace_back(r, m.p_index(wrap(i - 1, nx), j), -a);
      } else if (i == nx) {  // outflow: p = 0 on the face, half a cell beyond the centre
        gx.emplace_back(r, m.p_index(i - 1, j), -2.0 / X.cell(nx - 1));
      } else if (i == 0) {  // pressure inlet: p_in on the face (its part: inlet_gradient)
        gx.emplace_back(r, m.p_index(0, j), 2.0 / X.cell(0));
      } else {
        const double a = 1.0 / X.face(i);
        gx.emplace_back(r, m.p_index(i, j), a);
        gx.emplace_back(r, m.p_index(i - 1, j), -a);
      }
    }
  }
  for (int j = 0; j < m.nvy(); ++j) {
    if (m.v_dirichlet(j)) continue;
    const double a = 1.0 / Y.face(j);
    for (int i = 0; i < nx; ++i) {
      const int r = m.v_index(i, j);
      gy.emplace_back(r, m.p_index(i, py ? wrap(j, ny) : j), a);
      gy.emplace_back(r, m.p_index(i, py ? wrap(j - 1, ny) : j - 1), -a);
    }
  }
  op.grad_x.resize(m.n_u(), m.n_p());
  op.grad_x.setFromTriplets(gx.begin(), gx.end());
  op.grad_y.resize(m.n_v(), m.n_p());
  op.grad_y.setFromTriplets(gy.begin(), gy.end());

  op.pressure = SpMat(op.div_u * op.grad_x) + SpMat(op.div_v * op.grad_y);
  op.pressure.prune(0.0);
  return op;
}

Vec inlet_gradient(const MacLayout& m, double p_in) {
  Vec g = Vec::Zero(m.n_u());
  if (!m.bc().pressure_inlet()) return g;
  const double a = -2.0 * p_in / m.grid().hx(0);
  for (int j = 0; j < m.ny(); ++j) g[m.u_index(0, j)] = a;
  return g;
}

void apply_dirichlet(const MacLayout& m, double t, Vec& u, Vec& v) {
  for (int j = 0; j < m.ny(); ++j) {
    for (int i : {0, m.nux() - 1}) {
      if (m.u_dirichlet(i)) u[m.u_index(i, j)] = m.u_boundary(i, j, t);
    }
  }
  for (int j : {0, m.nvy() - 1}) {
    if (!m.v_dirichlet(j)) continue;
    for (int i = 0; i < m.nx(); ++i) v[m.v_index(i, j)] = m.v_boundary(i, j, t);
  }
}

}  // namespace partita::ns2d
