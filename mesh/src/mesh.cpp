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

ElementType element_type_from_gmsh(int gmsh_type) {
  std::vector<std::string> names;
  for (const auto& t : kTypes) {
    if (t.gmsh == gmsh_type) return t.type;
    names.push_back(t.name);
  }
  throw Error("the mesh has elements of gmsh type " + std::to_string(gmsh_type) +
              ", which partita_mesh (the reader of partita-solid and partita-fluid2d) does not support; supported: " + join_quoted(names));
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
