// read_mesh (gmsh_reader.hpp): .msh files through the own ASCII reader (msh_reader.cpp), .geo
// files (and .msh files it does not read) through the gmsh module, loaded with dlopen on first
// use, so that a run from a .msh never loads libgmsh and OpenCASCADE.
#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <mutex>
#include <unordered_map>

#include "partita/common/error.hpp"
#include "partita/mesh/reader.hpp"
#include "raw_mesh.hpp"

namespace partita::mesh {

namespace {

struct GmshModule {
  GmshReadFn read = nullptr;
  GmshNodesFn nodes = nullptr;
};

// <directory of the executable>/../lib/libpartita_mesh_gmsh.so, or PARTITA_GMSH_MODULE.
std::string module_path() {
  if (const char* env = std::getenv("PARTITA_GMSH_MODULE"); env && *env) return env;
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "libpartita_mesh_gmsh.so";
  buf[n] = '\0';
  const std::filesystem::path exe(buf);
  return (exe.parent_path().parent_path() / "lib" / "libpartita_mesh_gmsh.so").string();
}

const GmshModule& gmsh_module() {
  static std::once_flag once;
  static GmshModule mod;
  static std::string failure;
  std::call_once(once, [] {
    const std::string path = module_path();
    void* h = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* e = ::dlerror();
      failure = "cannot load the gmsh module " + path + " (" + (e ? e : "?") +
                "); it is built with partita_mesh, which partita-solid and partita-fluid2d link (CMake target partita_mesh_gmsh); set "
                "PARTITA_GMSH_MODULE to its path if it was moved, or give a .msh file in "
                "ASCII format, which is read without gmsh";
      return;
    }
    mod.read = reinterpret_cast<GmshReadFn>(::dlsym(h, kGmshReadSymbol));
    mod.nodes = reinterpret_cast<GmshNodesFn>(::dlsym(h, kGmshNodesSymbol));
    if (!mod.read || !mod.nodes) failure = path + " is not the gmsh module (entry points missing)";
  });
  if (!failure.empty()) throw Error(failure);
  return mod;
}

Mesh mesh_from_raw(const std::string& where, RawMesh& raw) {
  Mesh mesh;
  std::unordered_map<std::size_t, std::size_t> index;  // gmsh node tag -> our index
  for (std::size_t i = 0; i < raw.node_tags.size(); ++i) {
    if (index.count(raw.node_tags[i])) continue;  // a node is listed once per entity it lies on
    index[raw.node_tags[i]] = mesh.nodes.size();
    mesh.node_ids.push_back(raw.node_tags[i]);
    mesh.nodes.push_back({raw.coords[3 * i], raw.coords[3 * i + 1], raw.coords[3 * i + 2]});
  }
  int top_dim = 0;
  for (RawGroup& rg : raw.groups) {
    PhysicalGroup g;
    // Unnamed groups are known by dimension and number, e.g. "unnamed_1_7".
    g.name = rg.name.empty()
                 ? "unnamed_" + std::to_string(rg.dim) + "_" + std::to_string(rg.tag)
                 : rg.name;
    g.dim = rg.dim;
    top_dim = std::max(top_dim, rg.dim);
    for (RawBlock& rb : rg.blocks) {
      const ElementType type = element_type_from_gmsh(rb.gmsh_type);
      auto blk = std::find_if(g.blocks.begin(), g.blocks.end(),
                              [&](const ElementBlock& b) { return b.type == type; });
      if (blk == g.blocks.end()) {
        g.blocks.push_back({type, {}, {}});
        blk = g.blocks.end() - 1;
      }
      blk->ids.insert(blk->ids.end(), rb.element_tags.begin(), rb.element_tags.end());
      for (std::size_t n : rb.node_tags) {
        const auto it = index.find(n);
        if (it == index.end()) {
          throw Error(where + ": an element of group `" + g.name + "` uses node " +
                      std::to_string(n) + ", which the file does not define");
        }
        blk->connectivity.push_back(it->second);
        g.nodes.push_back(it->second);
      }
    }
    std::sort(g.nodes.begin(), g.nodes.end());
    g.nodes.erase(std::unique(g.nodes.begin(), g.nodes.end()), g.nodes.end());
    const std::string key = g.name;
    if (mesh.groups.count(key)) {
      throw Error(where + ": two physical groups are named `" + key + "`; names must be unique");
    }
    mesh.groups.emplace(key, std::move(g));
  }
  if (raw.groups.empty()) {
    throw Error(where +
                " defines no physical groups; name the body, clamp and interface with "
                "Physical Surface(\"...\") / Physical Curve(\"...\") so the case file can refer "
                "to them");
  }
  mesh.dim = top_dim >= 3 ? 3 : 2;
  return mesh;
}

}  // namespace

Mesh read_mesh(const MeshSource& src) {
  namespace fs = std::filesystem;
  if (!fs::exists(src.file)) throw Error("mesh file " + src.file.string() + " does not exist");
  const std::string ext = src.file.extension().string();
  if (ext != ".geo" && ext != ".msh") {
    throw Error("mesh file " + src.file.string() + " must end in .geo (meshed now) or .msh");
  }
  if (src.order < 1 || src.order > 2) throw Error("mesh order must be 1 or 2");
  const std::string where = src.file.string();
  RawMesh raw;
  std::string reason;
  if (ext == ".msh" && read_msh_ascii(where, raw, reason)) return mesh_from_raw(where, raw);
  raw = RawMesh{};
  std::string error;
  const GmshModule& gm = gmsh_module();
  const int status = gm.read(where.c_str(), src.size, src.order,
                             src.cells == CellShape::quad ? 1 : 0,
                             src.second_order == SecondOrder::incomplete ? 1 : 0,
                             src.max_elements, &raw, &error);
  if (status == 2) throw MeshTooLarge(error);
  if (status != 0) throw Error(error);
  return mesh_from_raw(where, raw);
}

std::vector<std::array<double, 3>> gmsh_reference_nodes(ElementType type) {
  std::vector<double> coords;
  int dim = 0;
  std::string error;
  if (gmsh_module().nodes(gmsh_type_number(type), &coords, &dim, &error) != 0) throw Error(error);
  std::vector<std::array<double, 3>> out(coords.size() / static_cast<std::size_t>(dim),
                                         {0, 0, 0});
  for (std::size_t a = 0; a < out.size(); ++a)
    for (int k = 0; k < dim; ++k) out[a][k] = coords[a * static_cast<std::size_t>(dim) + k];
  return out;
}

}  // namespace partita::mesh
