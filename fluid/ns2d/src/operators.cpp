#include "partita/ns2d/operators.hpp"

#include <vector>

namespace partita::ns2d {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

int wrap(int i, int n) { return (i % n + n) % n; }

// Velocity Laplacian for u (x-faces) with the ghost rules of the header.
void laplacian_u(const MacLayout& m, Triplets& t, Vec& b) {
  const auto& g = m.grid();
  const auto& bc = m.bc();
  const double ax = 1.0 / (g.dx() * g.dx());
  const double ay = 1.0 / (g.dy() * g.dy());
  const int nx = m.nx();
  const int ny = m.ny();
  const bool px = bc.periodic_x();
  const bool py = bc.periodic_y();
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      if (m.u_dirichlet(i)) continue;
      const int r = m.u_index(i, j);
      double diag = 0.0;
      // x direction
      if (px) {
        t.emplace_back(r, m.u_index(wrap(i - 1, nx), j), ax);
        t.emplace_back(r, m.u_index(wrap(i + 1, nx), j), ax);
      } else if (i == nx) {  // outflow face: mirrored ghost u_{nx+1} = u_{nx-1}
        t.emplace_back(r, m.u_index(i - 1, j), 2.0 * ax);
      } else {
        t.emplace_back(r, m.u_index(i - 1, j), ax);
        t.emplace_back(r, m.u_index(i + 1, j), ax);
      }
      diag -= 2.0 * ax;
      // y direction
      diag -= 2.0 * ay;
      if (py) {
        t.emplace_back(r, m.u_index(i, wrap(j - 1, ny)), ay);
        t.emplace_back(r, m.u_index(i, wrap(j + 1, ny)), ay);
      } else {
        if (j > 0) {
          t.emplace_back(r, m.u_index(i, j - 1), ay);
        } else {  // south wall ghost 2 U_s - u_0
          diag -= ay;
          b[r] += 2.0 * ay * bc.wall_speed[static_cast<std::size_t>(Side::south)];
        }
        if (j < ny - 1) {
          t.emplace_back(r, m.u_index(i, j + 1), ay);
        } else {
          diag -= ay;
          b[r] += 2.0 * ay * bc.wall_speed[static_cast<std::size_t>(Side::north)];
        }
      }
      t.emplace_back(r, r, diag);
    }
  }
}

void laplacian_v(const MacLayout& m, Triplets& t, Vec& b) {
  const auto& g = m.grid();
  const auto& bc = m.bc();
  const double ax = 1.0 / (g.dx() * g.dx());
  const double ay = 1.0 / (g.dy() * g.dy());
  const int nx = m.nx();
  const int ny = m.ny();
  const bool px = bc.periodic_x();
  const bool py = bc.periodic_y();
  for (int j = 0; j < m.nvy(); ++j) {
    if (m.v_dirichlet(j)) continue;
    for (int i = 0; i < nx; ++i) {
      const int r = m.v_index(i, j);
      double diag = -2.0 * ax - 2.0 * ay;
      if (py) {
        t.emplace_back(r, m.v_index(i, wrap(j - 1, ny)), ay);
        t.emplace_back(r, m.v_index(i, wrap(j + 1, ny)), ay);
      } else {
        t.emplace_back(r, m.v_index(i, j - 1), ay);
        t.emplace_back(r, m.v_index(i, j + 1), ay);
      }
      if (px) {
        t.emplace_back(r, m.v_index(wrap(i - 1, nx), j), ax);
        t.emplace_back(r, m.v_index(wrap(i + 1, nx), j), ax);
      } else {
        if (i > 0) {
          t.emplace_back(r, m.v_index(i - 1, j), ax);
        } else {  // west wall or inflow: ghost 2 V_w - v_0 (V_w = 0 on an inflow)
          diag -= ax;
          if (bc[Side::west] == BoundaryKind::wall) {
            b[r] += 2.0 * ax * bc.wall_speed[static_cast<std::size_t>(Side::west)];
          }
        }
        if (i < nx - 1) {
          t.emplace_back(r, m.v_index(i + 1, j), ax);
        } else if (bc[Side::east] == BoundaryKind::outflow) {
          diag += ax;  // dv/dx = 0: ghost v_nx = v_{nx-1}
        } else {
          diag -= ax;
          b[r] += 2.0 * ax * bc.wall_speed[static_cast<std::size_t>(Side::east)];
        }
      }
      t.emplace_back(r, r, diag);
    }
  }
}

}  // namespace

Operators build_operators(const MacLayout& m) {
  m.grid().require_uniform("the MAC operators");
  const int nx = m.nx();
  const int ny = m.ny();
  const double hx = m.grid().dx();
  const double hy = m.grid().dy();
  const bool px = m.bc().periodic_x();
  const bool py = m.bc().periodic_y();
  Operators op;

  Triplets t;
  op.bc_u = Vec::Zero(m.n_u());
  laplacian_u(m, t, op.bc_u);
  op.lap_u.resize(m.n_u(), m.n_u());
  op.lap_u.setFromTriplets(t.begin(), t.end());
  t.clear();
  op.bc_v = Vec::Zero(m.n_v());
  laplacian_v(m, t, op.bc_v);
  op.lap_v.resize(m.n_v(), m.n_v());
  op.lap_v.setFromTriplets(t.begin(), t.end());

  // Divergence.
  Triplets du, dv;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int c = m.p_index(i, j);
      du.emplace_back(c, m.u_index(i, j), -1.0 / hx);
      du.emplace_back(c, m.u_index(px ? wrap(i + 1, nx) : i + 1, j), 1.0 / hx);
      dv.emplace_back(c, m.v_index(i, j), -1.0 / hy);
      dv.emplace_back(c, m.v_index(i, py ? wrap(j + 1, ny) : j + 1), 1.0 / hy);
    }
  }
  op.div_u.resize(m.n_p(), m.n_u());
  op.div_u.setFromTriplets(du.begin(), du.end());
  op.div_v.resize(m.n_p(), m.n_v());
  op.div_v.setFromTriplets(dv.begin(), dv.end());

  // Gradient.
  Triplets gx, gy;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      if (m.u_dirichlet(i)) continue;
      const int r = m.u_index(i, j);
      if (px) {
        gx.emplace_back(r, m.p_index(i, j), 1.0 / hx);
        gx.emplace_back(r, m.p_index(wrap(i - 1, nx), j), -1.0 / hx);
      } else if (i == nx) {  // outflow: p = 0 on the face
        gx.emplace_back(r, m.p_index(i - 1, j), -2.0 / hx);
      } else {
        gx.emplace_back(r, m.p_index(i, j), 1.0 / hx);
        gx.emplace_back(r, m.p_index(i - 1, j), -1.0 / hx);
      }
    }
  }
  for (int j = 0; j < m.nvy(); ++j) {
    if (m.v_dirichlet(j)) continue;
    for (int i = 0; i < nx; ++i) {
      const int r = m.v_index(i, j);
      gy.emplace_back(r, m.p_index(i, py ? wrap(j, ny) : j), 1.0 / hy);
      gy.emplace_back(r, m.p_index(i, py ? wrap(j - 1, ny) : j - 1), -1.0 / hy);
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
