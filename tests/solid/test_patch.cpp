// Patch tests (Irons; Zienkiewicz & Taylor vol. 1 sec. 10.3) on unstructured, distorted gmsh
// meshes of the unit square: the boundary nodes get a displacement field that the elements
// represent exactly, and every interior node must reproduce it to round-off.
//  - small strain, linear elastic: u = A X + c (constant strain);
//  - finite strain, neo-Hookean and SVK: the homogeneous deformation x = F X (constant stress).
// 2D elements (plane strain, F's 2x2 block) on the unit square; tet4/tet10 on the unit cube;
// hexahedra on a structured (transfinite) cube whose interior nodes are then moved at random by
// up to 0.15 h in each direction, so that no element is a parallelepiped (hex20/hex27 get
// curved edges: isoparametric elements reproduce linear fields on any shape).
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "fem_test_util.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/model.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {
namespace {

const char* kSquare = R"(
DefineConstant[ h = {0.3, Name "Parameters/mesh_size"} ];
Point(1) = {0, 0, 0, h}; Point(2) = {1, 0, 0, h}; Point(3) = {1, 1, 0, h}; Point(4) = {0, 1, 0, h};
Point(5) = {0.37, 0.61, 0, 0.5 * h};  // an interior size spot so the mesh is irregular
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Point{5} In Surface{1};
Physical Surface("body") = {1};
Physical Curve("boundary") = {1, 2, 3, 4};
)";

// The unit cube, unstructured tetrahedra.
const char* kCube = R"(
DefineConstant[ h = {0.4, Name "Parameters/mesh_size"} ];
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Physical Volume("body") = {1};
Physical Surface("boundary") = {1, 2, 3, 4, 5, 6};
)";

// The unit cube, transfinite hexahedra (cells = "quad" in 3D).
const char* kHexCube = R"(
DefineConstant[ h = {0.25, Name "Parameters/mesh_size"} ];
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Transfinite Curve{:} = Round(1 / h) + 1;
Transfinite Surface{:};
Recombine Surface{:};
Transfinite Volume{1};
Physical Volume("body") = {1};
Physical Surface("boundary") = {1, 2, 3, 4, 5, 6};
)";

struct PatchCase {
  const char* name;
  CellShape cells;
  int order;
  SecondOrder second;
};

bool is_hex(const PatchCase& pc) { return pc.name[0] == 'h'; }
bool is_3d(const PatchCase& pc) { return pc.name[1] == 'e'; }  // tet*, hex*

const PatchCase kCases[] = {
    {"tri3", CellShape::simplex, 1, SecondOrder::complete},
    {"tri6", CellShape::simplex, 2, SecondOrder::complete},
    {"quad4", CellShape::quad, 1, SecondOrder::complete},
    {"quad8", CellShape::quad, 2, SecondOrder::incomplete},
    {"quad9", CellShape::quad, 2, SecondOrder::complete},
    {"tet4", CellShape::simplex, 1, SecondOrder::complete},
    {"tet10", CellShape::simplex, 2, SecondOrder::complete},
    {"hex8", CellShape::quad, 1, SecondOrder::complete},
    {"hex20", CellShape::quad, 2, SecondOrder::incomplete},
    {"hex27", CellShape::quad, 2, SecondOrder::complete},
};

Mesh square_mesh(const PatchCase& pc) {
  const auto dir = test::scratch_dir(std::string("patch_") + pc.name);
  MeshSource src;
  const bool cube = is_3d(pc);
  src.file = test::write_file(dir, cube ? "cube.geo" : "square.geo",
                              is_hex(pc) ? kHexCube : cube ? kCube : kSquare);
  src.size = is_hex(pc) ? 0.25 : cube ? 0.5 : 0.3;
  src.order = pc.order;
  src.cells = pc.cells;
  src.second_order = pc.second;
  Mesh mesh = read_mesh(src);
  if (is_hex(pc)) {
    for (const auto& [name, g] : mesh.groups)
      for (const auto& blk : g.blocks)
        EXPECT_TRUE(element_name(blk.type) == pc.name || g.dim < 3)
            << pc.name << ": volume elements " << element_name(blk.type);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> jitter(-0.15 * src.size, 0.15 * src.size);
    for (auto& X : mesh.nodes) {
      bool interior = true;
      for (double x : X) interior = interior && x > 1e-9 && x < 1.0 - 1e-9;
      if (interior)
        for (double& x : X) x += jitter(rng);
    }
  }
  return mesh;
}

// Max nodal error |u - (F - I) X| over all nodes, relative to the largest displacement.
double patch_error(const PatchCase& pc, std::shared_ptr<const Material> mat, const Mat3& F,
                   int interior_nodes_min) {
  Mesh mesh = square_mesh(pc);
  const int d = mesh.dim;
  Model model(std::move(mesh));
  model.add_region("body", mat, 1000.0);
  const Eigen::Matrix3d G = F - Eigen::Matrix3d::Identity();
  auto exact = [&](const std::array<double, 3>& X) {
    Eigen::Vector3d u = G * Eigen::Vector3d(X[0], X[1], d == 3 ? X[2] : 0.0);
    if (d == 2) u(2) = 0.0;
    return std::array<double, 3>{u(0), u(1), u(2)};
  };
  model.constrain("boundary", {true, true, true}, exact);
  model.finalize();
  EXPECT_GE(static_cast<int>(model.num_free()), d * interior_nodes_min) << pc.name;
  StaticLoads loads{Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()))};
  StaticOptions opt;
  opt.tolerance = 1e-13;
  // The boundary moves first; load steps keep the first layer of elements upright (the coarse
  // tet mesh, with few interior nodes, needs more).
  opt.load_steps = d == 3 ? 8 : 4;
  const StaticResult res = solve_static(model, loads, opt);
  double err = 0.0, umax = 0.0;
  for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n) {
    const auto u = exact(model.mesh().nodes[n]);
    for (int k = 0; k < d; ++k) {
      err = std::max(err, std::abs(res.u(static_cast<Eigen::Index>(d * n + k)) - u[k]));
      umax = std::max(umax, std::abs(u[k]));
    }
  }
  return err / umax;
}

TEST(PatchTest, LinearElasticReproducesConstantStrain) {
  Mat3 F;
  F << 1.002, 0.0007, 0.0004, -0.0011, 0.9985, 0.0006, 0.0003, -0.0008,
      1.001;  // 3D part used by tets
  for (const auto& pc : kCases) {
    const auto mat = std::shared_ptr<const Material>(make_linear_elastic(2e6, 1e6));
    EXPECT_LT(patch_error(pc, mat, F, 3), 1e-10) << pc.name;
  }
}

TEST(PatchTest, FiniteStrainReproducesHomogeneousDeformation) {
  Mat3 F;
  F << 1.25, 0.15, 0.05, -0.1, 0.85, 0.08, 0.04, -0.06,
      1.1;  // stretch and shear; 2D uses the 2x2 part
  for (const auto& pc : kCases) {
    const auto nh = std::shared_ptr<const Material>(make_neo_hookean(2e6, 1e6));
    const auto svk = std::shared_ptr<const Material>(make_saint_venant_kirchhoff(2e6, 1e6));
    EXPECT_LT(patch_error(pc, nh, F, 3), 1e-10) << pc.name << " neo-Hookean";
    EXPECT_LT(patch_error(pc, svk, F, 3), 1e-10) << pc.name << " SVK";
  }
}

}  // namespace
}  // namespace partita::fem
