#pragma once
// Lagrange shape functions on gmsh's reference elements and the Gauss rules that integrate them.
//
// Reference elements (gmsh convention): line [-1,1]; triangle {r,s >= 0, r+s <= 1}; quad
// [-1,1]^2; tetrahedron {r,s,t >= 0, r+s+t <= 1}; hexahedron [-1,1]^3. Node order as in mesh.hpp.
//
// Quadrature degree ("the right order", Hughes, The Finite Element Method, sec. 3.8): the
// stiffness rule integrates grad N . grad N exactly on affine elements, i.e. degree 2(p-1) on
// simplices and (p+1)^d Gauss points on quads and hexahedra (full integration, no hourglass
// modes; hex20 with 27 points as CalculiX's C3D20); the mass
// and body-force rule integrates N N exactly, degree 2p.
#include <array>
#include <vector>

#include "partita/mesh/mesh.hpp"

namespace partita::mesh {

struct QuadraturePoint {
  std::array<double, 3> xi;  // reference coordinates
  double weight;  // reference measure (line 2, triangle 1/2, quad 4, tet 1/6, hexahedron 8)
};

// A rule exact for polynomials of total degree <= `degree` (per direction on quads and lines).
const std::vector<QuadraturePoint>& quadrature(ElementType type, int degree);

enum class Integrand { stiffness, mass };
int quadrature_degree(ElementType type, Integrand what);

int reference_dim(ElementType type);
int polynomial_order(ElementType type);
std::vector<std::array<double, 3>> reference_nodes(ElementType type);

// N[a] and dN[a * reference_dim + k] = dN_a / dxi_k at xi.
void shape_functions(ElementType type, const std::array<double, 3>& xi, double* N, double* dN);

}  // namespace partita::mesh
