#pragma once
// Second-order finite-volume operators on the MAC grid, as sparse matrices acting on the stored
// face vectors (see grid.hpp). Built once per grid; spacings may vary (tensor-product grid).
//
// Notation along x (y alike): cell widths dx_i = xf_{i+1} - xf_i; the distance between the
// centres either side of x-face i is dxf_i = (dx_{i-1} + dx_i)/2. Ghost cells beyond a wall,
// an inflow or an outflow mirror the last cell (width dx_0 or dx_{nx-1}); periodic ones wrap.
// Control volumes: cell dx_i dy_j; x-face dxf_i dy_j (half, dx_{nx-1}/2 dy_j, on an outflow
// face); y-face dx_i dyf_j.
//
//   Laplacian L_u, L_v (1/m^2): flux form, e.g. for u at x-face (i,j)
//       [(u_{i+1}-u_i)/dx_i - (u_i-u_{i-1})/dx_{i-1}] / dxf_i
//     + [(u_{j+1}-u_j)/dyf_{j+1} - (u_j-u_{j-1})/dyf_j] / dy_j,
//     boundary faces with a prescribed value have an empty row. Tangential no-slip: the wall
//     flux is (u_0 - U_wall)/(dy_0/2) (the ghost 2 U_wall - u_0 at the mirrored centre); outflow
//     uses du/dn = 0 through a mirrored ghost, u_{nx+1} = u_{nx-1}. Ghost contributions of wall
//     speeds go to b_u, b_v: (L u)_exact = L_u u + b_u. Weighted by the control volumes, L_u and
//     L_v are symmetric (tested). The truncation error is O(h^2) where the spacing varies
//     smoothly (|dx_i - dx_{i-1}| = O(h^2)); at a fixed growth ratio q it is O((q-1) h) locally.
//   Divergence D (1/m): cell (i,j) -> (u_{i+1,j}-u_{i,j})/dx_i + (v_{i,j+1}-v_{i,j})/dy_j.
//   Gradient G (1/m): x-face -> (p_i - p_{i-1})/dxf_i; empty rows at prescribed faces (their
//     velocity is not corrected, i.e. dp/dn = 0 there); at the outflow face the pressure p = 0
//     sits half a cell beyond the last centre: (0 - p_{nx-1})/(dx_{nx-1}/2). A pressure inlet
//     (west) mirrors this: the face is free, with a half volume dx_0/2 dy_j, the ghost
//     u_{-1} = u_1 in L_u, and G = (p_0 - p_in)/(dx_0/2); the p_in part is not in G but in
//     inlet_gradient(), so that D G stays the homogeneous (Dirichlet) pressure operator.
//     G = -W_f^{-1} D^T W_c (W_f, W_c the face and cell volumes), the discrete adjoint.
//   Pressure Laplacian A = D G (n_p x n_p): W_c A is symmetric negative semi-definite; singular
//     (constant null space) unless there is an outflow or a pressure-inlet side.
#include <Eigen/Sparse>

#include "partita/ns2d/grid.hpp"

namespace partita::ns2d {

using SpMat = Eigen::SparseMatrix<double>;
using Vec = Eigen::VectorXd;

// Cell widths along one direction with one ghost each side: mirrored, or wrapped if periodic.
class Widths {
 public:
  Widths(const Grid& g, bool along_x, bool periodic);
  double cell(int i) const;  // width of cell i, i = -1..n, m
  double face(int i) const { return 0.5 * (cell(i - 1) + cell(i)); }  // centre distance, m
  int n() const { return n_; }

 private:
  std::vector<double> w_;
  int n_;
  bool periodic_;
};

struct Operators {
  SpMat lap_u, lap_v;         // n_u x n_u, n_v x n_v
  Vec bc_u, bc_v;             // ghost contributions of the wall speeds to L u, 1/(m s)
  SpMat div_u, div_v;         // n_p x n_u, n_p x n_v
  SpMat grad_x, grad_y;       // n_u x n_p, n_v x n_p
  SpMat pressure;             // D G, n_p x n_p
  Vec vol_u, vol_v, vol_p;    // control volumes of x-faces, y-faces, cells, m^2 (per depth)
};

Operators build_operators(const MacLayout& layout);

// Explicit convection N(u) = div(u u) in conservative (divergence) form on the MAC grid
// (Harlow & Welch 1965; Morinishi et al. 1998, doi:10.1006/jcph.1998.5962, "Div." scheme).
// On varying spacing: the transporting velocity through a side of a momentum control volume is
// the width-weighted mean over that side (so the volume's mass fluxes sum to the divergences
// of its cells), the transported velocity the plain mean of the two neighbours; the operator
// is then skew-symmetric in the volume weights for a solenoidal field (Verstappen & Veldman
// 2003, doi:10.1016/S0021-9991(03)00126-8), kinetic energy is conserved up to the boundary
// fluxes, and it is the uniform scheme wherever the spacing is uniform. The outflow face's
// half volume takes the boundary flux u_nx u_nx. Ghost values follow the boundary conditions
// at time t. Rows of prescribed faces are zero. Units m/s^2.
void convection(const MacLayout& layout, const Vec& u, const Vec& v, double t, Vec& nu, Vec& nv);

// The part of the pressure gradient G p that the inlet pressure p_in (kinematic, m^2/s^2) gives
// on the pressure-inlet faces, -p_in/(dx_0/2) (1/m * m^2/s^2): the full gradient is
// G p + inlet_gradient(m, p_in). Zero without a pressure inlet.
Vec inlet_gradient(const MacLayout& layout, double p_in);

// Values of every stored face at time t for prescribed faces; others untouched.
void apply_dirichlet(const MacLayout& layout, double t, Vec& u, Vec& v);

}  // namespace partita::ns2d
