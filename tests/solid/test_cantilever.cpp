// Thin cantilever under an end shear load against beam theory (plane strain, small strain).
// L = 1 m, h = 0.05 m (L/h = 20), E = 1e7 Pa, nu = 0.3, end load P = 1 N/m as a uniform shear
// traction P/h on the free end, clamped (u = 0) at X = 0.
//   Euler-Bernoulli:  d_EB = P L^3 / (3 E' I),  E' = E / (1 - nu^2),  I = h^3 / 12
//   Timoshenko:       d_T  = d_EB + P L / (kappa G h),  kappa = 5/6
// The shear term is 0.21 % of d_EB here; the fully clamped end (no warping, no Poisson
// contraction at the root) differs from both theories by a further O(h/L) amount, so quadratic
// elements are held to 1 % of Timoshenko. Linear quads lock in bending (parasitic shear,
// Zienkiewicz & Taylor vol. 1 sec. 10.5): with 2 elements through the thickness they reach
// well under 90 % of the beam deflection, and the test records that.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <iostream>

#include "fem_test_util.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/model.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {
namespace {

const char* kBeam = R"(
DefineConstant[ h = {0.0125, Name "Parameters/mesh_size"} ];
L = 1.0; t = 0.05;
Point(1) = {0, 0, 0}; Point(2) = {L, 0, 0}; Point(3) = {L, t / 2, 0}; Point(4) = {L, t, 0};
Point(5) = {0, t, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 5}; Line(5) = {5, 1};
Curve Loop(1) = {1, 2, 3, 4, 5};
Plane Surface(1) = {1};
Transfinite Curve{1, 4} = Ceil(L / h) + 1;
Transfinite Curve{2, 3} = Ceil(0.5 * t / h) + 1;
Transfinite Curve{5} = 2 * Ceil(0.5 * t / h) + 1;
Transfinite Surface{1} = {1, 2, 4, 5};
Physical Surface("beam") = {1};
Physical Curve("clamp") = {5};
Physical Curve("tip") = {2, 3};
Physical Point("mid") = {3};
)";

struct BeamResult {
  double deflection;  // -u_y at (L, h/2), m
  double eb;
  double timoshenko;
};

BeamResult cantilever(const std::string& name, CellShape cells, int order, SecondOrder second,
                      double size) {
  const auto dir = test::scratch_dir("cantilever_" + name);
  MeshSource src{test::write_file(dir, "beam.geo", kBeam), size, order, cells, second};
  Mesh mesh = read_mesh(src);
  const double E = 1e7, nu = 0.3, L = 1.0, h = 0.05, P = 1.0;
  const std::size_t tip = mesh.group("mid").nodes.at(0);
  Model model(std::move(mesh));
  model.add_region("beam", make_linear_elastic(lame_lambda(E, nu), lame_mu(E, nu)), 1000.0);
  model.constrain("clamp", {true, true, false}, {0.0, 0.0, 0.0});
  model.finalize();
  StaticLoads loads{model.traction_load("tip", Eigen::Vector3d(0.0, -P / h, 0.0))};
  const StaticResult res = solve_static(model, loads, StaticOptions{});
  const double Ep = E / (1 - nu * nu), I = h * h * h / 12.0, G = lame_mu(E, nu);
  const double eb = P * L * L * L / (3 * Ep * I);
  return {-res.u(static_cast<Eigen::Index>(2 * tip + 1)), eb, eb + P * L / (5.0 / 6.0 * G * h)};
}

TEST(Cantilever, QuadraticElementsMatchBeamTheory) {
  struct C {
    const char* name;
    CellShape cells;
    SecondOrder second;
  };
  for (const C& c : {C{"quad9", CellShape::quad, SecondOrder::complete},
                     C{"quad8", CellShape::quad, SecondOrder::incomplete},
                     C{"tri6", CellShape::simplex, SecondOrder::complete}}) {
    const BeamResult r = cantilever(c.name, c.cells, 2, c.second, 0.0125);  // 80 x 4
    EXPECT_NEAR(r.deflection / r.timoshenko, 1.0, 0.01) << c.name << ": " << r.deflection << " m";
    EXPECT_NEAR(r.deflection / r.eb, 1.0, 0.012) << c.name;
    std::cout << c.name << " 80x4: deflection " << r.deflection << " m, / Euler-Bernoulli "
              << r.deflection / r.eb << ", / Timoshenko " << r.deflection / r.timoshenko << "\n";
  }
}

TEST(Cantilever, LinearQuadsLockInBending) {
  const BeamResult coarse = cantilever("quad4", CellShape::quad, 1, SecondOrder::complete, 0.025);
  EXPECT_LT(coarse.deflection / coarse.eb, 0.9) << coarse.deflection;
  std::cout << "quad4 40x2: deflection / Euler-Bernoulli " << coarse.deflection / coarse.eb << "\n";
  const BeamResult fine =
      cantilever("quad4_fine", CellShape::quad, 1, SecondOrder::complete, 0.00625);
  EXPECT_GT(fine.deflection / coarse.deflection, 1.0);  // refinement relieves the locking
  std::cout << "quad4 160x8: deflection / Euler-Bernoulli " << fine.deflection / fine.eb << "\n";
}

}  // namespace
}  // namespace partita::fem
