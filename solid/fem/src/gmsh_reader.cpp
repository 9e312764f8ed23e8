// The gmsh adapter: the one place that includes gmsh.h. gmsh keeps global state, so one
// GmshSession (RAII) lives for the duration of a read; API failures become partita::Error with
// gmsh's last logged error attached.
#include "partita/fem/gmsh_reader.hpp"

#include <gmsh.h>

#include <algorithm>
#include <exception>
#include <unordered_map>

#include "partita/common/error.hpp"

namespace partita::fem {

namespace {

class GmshSession {
 public:
  GmshSession() {
    // readConfigFiles = false: a user's ~/.gmshrc must not change the mesh.
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::logger::start();
  }
  ~GmshSession() {
    try {
      gmsh::logger::stop();
      gmsh::finalize();
    } catch (...) {
      // A destructor must not throw; gmsh state is gone either way.
    }
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

  std::string last_error() const {
    std::string e;
    try {
      gmsh::logger::getLastError(e);
    } catch (...) {
      e.clear();
    }
    return e;
  }

  // Runs a gmsh call; an exception or a logged error becomes partita::Error("<what>: ...").
  template <class F>
  void call(const std::string& what, F&& f) const {
    try {
      f();
    } catch (const std::exception& e) {
      throw Error(what + ": gmsh failed: " + e.what() + " " + last_error());
    } catch (...) {
      throw Error(what + ": gmsh failed: " + last_error());
    }
    const std::string err = last_error();
    if (!err.empty()) throw Error(what + ": gmsh reported: " + err);
  }
};

}  // namespace

Mesh read_mesh(const MeshSource& src) {
  namespace fs = std::filesystem;
  if (!fs::exists(src.file)) throw Error("mesh file " + src.file.string() + " does not exist");
  const std::string ext = src.file.extension().string();
  if (ext != ".geo" && ext != ".msh") {
    throw Error("mesh file " + src.file.string() + " must end in .geo (meshed now) or .msh");
  }
  if (src.order < 1 || src.order > 2) throw Error("mesh order must be 1 or 2");

  GmshSession gm;
  const std::string where = src.file.string();
  if (ext == ".geo" && src.size > 0.0) {
    gm.call(where, [&] {
      gmsh::onelab::setNumber("Parameters/mesh_size", {src.size});
      gmsh::option::setNumber("Mesh.MeshSizeMax", src.size);
      gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * src.size);
    });
  }
  gm.call(where, [&] { gmsh::open(src.file.string()); });

  if (ext == ".geo") {
    gmsh::vectorpair ents;
    gmsh::model::getEntities(ents, 3);
    const int gdim = ents.empty() ? 2 : 3;
    gm.call(where + " (meshing)", [&] {
      if (src.cells == CellShape::quad && gdim == 2) {
        gmsh::option::setNumber("Mesh.RecombineAll", 1);
      }
      gmsh::option::setNumber("Mesh.SecondOrderIncomplete",
                              src.second_order == SecondOrder::incomplete ? 1 : 0);
      gmsh::model::mesh::generate(gdim);
      if (src.order == 2) gmsh::model::mesh::setOrder(2);
    });
  }

  Mesh mesh;
  std::vector<std::size_t> tags;
  std::vector<double> coord, param;
  gm.call(where, [&] { gmsh::model::mesh::getNodes(tags, coord, param, -1, -1, false, false); });
  std::unordered_map<std::size_t, std::size_t> index;  // gmsh node tag -> our index
  for (std::size_t i = 0; i < tags.size(); ++i) {
    if (index.count(tags[i])) continue;  // a node is listed once per entity it lies on
    index[tags[i]] = mesh.nodes.size();
    mesh.node_ids.push_back(tags[i]);
    mesh.nodes.push_back({coord[3 * i], coord[3 * i + 1], coord[3 * i + 2]});
  }

  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  int top_dim = 0;
  for (const auto& [dim, tag] : groups) {
    PhysicalGroup g;
    gmsh::model::getPhysicalName(dim, tag, g.name);
    // Unnamed groups are known by dimension and number, e.g. "unnamed_1_7".
    if (g.name.empty()) g.name = "unnamed_" + std::to_string(dim) + "_" + std::to_string(tag);
    g.dim = dim;
    top_dim = std::max(top_dim, dim);
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    for (int e : entities) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> etags, enodes;
      gmsh::model::mesh::getElements(types, etags, enodes, dim, e);
      for (std::size_t t = 0; t < types.size(); ++t) {
        const ElementType type = element_type_from_gmsh(types[t]);
        auto blk = std::find_if(g.blocks.begin(), g.blocks.end(),
                                [&](const ElementBlock& b) { return b.type == type; });
        if (blk == g.blocks.end()) {
          g.blocks.push_back({type, {}, {}});
          blk = g.blocks.end() - 1;
        }
        blk->ids.insert(blk->ids.end(), etags[t].begin(), etags[t].end());
        for (std::size_t n : enodes[t]) {
          const std::size_t k = index.at(n);
          blk->connectivity.push_back(k);
          g.nodes.push_back(k);
        }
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
  if (groups.empty()) {
    throw Error(where +
                " defines no physical groups; name the body, clamp and interface with "
                "Physical Surface(\"...\") / Physical Curve(\"...\") so the case file can refer "
                "to them");
  }
  mesh.dim = top_dim >= 3 ? 3 : 2;
  return mesh;
}

}  // namespace partita::fem

namespace partita::fem {

std::vector<std::array<double, 3>> gmsh_reference_nodes(ElementType type) {
  GmshSession gm;
  std::string name;
  int dim = 0, order = 0, num_nodes = 0, num_primary = 0;
  std::vector<double> coords;
  gm.call("element properties", [&] {
    gmsh::model::mesh::getElementProperties(gmsh_type_number(type), name, dim, order, num_nodes,
                                            coords, num_primary);
  });
  std::vector<std::array<double, 3>> out(static_cast<std::size_t>(num_nodes), {0, 0, 0});
  for (int a = 0; a < num_nodes; ++a)
    for (int k = 0; k < dim; ++k) out[a][k] = coords[static_cast<std::size_t>(a * dim + k)];
  return out;
}

}  // namespace partita::fem
