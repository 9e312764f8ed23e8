// The gmsh module: the one place that includes gmsh.h, built as a shared object
// (libpartita_mesh_gmsh.so) that reader.cpp loads with dlopen only when gmsh is needed
// (a .geo to mesh, a .msh the own reader does not read, gmsh's reference nodes). Loading
// libgmsh and OpenCASCADE is most of a small run's process start-up (BENCHMARKS.md). gmsh keeps
// global state, so one GmshSession (RAII) lives for the duration of a call; API failures come
// back as messages with gmsh's last logged error attached, never as exceptions.
#include <gmsh.h>

#include <exception>
#include <stdexcept>

#include "raw_mesh.hpp"

namespace partita::mesh {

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

  // Runs a gmsh call; an exception or a logged error becomes std::runtime_error("<what>: ...").
  template <class F>
  void call(const std::string& what, F&& f) const {
    try {
      f();
    } catch (const std::exception& e) {
      throw std::runtime_error(what + ": gmsh failed: " + e.what() + " " + last_error());
    } catch (...) {
      throw std::runtime_error(what + ": gmsh failed: " + last_error());
    }
    const std::string err = last_error();
    if (!err.empty()) throw std::runtime_error(what + ": gmsh reported: " + err);
  }
};

void read(const std::string& file, double size, int order, bool quad, bool incomplete,
          RawMesh& out) {
  GmshSession gm;
  const bool geo = file.size() >= 4 && file.compare(file.size() - 4, 4, ".geo") == 0;
  if (geo && size > 0.0) {
    gm.call(file, [&] {
      gmsh::onelab::setNumber("Parameters/mesh_size", {size});
      gmsh::option::setNumber("Mesh.MeshSizeMax", size);
      gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * size);
    });
  }
  gm.call(file, [&] { gmsh::open(file); });
  if (geo) {
    gmsh::vectorpair ents;
    gmsh::model::getEntities(ents, 3);
    const int gdim = ents.empty() ? 2 : 3;
    gm.call(file + " (meshing)", [&] {
      if (quad && gdim == 2) gmsh::option::setNumber("Mesh.RecombineAll", 1);
      gmsh::option::setNumber("Mesh.SecondOrderIncomplete", incomplete ? 1 : 0);
      gmsh::model::mesh::generate(gdim);
      if (order == 2) gmsh::model::mesh::setOrder(2);
    });
  }
  std::vector<double> param;
  gm.call(file, [&] {
    gmsh::model::mesh::getNodes(out.node_tags, out.coords, param, -1, -1, false, false);
  });
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  for (const auto& [dim, tag] : groups) {
    RawGroup g;
    gmsh::model::getPhysicalName(dim, tag, g.name);
    g.dim = dim;
    g.tag = tag;
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    for (int e : entities) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> etags, enodes;
      gmsh::model::mesh::getElements(types, etags, enodes, dim, e);
      for (std::size_t t = 0; t < types.size(); ++t)
        g.blocks.push_back({types[t], std::move(etags[t]), std::move(enodes[t])});
    }
    out.groups.push_back(std::move(g));
  }
}

}  // namespace

}  // namespace partita::mesh

extern "C" __attribute__((visibility("default"))) int partita_mesh_gmsh_read(
    const char* file, double size, int order, int quad, int incomplete,
    partita::mesh::RawMesh* out, std::string* error) {
  try {
    partita::mesh::read(file, size, order, quad != 0, incomplete != 0, *out);
    return 0;
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown error in the gmsh module";
  }
  return 1;
}

extern "C" __attribute__((visibility("default"))) int partita_mesh_gmsh_reference_nodes(
    int gmsh_type, std::vector<double>* coords, int* dim, std::string* error) {
  try {
    partita::mesh::GmshSession gm;
    std::string name;
    int order = 0, num_nodes = 0, num_primary = 0;
    gm.call("element properties", [&] {
      gmsh::model::mesh::getElementProperties(gmsh_type, name, *dim, order, num_nodes, *coords,
                                              num_primary);
    });
    return 0;
  } catch (const std::exception& e) {
    *error = e.what();
  } catch (...) {
    *error = "unknown error in the gmsh module";
  }
  return 1;
}
