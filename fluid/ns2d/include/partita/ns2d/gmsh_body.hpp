#pragma once
// Bodies from a gmsh geometry (`shape = "gmsh"`, docs/fluid_ns2d.md "Case file"): the mesh is
// read by partita_mesh (mesh/, the reader partita-solid uses: own ASCII .msh 2.2/4.1 reader,
// gmsh through its dlopen'ed module only to mesh a .geo), then one physical group gives
//   - its outline: a curve group whose line elements chain into ONE closed loop, or the
//     boundary of a surface group (the element edges that belong to one element only), as a
//     counter-clockwise polygon through every node of the loop (mid-edge nodes of quadratic
//     elements included), which the direct forcing resamples like a polygon body
//     (curve_points);
//   - for a surface group, its nodes as volume points with their HRZ-lumped areas
//     (mesh/lumped.hpp), in ascending mesh-node order: exactly what partita-solid's IFEM mode
//     declares (ImmersedSolid::coordinates(), weights()) for a solid case whose one region is
//     that group, so that both participants hold identical points (the coupler then maps
//     one-to-one; IFEM's per-node force and velocity need no interpolation).
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "partita/mesh/mesh.hpp"
#include "partita/mesh/reader.hpp"
#include "partita/ns2d/immersed.hpp"

namespace partita::ns2d {

struct GmshGeometry {
  std::filesystem::path file;  // .geo or .msh
  std::string group;           // physical group (curve or surface)
  double mesh_size = 0.0;      // m, .geo only (required there)
  int mesh_order = 1;          // .geo only: 1 or 2, as partita-solid's [mesh] order
  mesh::CellShape cells = mesh::CellShape::simplex;  // .geo only, as [mesh] cells
};

// Reads the mesh. Throws partita::Error naming the file on a missing file, a gmsh failure, a
// 3D mesh or one off the plane z = 0.
mesh::Mesh read_body_mesh(const GmshGeometry& g);

// The group's closed outline, counter-clockwise (m). Throws partita::Error naming the group and
// what is wrong: missing (listing the groups the file has), not a curve or surface group, an
// open chain (naming its ends), a branch (a node on three or more edges), several loops.
std::vector<std::array<double, 2>> group_outline(const mesh::Mesh& m, const std::string& group,
                                                 const std::string& where);

// A surface group's nodes (ascending mesh-node index) with their HRZ-lumped areas dV (m^2).
LagrangianPoints group_volume_points(const mesh::Mesh& m, const std::string& group,
                                     const std::string& where);

}  // namespace partita::ns2d
