#include "partita/mesh/mesh.hpp"

#include <vector>

#include "partita/common/error.hpp"
#include "partita/common/strings.hpp"

namespace partita::mesh {

namespace {

struct TypeInfo {
  ElementType type;
  const char* name;
  int gmsh;
  int nodes;
  int dim;
};

// gmsh element type numbers: gmsh reference manual, section "MSH file format".
constexpr TypeInfo kTypes[] = {
    {ElementType::point1, "point1", 15, 1, 0}, {ElementType::line2, "line2", 1, 2, 1},
    {ElementType::line3, "line3", 8, 3, 1},    {ElementType::tri3, "tri3", 2, 3, 2},
    {ElementType::tri6, "tri6", 9, 6, 2},      {ElementType::quad4, "quad4", 3, 4, 2},
    {ElementType::quad8, "quad8", 16, 8, 2},   {ElementType::quad9, "quad9", 10, 9, 2},
    {ElementType::tet4, "tet4", 4, 4, 3},      {ElementType::tet10, "tet10", 11, 10, 3},
    {ElementType::hex8, "hex8", 5, 8, 3},      {ElementType::hex20, "hex20", 17, 20, 3},
    {ElementType::hex27, "hex27", 12, 27, 3},
};

// gmsh's element families by type number (gmsh reference manual, "MSH file format", and
// GmshDefines.h), for messages about the types we do not read.
struct GmshName {
  int type;
  const char* family;
  int nodes;
};
constexpr GmshName kGmshNames[] = {
    {1, "line", 2},         {2, "triangle", 3},      {3, "quadrangle", 4},  {4, "tetrahedron", 4},
    {5, "hexahedron", 8},   {6, "prism", 6},         {7, "pyramid", 5},     {8, "line", 3},
    {9, "triangle", 6},     {10, "quadrangle", 9},   {11, "tetrahedron", 10},
    {12, "hexahedron", 27}, {13, "prism", 18},       {14, "pyramid", 14},   {15, "point", 1},
    {16, "quadrangle", 8},  {17, "hexahedron", 20},  {18, "prism", 15},     {19, "pyramid", 13},
    {20, "triangle", 9},    {21, "triangle", 10},    {22, "triangle", 12},  {23, "triangle", 15},
    {24, "triangle", 15},   {25, "triangle", 21},    {26, "line", 4},       {27, "line", 5},
    {28, "line", 6},        {29, "tetrahedron", 20}, {30, "tetrahedron", 35},
    {31, "tetrahedron", 56}, {36, "quadrangle", 16}, {37, "quadrangle", 25},
    {92, "hexahedron", 64}, {93, "hexahedron", 125},
};

const TypeInfo& info(ElementType type) {
  for (const auto& t : kTypes) {
    if (t.type == type) return t;
  }
  throw Error("internal: unknown element type");
}

const char* dim_word(int dim) {
  switch (dim) {
    case 0:
      return "point";
    case 1:
      return "curve";
    case 2:
      return "surface";
    default:
      return "volume";
  }
}

}  // namespace

std::string element_name(ElementType type) { return info(type).name; }
int gmsh_type_number(ElementType type) { return info(type).gmsh; }
int nodes_per_element(ElementType type) { return info(type).nodes; }
int element_dim(ElementType type) { return info(type).dim; }

std::string gmsh_type_description(int gmsh_type) {
  const std::string number = "gmsh type " + std::to_string(gmsh_type);
  for (const auto& g : kGmshNames) {
    if (g.type == gmsh_type) {
      if (g.nodes == 1) return std::string(g.family) + " (" + number + ")";
      return std::string(g.family) + " with " + std::to_string(g.nodes) + " nodes (" + number +
             ")";
    }
  }
  return "an element of " + number;
}

ElementType element_type_from_gmsh(int gmsh_type) {
  std::string names;
  for (const auto& t : kTypes) {
    if (t.gmsh == gmsh_type) return t.type;
    names += (names.empty() ? "" : ", ") + gmsh_type_description(t.gmsh);
  }
  throw Error("the mesh has elements of type " + gmsh_type_description(gmsh_type) +
              ", which partita_mesh (the reader of partita-solid and partita-fluid2d) does not "
              "support; supported: " + names);
}

std::string Mesh::group_list() const {
  std::string out;
  for (const auto& [name, g] : groups) {
    if (!out.empty()) out += ", ";
    out += "`" + name + "` (" + dim_word(g.dim) + ")";
  }
  return out.empty() ? std::string("none") : out;
}

const PhysicalGroup& Mesh::group(const std::string& name) const {
  auto it = groups.find(name);
  if (it != groups.end()) return it->second;
  std::vector<std::string> names;
  for (const auto& [n, g] : groups) names.push_back(n);
  std::string msg = "the mesh has no physical group `" + name + "`; it has " + group_list() + ".";
  const std::string near = nearest_name(name, names);
  if (!near.empty()) msg += " Did you mean `" + near + "`?";
  // The hint knows the mesh's dimension, not whether the group is wanted as a boundary or a
  // region, by the solid or the fluid, nor whether the mesh came from a .geo or a .msh, so it
  // names all of them.
  const bool three_d = dim == 3;
  const std::string boundary = three_d ? "Physical Surface" : "Physical Curve";
  const std::string region = three_d ? "Physical Volume" : "Physical Surface";
  msg += " Use one of these names, or add the group to the mesh: in this " +
         std::to_string(dim) + "D mesh a boundary group (dirichlet, traction, pressure, " +
         "interface) is a " + boundary + ", a region group (materials) a " + region +
         "; in a .geo e.g. " + boundary + "(\"" + name +
         "\") = {...};, a .msh needs it in its $PhysicalNames (regenerate it from its .geo).";
  if (!three_d) {
    msg += " A partita-fluid2d body ([[body]] shape = \"gmsh\") is a closed Physical Curve (its "
           "outline) or a Physical Surface.";
  }
  throw Error(msg);
}

}  // namespace partita::mesh
