#pragma once
// Second-order finite-difference operators on the MAC grid, as sparse matrices acting on the
// stored face vectors (see grid.hpp). Built once per grid; all spacings uniform for now.
//
//   Laplacian L_u, L_v (1/m^2): five-point, boundary faces with a prescribed value have an
//     empty row. Tangential no-slip uses the ghost value u_g = 2 u_wall - u_1 (second order
//     globally, first order local truncation at the wall row); outflow uses du/dn = 0 through
//     a mirrored ghost, u_{n+1} = u_{n-1}. Ghost contributions of wall speeds go to b_u, b_v:
//     (L u)_exact = L_u u + b_u.
//   Divergence D (1/m): cell (i,j) -> (u_{i+1,j}-u_{i,j})/dx + (v_{i,j+1}-v_{i,j})/dy.
//   Gradient G (1/m): face -> difference of the two adjacent cell pressures; empty rows at
//     prescribed faces (their velocity is not corrected, i.e. dp/dn = 0 there); at the outflow
//     face the pressure p = 0 sits half a cell beyond the last centre: (0 - p_{nx-1})/(dx/2).
//   Pressure Laplacian A = D G (n_p x n_p): symmetric, negative semi-definite; singular (constant
//     null space) unless there is an outflow side.
#include <Eigen/Sparse>

#include "partita/ns2d/grid.hpp"

namespace partita::ns2d {

using SpMat = Eigen::SparseMatrix<double>;
using Vec = Eigen::VectorXd;

struct Operators {
  SpMat lap_u, lap_v;    // n_u x n_u, n_v x n_v
  Vec bc_u, bc_v;        // ghost contributions of the wall speeds to L u, 1/(m s)
  SpMat div_u, div_v;    // n_p x n_u, n_p x n_v
  SpMat grad_x, grad_y;  // n_u x n_p, n_v x n_p
  SpMat pressure;        // D G, n_p x n_p
};

Operators build_operators(const MacLayout& layout);

// Explicit convection N(u) = div(u u) in conservative (divergence) form on the MAC grid
// (Harlow & Welch 1965; Morinishi et al. 1998, doi:10.1006/jcph.1998.5962, "Div." scheme),
// second order on uniform grids. Ghost values follow the boundary conditions at time t.
// Rows of prescribed faces are zero. Units m/s^2.
void convection(const MacLayout& layout, const Vec& u, const Vec& v, double t, Vec& nu, Vec& nv);

// Values of every stored face at time t for prescribed faces; others untouched.
void apply_dirichlet(const MacLayout& layout, double t, Vec& u, Vec& v);

}  // namespace partita::ns2d
