#pragma once
// Shape functions and quadrature live in partita_mesh (mesh/include/partita/mesh/element.hpp,
// with the HRZ lumping the fluid needs for its volume points); see fem/mesh.hpp.
#include "partita/fem/mesh.hpp"
#include "partita/mesh/element.hpp"

namespace partita::fem {
using mesh::Integrand;
using mesh::QuadraturePoint;
using mesh::polynomial_order;
using mesh::quadrature;
using mesh::quadrature_degree;
using mesh::reference_dim;
using mesh::reference_nodes;
using mesh::shape_functions;
}  // namespace partita::fem
