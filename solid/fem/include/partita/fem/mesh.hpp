#pragma once
// The mesh lives in partita_mesh (mesh/, namespace partita::mesh) so that partita-fluid2d reads
// the same files without linking the solid (docs/DESIGN_mesh.md); the FE code keeps its names.
#include "partita/mesh/mesh.hpp"

namespace partita::fem {
using mesh::ElementBlock;
using mesh::ElementType;
using mesh::Mesh;
using mesh::PhysicalGroup;
using mesh::element_dim;
using mesh::element_name;
using mesh::element_type_from_gmsh;
using mesh::gmsh_type_number;
using mesh::nodes_per_element;
}  // namespace partita::fem
