#pragma once
// read_mesh lives in partita_mesh (mesh/include/partita/mesh/reader.hpp); see fem/mesh.hpp.
#include "partita/fem/mesh.hpp"
#include "partita/mesh/reader.hpp"

namespace partita::fem {
using mesh::CellShape;
using mesh::MeshSource;
using mesh::MeshTooLarge;
using mesh::SecondOrder;
using mesh::gmsh_reference_nodes;
using mesh::read_mesh;
}  // namespace partita::fem
