// The gmsh module: the one place that includes gmsh.h, built as a shared object
// (libpartita_mesh_gmsh.so) that reader.cpp loads with dlopen only when gmsh is needed
// (a .geo to mesh, a .msh the own reader does not read, gmsh's reference nodes). Loading
// libgmsh and OpenCASCADE is most of a small run's process start-up (BENCHMARKS.md). gmsh keeps
// global state, so one GmshSession (RAII) lives for the duration of a call; API failures come
// back as messages with gmsh's last logged error attached, never as exceptions.
#include <gmsh.h>

#include <cmath>
#include <exception>
#include <iomanip>
#include <sstream>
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

// Thrown when a .geo at `size` would give more than max_elements elements (status 2).
struct TooManyElements : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Elements a .geo meshed at `size` would have, estimated from the model's bounding box before
// meshing: 2 triangles per size^2 in 2D, 6 tetrahedra per size^3 in 3D (a quad mesh has half
// the 2D count). The box over-counts thin or curved shapes, which errs on the safe side.
void check_element_count(const std::string& file, int gdim, double size, double max_elements) {
  double x0, y0, z0, x1, y1, z1;
  gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
  const double lx = x1 - x0, ly = y1 - y0, lz = z1 - z0;
  const double estimate = gdim == 3 ? 6.0 * (lx / size) * (ly / size) * (lz / size)
                                    : 2.0 * (lx / size) * (ly / size);
  if (std::isfinite(estimate) && estimate <= max_elements) return;
  std::ostringstream os;
  os << std::setprecision(3) << file << ": at size " << size << " m its bounding box (" << lx
     << " x " << ly;
  if (gdim == 3) os << " x " << lz;
  os << " m) gives about " << estimate << " elements; at most " << max_elements;
  throw TooManyElements(os.str());
}

// cells = "quad" in 3D asks for hexahedra. Mesh.RecombineAll recombines the surfaces; a
// transfinite or extruded (Layers, Recombine) volume then comes out as hexahedra, and so does
// any volume with Mesh.SubdivisionAlgorithm = 2. An unstructured volume stays tetrahedral
// (Mesh.Recombine3DAll gives at best a hex-dominant mix of hexahedra, prisms and pyramids, and
// gave only tetrahedra with gmsh 4.8 on a box), so a mesh that is not all hexahedra is refused
// here rather than run as something the case did not ask for.
void check_all_hexahedra(const std::string& file) {
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> tags, nodes;
  gmsh::model::mesh::getElements(types, tags, nodes, 3, -1);
  std::ostringstream others;
  std::size_t hexahedra = 0;
  for (std::size_t t = 0; t < types.size(); ++t) {
    std::string name;
    int dim = 0, order = 0, num_nodes = 0, num_primary = 0;
    std::vector<double> local;
    gmsh::model::mesh::getElementProperties(types[t], name, dim, order, num_nodes, local,
                                            num_primary);
    if (num_primary == 8) {
      hexahedra += tags[t].size();
      continue;
    }
    others << (others.tellp() > 0 ? ", " : "") << tags[t].size() << " " << name << " (gmsh type "
           << types[t] << ")";
  }
  if (others.tellp() == 0) return;
  throw std::runtime_error(
      file + ": cells = \"quad\" in 3D asks for hexahedra, but gmsh gave " +
      std::to_string(hexahedra) + " hexahedra and " + others.str() +
      ": gmsh meshes an unstructured volume with tetrahedra. Make the volumes "
      "structured in the .geo (Transfinite Curve/Surface/Volume with Recombine Surface, or "
      "Extrude with Layers{...}; Recombine;), or put Mesh.SubdivisionAlgorithm = 2; in it (every "
      "tetrahedron split into hexahedra), or use cells = \"simplex\"");
}

void read(const std::string& file, double size, int order, bool quad, bool incomplete,
          double max_elements, RawMesh& out) {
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
    if (size > 0.0 && max_elements > 0.0) check_element_count(file, gdim, size, max_elements);
    gm.call(file + " (meshing)", [&] {
      if (quad) gmsh::option::setNumber("Mesh.RecombineAll", 1);
      gmsh::option::setNumber("Mesh.SecondOrderIncomplete", incomplete ? 1 : 0);
      gmsh::model::mesh::generate(gdim);
      if (order == 2) gmsh::model::mesh::setOrder(2);
    });
    if (quad && gdim == 3) check_all_hexahedra(file);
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
    const char* file, double size, int order, int quad, int incomplete, double max_elements,
    partita::mesh::RawMesh* out, std::string* error) {
  try {
    partita::mesh::read(file, size, order, quad != 0, incomplete != 0, max_elements, *out);
    return 0;
  } catch (const partita::mesh::TooManyElements& e) {
    *error = e.what();
    return 2;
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
