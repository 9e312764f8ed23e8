#pragma once
// Meshes from gmsh: a .geo file is meshed through gmsh's C++ API in the gmsh module
// (src/gmsh_module.cpp, libpartita_mesh_gmsh.so, loaded with dlopen on first use: the only
// translation unit that includes gmsh.h); an ASCII .msh file (MSH 2.2 or 4.1) is read by our
// own reader without gmsh (src/msh_reader.cpp); other .msh files go to gmsh.
//
// Usage:
//   MeshSource src{.file = "flag.geo", .size = 0.005, .order = 2, .cells = CellShape::quad};
//   Mesh mesh = read_mesh(src);
//
// A .geo file is meshed now: the size goes to the options Mesh.MeshSizeMax (and, as
// Mesh.MeshSizeMin, to half of it), and to the ONELAB parameter `Parameters/mesh_size`, so a
// .geo that says `DefineConstant[ h = {0.01, Name "Parameters/mesh_size"} ];` receives it (for
// structured, transfinite meshes). A .msh file is read as is (size, order, cells are ignored).
// Every physical group is read; the caller picks the ones named in its case file.
#include <array>
#include <filesystem>
#include <vector>

#include "partita/common/error.hpp"
#include "partita/mesh/mesh.hpp"

namespace partita::mesh {

// quad: quadrilaterals in 2D (recombined triangles), hexahedra in 3D (a structured .geo, or one
// that subdivides; an unstructured volume is refused, never meshed as tetrahedra instead).
enum class CellShape { simplex, quad };
enum class SecondOrder { complete, incomplete };  // quad9/tri6 vs quad8 (serendipity)

struct MeshSource {
  std::filesystem::path file;  // .geo or .msh
  double size = 0.0;           // m, characteristic element size; 0 keeps the .geo's own
  int order = 1;               // 1 or 2
  CellShape cells = CellShape::simplex;
  SecondOrder second_order = SecondOrder::complete;
  // A .geo meshed at `size` whose estimated element count (from its bounding box, before
  // meshing) is above this is refused with MeshTooLarge; 0: no limit.
  double max_elements = 0.0;
};

// The element estimate of a .geo at its size is over MeshSource::max_elements.
class MeshTooLarge : public Error {
 public:
  using Error::Error;
};

// Throws partita::Error on a missing file, a gmsh failure (with gmsh's last error), a gmsh
// module that cannot be loaded (PARTITA_GMSH_MODULE overrides its path, by default
// <executable dir>/../lib/libpartita_mesh_gmsh.so), or an element type we do not support.
Mesh read_mesh(const MeshSource& source);

}  // namespace partita::mesh

namespace partita::mesh {

// gmsh's own reference coordinates of the nodes of `type` (getElementProperties), to check
// that element.hpp numbers nodes the way gmsh does.
std::vector<std::array<double, 3>> gmsh_reference_nodes(ElementType type);

}  // namespace partita::mesh
