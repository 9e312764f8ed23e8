#include "partita/ns2d/output.hpp"

#include <hdf5.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "partita/common/error.hpp"

namespace partita::ns2d {
namespace {

// RAII handle for one HDF5 identifier; a negative id from the library becomes an Error.
class H5Handle {
 public:
  H5Handle(hid_t id, herr_t (*close)(hid_t), const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw Error("HDF5: " + what + " failed");
  }
  ~H5Handle() { close_(id_); }
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  hid_t get() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void write_dataset(hid_t file, const char* name, const std::vector<double>& data, int nx, int ny) {
  const hsize_t dims[2] = {static_cast<hsize_t>(ny), static_cast<hsize_t>(nx)};
  H5Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose, "creating a dataspace");
  H5Handle set(
      H5Dcreate2(file, name, H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose, std::string("creating dataset ") + name);
  if (H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0) {
    throw Error(std::string("HDF5: writing dataset ") + name + " failed");
  }
}

}  // namespace

CellFields cell_fields(const Solver& s, double density) {
  const auto& m = s.layout();
  const auto& g = m.grid();
  const int nx = m.nx();
  const int ny = m.ny();
  const bool px = m.bc().periodic_x();
  const bool py = m.bc().periodic_y();
  const auto n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  CellFields f;
  f.u.resize(n);
  f.v.resize(n);
  f.p.resize(n);
  f.vorticity.resize(n);
  auto c = [nx](int i, int j) { return static_cast<std::size_t>(i + nx * j); };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int ie = px ? (i + 1) % nx : i + 1;
      const int jn = py ? (j + 1) % ny : j + 1;
      f.u[c(i, j)] = 0.5 * (s.u()[m.u_index(i, j)] + s.u()[m.u_index(ie, j)]);
      f.v[c(i, j)] = 0.5 * (s.v()[m.v_index(i, j)] + s.v()[m.v_index(i, jn)]);
      f.p[c(i, j)] = density * s.p()[m.p_index(i, j)];
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      // Neighbours and spacing of the central (or one-sided) difference.
      int il = i - 1, ir = i + 1, jl = j - 1, jr = j + 1;
      if (px) {
        il = (il + nx) % nx;
        ir %= nx;
      }
      if (py) {
        jl = (jl + ny) % ny;
        jr %= ny;
      }
      if (il < 0) il = i;
      if (ir >= nx) ir = i;
      if (jl < 0) jl = j;
      if (jr >= ny) jr = j;
      // Distances between the centres (a wrapped neighbour lies one period away).
      double sx = g.xc(ir) - g.xc(il);
      double sy = g.yc(jr) - g.yc(jl);
      if (sx <= 0.0) sx += g.lx();
      if (sy <= 0.0) sy += g.ly();
      f.vorticity[c(i, j)] = (f.v[c(ir, j)] - f.v[c(il, j)]) / sx -
                             (f.u[c(i, jr)] - f.u[c(i, jl)]) / sy;
    }
  }
  return f;
}

FieldWriter::FieldWriter(std::filesystem::path folder, double density)
    : folder_(std::move(folder)), density_(density) {
  std::filesystem::create_directories(folder_);
}

void FieldWriter::write(const Solver& s) {
  const auto& m = s.layout();
  const auto& g = m.grid();
  char name[32];
  std::snprintf(name, sizeof name, "fields_%06ld.h5", s.steps());
  const auto f = cell_fields(s, density_);
  {
    H5Handle file(H5Fcreate((folder_ / name).c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                  H5Fclose, "creating " + (folder_ / name).string());
    write_dataset(file.get(), "velocity_x", f.u, m.nx(), m.ny());
    write_dataset(file.get(), "velocity_y", f.v, m.nx(), m.ny());
    write_dataset(file.get(), "pressure", f.p, m.nx(), m.ny());
    write_dataset(file.get(), "vorticity", f.vorticity, m.nx(), m.ny());
    // Face coordinates (m), so readers can draw a stretched grid to scale.
    std::vector<double> xs, ys;
    for (int i = 0; i <= m.nx(); ++i) xs.push_back(g.xf(i));
    for (int j = 0; j <= m.ny(); ++j) ys.push_back(g.yf(j));
    write_dataset(file.get(), "x_faces", xs, m.nx() + 1, 1);
    write_dataset(file.get(), "y_faces", ys, m.ny() + 1, 1);
  }
  snapshots_.emplace_back(s.time(), name);

  // XDMF 2: cell data on a CoRect mesh given by its node counts (ny+1, nx+1) and spacing, or
  // on a Rect mesh given by its node coordinates when the grid is stretched.
  const bool uniform = g.is_uniform();
  std::ostringstream geometry;
  geometry.precision(12);
  if (uniform) {
    geometry << "<Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << m.ny() + 1 << ' '
             << m.nx() + 1 << "\"/>\n<Geometry GeometryType=\"ORIGIN_DXDY\">\n"
             << "<DataItem Dimensions=\"2\" Format=\"XML\">" << g.y0() << ' ' << g.x0()
             << "</DataItem>\n<DataItem Dimensions=\"2\" Format=\"XML\">" << g.dy() << ' '
             << g.dx() << "</DataItem>\n</Geometry>\n";
  } else {
    geometry << "<Topology TopologyType=\"2DRectMesh\" Dimensions=\"" << m.ny() + 1 << ' '
             << m.nx() + 1 << "\"/>\n<Geometry GeometryType=\"VXVY\">\n"
             << "<DataItem Dimensions=\"" << m.nx() + 1 << "\" Format=\"XML\">";
    for (int i = 0; i <= m.nx(); ++i) geometry << g.xf(i) << ' ';
    geometry << "</DataItem>\n<DataItem Dimensions=\"" << m.ny() + 1 << "\" Format=\"XML\">";
    for (int j = 0; j <= m.ny(); ++j) geometry << g.yf(j) << ' ';
    geometry << "</DataItem>\n</Geometry>\n";
  }
  std::ofstream x(folder_ / "fields.xmf");
  x.precision(12);
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n<Domain>\n"
    << "<Grid Name=\"fluid\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const char* fields[] = {"velocity_x", "velocity_y", "pressure", "vorticity"};
  for (const auto& [t, file] : snapshots_) {
    x << "<Grid Name=\"t\" GridType=\"Uniform\">\n<Time Value=\"" << t << "\"/>\n"
      << geometry.str();
    for (const char* a : fields) {
      x << "<Attribute Name=\"" << a << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "<DataItem Dimensions=\"" << m.ny() << ' ' << m.nx()
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << a
        << "</DataItem>\n</Attribute>\n";
    }
    x << "</Grid>\n";
  }
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
  if (!x) throw Error("ns2d: writing " + (folder_ / "fields.xmf").string() + " failed");
}

}  // namespace partita::ns2d
