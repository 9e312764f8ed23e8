// The HDF5 adapter of partita-solid (the one translation unit that includes H5Cpp.h): HDF5
// exceptions become partita::Error naming the file and the dataset.
#include "partita/fem/field_output.hpp"

#include <H5Cpp.h>

#include <fstream>
#include <sstream>

#include "partita/common/error.hpp"

namespace partita::fem {

namespace {

// XDMF "Mixed" topology type codes (XDMF model and format, Topology) and the permutation from
// gmsh to VTK/XDMF node order (they differ for tet10, edges 31 and 23, and for the quadratic
// hexahedra: VTK numbers the edges 01 12 23 30 45 56 67 74 04 15 26 37 and the faces x-, x+,
// y-, y+, z-, z+; gmsh as in mesh.hpp).
int xdmf_code(ElementType t) {
  switch (t) {
    case ElementType::tri3:
      return 4;
    case ElementType::quad4:
      return 5;
    case ElementType::tet4:
      return 6;
    case ElementType::tri6:
      return 36;
    case ElementType::quad9:
      return 35;
    case ElementType::quad8:
      return 37;
    case ElementType::tet10:
      return 38;
    case ElementType::hex8:
      return 9;
    case ElementType::hex20:
      return 48;
    case ElementType::hex27:
      return 50;
    default:
      throw Error("field output: no XDMF cell for " + element_name(t));
  }
}

std::vector<int> to_vtk_order(ElementType t) {
  std::vector<int> p(static_cast<std::size_t>(nodes_per_element(t)));
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<int>(i);
  if (t == ElementType::tet10) std::swap(p[8], p[9]);
  if (t == ElementType::hex20 || t == ElementType::hex27) {
    constexpr int edges[12] = {8, 11, 13, 9, 16, 18, 19, 17, 10, 12, 14, 15};
    constexpr int faces[7] = {22, 23, 21, 24, 20, 25, 26};
    for (int i = 0; i < 12; ++i) p[static_cast<std::size_t>(8 + i)] = edges[i];
    if (t == ElementType::hex27)
      for (int i = 0; i < 7; ++i) p[static_cast<std::size_t>(20 + i)] = faces[i];
  }
  return p;
}

}  // namespace

struct FieldWriter::Impl {
  std::filesystem::path h5_path, xmf_path;
  std::unique_ptr<H5::H5File> file;
  std::size_t nodes = 0, elements = 0, topology_size = 0;
  int dim = 2;
  std::vector<std::pair<double, std::vector<std::string>>> steps;

  template <class F>
  void guarded(const std::string& what, F&& f) {
    try {
      f();
    } catch (const H5::Exception& e) {
      throw Error("HDF5: " + what + " in " + h5_path.string() + ": " + e.getDetailMsg());
    }
  }

  void dataset(const std::string& name, const double* data, hsize_t rows, hsize_t cols) {
    guarded("writing " + name, [&] {
      const hsize_t dims[2] = {rows, cols};
      H5::DataSpace space(2, dims);
      H5::DataSet ds = file->createDataSet(name, H5::PredType::NATIVE_DOUBLE, space);
      ds.write(data, H5::PredType::NATIVE_DOUBLE);
    });
  }

  void write_xmf() const {
    std::ofstream x(xmf_path);
    const std::string h5 = h5_path.filename().string();
    x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n <Domain>\n"
      << "  <Grid Name=\"solid\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (std::size_t k = 0; k < steps.size(); ++k) {
      x << "   <Grid Name=\"step_" << k << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << steps[k].first << "\"/>\n"
        << "    <Topology TopologyType=\"Mixed\" NumberOfElements=\"" << elements << "\">\n"
        << "     <DataItem Dimensions=\"" << topology_size
        << "\" NumberType=\"Int\" Format=\"HDF\">" << h5 << ":/mesh/topology</DataItem>\n"
        << "    </Topology>\n"
        << "    <Geometry GeometryType=\"XYZ\">\n"
        << "     <DataItem Dimensions=\"" << nodes << " 3\" Format=\"HDF\">" << h5
        << ":/mesh/geometry</DataItem>\n    </Geometry>\n";
      for (const auto& f : steps[k].second) {
        x << "    <Attribute Name=\"" << f << "\" AttributeType=\"Vector\" Center=\"Node\">\n"
          << "     <DataItem Dimensions=\"" << nodes << " 3\" Format=\"HDF\">" << h5 << ":/step_"
          << k << "/" << f << "</DataItem>\n    </Attribute>\n";
      }
      x << "   </Grid>\n";
    }
    x << "  </Grid>\n </Domain>\n</Xdmf>\n";
    if (!x) throw Error("cannot write " + xmf_path.string());
  }
};

FieldWriter::FieldWriter(const Model& model, const std::filesystem::path& stem)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.h5_path = stem;
  s.h5_path += ".h5";
  s.xmf_path = stem;
  s.xmf_path += ".xmf";
  s.dim = model.dim();
  const Mesh& mesh = model.mesh();
  s.nodes = mesh.nodes.size();
  H5::Exception::dontPrint();
  s.guarded("creating the file", [&] {
    s.file = std::make_unique<H5::H5File>(s.h5_path.string(), H5F_ACC_TRUNC);
    s.file->createGroup("/mesh");
  });
  std::vector<double> xyz;
  for (const auto& x : mesh.nodes) xyz.insert(xyz.end(), x.begin(), x.end());
  s.dataset("/mesh/geometry", xyz.data(), s.nodes, 3);
  std::vector<int> topo;
  for (const auto& [name, g] : mesh.groups) {
    if (g.dim != mesh.dim) continue;
    for (const auto& blk : g.blocks) {
      const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
      const auto perm = to_vtk_order(blk.type);
      for (std::size_t e = 0; e < blk.ids.size(); ++e) {
        topo.push_back(xdmf_code(blk.type));
        for (int p : perm)
          topo.push_back(static_cast<int>(blk.connectivity[e * npe + static_cast<std::size_t>(p)]));
        ++s.elements;
      }
    }
  }
  s.topology_size = topo.size();
  s.guarded("writing /mesh/topology", [&] {
    const hsize_t dims[1] = {topo.size()};
    H5::DataSpace space(1, dims);
    H5::DataSet ds = s.file->createDataSet("/mesh/topology", H5::PredType::NATIVE_INT, space);
    ds.write(topo.data(), H5::PredType::NATIVE_INT);
  });
}

FieldWriter::~FieldWriter() = default;

void FieldWriter::write(double time, const std::vector<Field>& fields) {
  Impl& s = *impl_;
  const std::string group = "/step_" + std::to_string(s.steps.size());
  s.guarded("creating " + group, [&] { s.file->createGroup(group); });
  std::vector<std::string> names;
  std::vector<double> v(3 * s.nodes, 0.0);
  for (const auto& [name, data] : fields) {
    for (std::size_t n = 0; n < s.nodes; ++n)
      for (int k = 0; k < s.dim; ++k)
        v[3 * n + static_cast<std::size_t>(k)] = (*data)(static_cast<Eigen::Index>(n) * s.dim + k);
    s.dataset(group + "/" + name, v.data(), s.nodes, 3);
    names.push_back(name);
  }
  s.guarded("flushing", [&] { s.file->flush(H5F_SCOPE_GLOBAL); });
  s.steps.emplace_back(time, std::move(names));
  s.write_xmf();
}

}  // namespace partita::fem
