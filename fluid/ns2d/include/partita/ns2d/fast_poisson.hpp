#pragma once
// FastPressureSolver: the same discrete system A phi = r as PressureSolver (A = D G, the MAC
// pressure operator of operators.hpp, with its boundary conditions), solved by a transform
// along one direction of uniform spacing and one tridiagonal solve per wavenumber along the
// other (which may be stretched). No factorization of the 2D matrix: O(N log n) per solve.
//
// Separation. On a tensor-product grid A = I_y (x) A_x + A_y (x) I_x exactly: the x part of row
// (i,j) is (1/dx_i)[(p_{i+1}-p_i)/dxf_{i+1} - (p_i-p_{i-1})/dxf_i], independent of j. Along
// the transform direction t (spacing h, n cells) the 1D operator A_t is diagonalized by a basis
// phi_k; writing p = sum_k phi_k p^_k turns A p = r into one system per wavenumber k along the
// other direction o (m cells, widths c_j):
//     (A_o + lambda_k I) p^_k = r^_k,   A_o = C^-1 T_o, C = diag(c_j), T_o symmetric tridiagonal,
// solved as the symmetric, diagonally dominant -(T_o + lambda_k C) p^_k = -C r^_k (Thomas
// algorithm, pivots computed once per grid; Sherman-Morrison for the two corners when o is
// periodic).
//
// Eigenvalues of the uniform 1D stencil (p_{j-1} - 2 p_j + p_{j+1})/h^2, j = 0..n-1, with the
// ghosts the operators use (operators.hpp). For phi_j = cos(theta (j + 1/2)) the interior rows
// give (2 cos(theta) - 2)/h^2 phi_j, i.e.
//     lambda(theta) = -(4/h^2) sin^2(theta/2),
// and the boundary rows fix theta:
//   * Neumann both ends (wall, inflow: the face velocity is prescribed, so no gradient row;
//     ghost p_{-1} = p_0, p_n = p_{n-1}): p_{-1} = p_0 holds for every theta; p_n = p_{n-1}
//     needs sin(theta n) sin(theta/2) = 0, theta_k = pi k/n, k = 0..n-1 (DCT-II basis,
//     cos(pi k (j+1/2)/n); lambda_0 = 0).
//   * Neumann west, outflow east (p = 0 on the outflow face, half a cell beyond the last centre:
//     ghost p_n = -p_{n-1}, so the last row is (p_{n-2} - 3 p_{n-1})/h^2): needs
//     cos(theta (n+1/2)) + cos(theta (n-1/2)) = 2 cos(theta n) cos(theta/2) = 0,
//     theta_k = pi (2k+1)/(2n), k = 0..n-1 (DCT-IV basis cos(pi (2k+1)(2j+1)/(4n)); no zero).
//   * Periodic: phi_j = exp(2 pi i k j/n), lambda_k = -(4/h^2) sin^2(pi k/n), k = 0..n-1 (real
//     FFT; the real and imaginary parts of each wavenumber are two real unknowns with the same
//     lambda).
// The transforms are O(n log n) with Eigen's FFT module (kissfft): the DCT-II by Makhoul's
// n-point real FFT of the even/odd-reordered sequence with the twiddle exp(-i pi k/(2n))
// (Makhoul 1980, doi:10.1109/TASSP.1980.1163351), the DCT-IV by an n/2-point complex FFT with
// pre- and post-twiddles (n even; odd n uses a zero-padded 2n-point complex FFT), which is its
// own inverse up to 2/n.
//
// Singular case (no outflow: closed box, periodic): lambda_0 = 0 along t and A_o singular, so
// the k = 0 system has the constant null space. The result is PressureSolver's exactly: its
// pinned system (phi_0 = 0, equation 0 dropped) is A phi = r' with r' = r - (sum W_c r / W_c0)
// e_0 (r' is compatible, sum W_c r' = 0, so the dropped row holds), and phi_0 = 0. So r is
// replaced by r', the k = 0 system is solved with p^_0[0] = 0 (its rows 1..m-1 are then a
// nonsingular tridiagonal system; row 0 follows from compatibility), and phi(cell 0) is
// subtracted from phi at the end (the null space is the constants).
//
// Which direction: the uniform one; when both are, the one whose cell count has the smaller
// largest prime factor (kissfft has fast radix 2-5 butterflies, a prime p costs O(p) per element:
// ny = 164 = 4 x 41 makes the transform several times slower, BENCHMARKS.md), x on a tie (its
// rows are contiguous; transforming y transposes). The constructor refuses (partita::Error
// naming the grid) when neither direction is uniform.
#include <memory>
#include <string>

#include "partita/ns2d/linear_solvers.hpp"

namespace partita::ns2d {

class FastPressureSolver final : public PressureSolverInterface {
 public:
  enum class Direction { automatic, x, y };  // the transformed direction
  explicit FastPressureSolver(const MacLayout& layout, Direction d = Direction::automatic);
  ~FastPressureSolver() override;
  FastPressureSolver(const FastPressureSolver&) = delete;
  FastPressureSolver& operator=(const FastPressureSolver&) = delete;

  // Solves A phi = rhs. Throws NumericalError on a non-finite result. Uses the solver's own
  // work arrays and FFT plans: one solve at a time per object (not reentrant).
  void solve(const Vec& rhs, Vec& phi) const override;
  double factorize_seconds() const override { return setup_seconds_; }
  bool transforms_x() const;
  // Bytes of the arrays kept between solves (pivots, Sherman-Morrison vectors, work arrays).
  std::size_t memory_bytes() const;
  // Empty when the fast solver applies to this layout with `d`, else why not and what to change.
  static std::string unsuitable(const MacLayout& layout, Direction d = Direction::automatic);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double setup_seconds_ = 0.0;
};

}  // namespace partita::ns2d
