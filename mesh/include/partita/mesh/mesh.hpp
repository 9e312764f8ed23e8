#pragma once
// The finite-element mesh as the solver sees it: reference coordinates of the nodes (m) and
// elements grouped by the physical groups of the gmsh model they came from.
//
// Node ordering inside an element follows gmsh (doc "Node ordering"): corners first, counter-
// clockwise, then edge nodes in the edge order 01, 12, 20 (triangles), 01, 12, 23, 30 (quads),
// 01, 12, 20, 30, 23, 31 (tetrahedra), 01, 03, 04, 12, 15, 23, 26, 37, 45, 47, 56, 67
// (hexahedra), then face nodes (hex27: faces 0321, 0154, 0473, 1265, 2376, 4567) and the volume
// node. element.hpp defines the shape
// functions in that same order; a test checks them against gmsh's own reference nodes.
#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace partita::mesh {

enum class ElementType {
  point1, line2, line3, tri3, tri6, quad4, quad8, quad9, tet4, tet10, hex8, hex20, hex27
};

// Human name ("tri6") and the gmsh element type number it corresponds to.
std::string element_name(ElementType type);
int gmsh_type_number(ElementType type);
// gmsh's name of any gmsh type number, for messages: "hexahedron with 27 nodes (gmsh type 12)".
std::string gmsh_type_description(int gmsh_type);
// The element type for a gmsh type number; throws partita::Error for one we do not support.
ElementType element_type_from_gmsh(int gmsh_type);

// Elements of one type belonging to one physical group.
struct ElementBlock {
  ElementType type;
  std::vector<std::size_t> ids;           // gmsh element tags (for error messages)
  std::vector<std::size_t> connectivity;  // node indices into Mesh::nodes, nodes_per_element each
};

struct PhysicalGroup {
  std::string name;
  int dim = 0;  // 0 point, 1 curve, 2 surface, 3 volume
  std::vector<ElementBlock> blocks;
  std::vector<std::size_t> nodes;  // sorted, unique node indices of the group's elements
};

struct Mesh {
  int dim = 2;                               // spatial dimension of the solid (2 or 3)
  std::vector<std::array<double, 3>> nodes;  // reference coordinates X, m
  std::vector<std::size_t> node_ids;         // gmsh node tags, same order as `nodes`
  std::map<std::string, PhysicalGroup> groups;

  bool has_group(const std::string& name) const { return groups.count(name) > 0; }
  // Throws partita::Error naming the groups the mesh has (with their dimension) and the nearest.
  const PhysicalGroup& group(const std::string& name) const;
  // "`clamp` (curve), `flag` (surface)"
  std::string group_list() const;
};

int nodes_per_element(ElementType type);
int element_dim(ElementType type);

}  // namespace partita::mesh
