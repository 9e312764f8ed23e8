#pragma once
// HRZ-lumped nodal volumes (Hinton, Rock & Zienkiewicz 1976, doi:10.1002/eqe.4290040305): per
// element, the diagonal of the unit-density consistent mass M_aa = int N_a^2 dV scaled so that
// it sums to the element's volume V = int dV, w_a = M_aa V / sum_c M_cc, with the mass rule
// (degree 2p, element.hpp). Positive at every node of every element type (tri6: corners A/19,
// midsides 16 A/57); equals int N_a dV for linear elements and quad9.
//
// One implementation for both sides of an immersed (IFEM) coupling: partita-solid's
// Model::lumped_volumes() (the `weight` it declares) and partita-fluid2d's volume points of a
// gmsh surface group, which must be the same numbers because the coupler has no mapping yet.
#include <cstddef>
#include <vector>

#include "partita/mesh/mesh.hpp"

namespace partita::mesh {

// One element: X holds its nodes' reference coordinates, node-major with `dim` (2 or 3) per
// node (x0 y0 x1 y1 ...); w receives nodes_per_element(type) weights (m^2 in 2D). The element
// must be of the spatial dimension (a surface in 2D, a volume in 3D). Throws partita::Error
// naming `element_id` when it is degenerate (det dX/dxi = 0 at a quadrature point).
void element_lumped_volumes(ElementType type, const double* X, int dim, std::size_t element_id,
                            double* w);

// Summed over the elements of `group` (in block order, as Model::add_region takes them): one
// weight per mesh node (mesh.nodes.size(), m^2 in 2D), 0 at nodes off the group.
std::vector<double> lumped_volumes(const Mesh& mesh, const PhysicalGroup& group);

}  // namespace partita::mesh
