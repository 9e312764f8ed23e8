#pragma once
// A mesh as a gmsh file or gmsh's API gives it (node tags, gmsh element type numbers), before
// partita's Mesh is built from it (reader.cpp). Private to partita_mesh: the gmsh module
// (gmsh_reader.cpp, a shared object loaded only when gmsh is needed) and the .msh reader
// (msh_reader.cpp) both fill it, with only the standard library in the interface.
#include <cstddef>
#include <string>
#include <vector>

namespace partita::mesh {

struct RawBlock {
  int gmsh_type = 0;
  std::vector<std::size_t> element_tags;
  std::vector<std::size_t> node_tags;  // nodes_per_element each, gmsh order
};

struct RawGroup {
  std::string name;  // "" if unnamed
  int dim = 0;
  int tag = 0;
  std::vector<RawBlock> blocks;
};

struct RawMesh {
  std::vector<std::size_t> node_tags;  // may repeat (a node listed once per entity)
  std::vector<double> coords;          // 3 per node tag
  std::vector<RawGroup> groups;
};

// The gmsh module's entry points (C linkage so that dlsym finds them by name). Each returns 0 on
// success, else 1 with the message in *error (read: 2 when the estimated element count is over
// max_elements, before meshing); no exception leaves the module.
extern "C" {
using GmshReadFn = int (*)(const char* file, double size, int order, int quad, int incomplete,
                           double max_elements, RawMesh* out, std::string* error);
using GmshNodesFn = int (*)(int gmsh_type, std::vector<double>* coords, int* dim,
                            std::string* error);
}
constexpr const char* kGmshReadSymbol = "partita_mesh_gmsh_read";
constexpr const char* kGmshNodesSymbol = "partita_mesh_gmsh_reference_nodes";

// Reads an ASCII .msh file (MSH 2.2 or 4.1) without gmsh. Returns false, with the reason, for
// a file it does not read (binary, another version): the caller falls back to gmsh.
bool read_msh_ascii(const std::string& file, RawMesh& out, std::string& reason);

}  // namespace partita::mesh
