#pragma once
// Field output for ParaView: one HDF5 file with the mesh and the nodal fields of each output
// time, and an XDMF (2.x) file beside it that describes them as a temporal collection.
//
// Usage: FieldWriter w(model, "runs/csm3/fields");   // fields.h5 + fields.xmf
//        w.write(t, {{"displacement", u}, {"velocity", v}});   // vectors over all DOFs
// The .xmf is rewritten after each write, so a run that stops early leaves a readable file.
// Layout: /mesh/geometry (nodes x 3, m), /mesh/topology (XDMF "Mixed": per element its XDMF
// type code then its nodes, VTK node order), /step_<k>/<field> (nodes x 3).
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "partita/fem/model.hpp"

namespace partita::fem {

class FieldWriter {
 public:
  FieldWriter(const Model& model, const std::filesystem::path& stem);
  ~FieldWriter();
  FieldWriter(const FieldWriter&) = delete;
  FieldWriter& operator=(const FieldWriter&) = delete;

  using Field = std::pair<std::string, const Eigen::VectorXd*>;
  // Throws partita::Error when HDF5 fails (with the file and dataset).
  void write(double time, const std::vector<Field>& fields);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace partita::fem
