#pragma once
// Field output for ParaView: one HDF5 file per snapshot with cell-centred velocity (m/s),
// pressure (Pa) and vorticity (1/s) (datasets ny x nx) and the face coordinates x_faces
// (1 x nx+1), y_faces (1 x ny+1) in m, and an XDMF file indexing all snapshots as a temporal
// collection on a 2D rectilinear mesh (2DCoRectMesh if uniform, 2DRectMesh if stretched).
//
// Usage: FieldWriter w(folder, density); w.write(solver); ... (each call adds a snapshot and
// rewrites folder/fields.xmf).
#include <filesystem>
#include <string>
#include <vector>

#include "partita/ns2d/solver.hpp"

namespace partita::ns2d {

struct CellFields {  // cell-centred, x fastest, nx * ny values each
  std::vector<double> u, v, p, vorticity;
};

// u, v averaged from the faces; vorticity dv/dx - du/dy by central differences of the
// cell-centred velocities (one-sided at non-periodic sides); p times the density.
CellFields cell_fields(const Solver& s, double density);

class FieldWriter {
 public:
  FieldWriter(std::filesystem::path folder, double density);
  // Writes folder/fields_NNNNNN.h5 (NNNNNN = step) and rewrites folder/fields.xmf.
  void write(const Solver& s);

 private:
  std::filesystem::path folder_;
  double density_;
  std::vector<std::pair<double, std::string>> snapshots_;  // (time s, file name)
};

}  // namespace partita::ns2d
