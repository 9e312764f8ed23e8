// Follower pressure: its load stiffness against finite differences, and the closed form of a
// square compressed by pressure on its current boundary.
//
// Closed form: the unit square, symmetric supports (u_x = 0 on X = 0, u_y = 0 on Y = 0),
// pressure p on the other two edges. The solution is homogeneous, F = diag(a, a, 1) (plane
// strain), with Cauchy stress sigma = -p I. Neo-Hookean (Bonet & Wood eq. 5.29):
//   sigma_11 = (mu (a^2 - 1) + lambda ln(a^2)) / a^2 = -p.
// A dead traction of the same size would give P_11 = -p instead, a different a, so the test
// tells follower and dead loads apart.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "fem_test_util.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/model.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {
namespace {

const char* kSquare = R"(
Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0}; Point(4) = {0, 1, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 2, 3, 4} = 4;
Transfinite Surface{1};
Physical Surface("body") = {1};
Physical Curve("bottom") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
)";

Model square(const std::string& name, CellShape cells, double p) {
  const auto dir = test::scratch_dir("pressure_" + name);
  MeshSource src{test::write_file(dir, "square.geo", kSquare), 0.0, 2, cells,
                 SecondOrder::complete};
  Model model(read_mesh(src));
  model.add_region("body", make_neo_hookean(2e6, 1e6), 1000.0);
  model.add_follower_pressure("right", p);
  model.add_follower_pressure("top", p);
  model.constrain("left", {true, false, false}, {0, 0, 0});
  model.constrain("bottom", {false, true, false}, {0, 0, 0});
  model.finalize();
  return model;
}

TEST(FollowerPressure, TangentMatchesFiniteDifferences) {
  for (CellShape cells : {CellShape::quad, CellShape::simplex}) {
    const Model model = square(cells == CellShape::quad ? "fd_quad" : "fd_tri", cells, 3e5);
    EXPECT_FALSE(model.symmetric());
    const auto n = static_cast<Eigen::Index>(model.num_dofs());
    Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i = 0; i < n; ++i)
      if (model.free_index()[static_cast<std::size_t>(i)] >= 0) u(i) = 0.02 * std::sin(1.7 * i);
    Eigen::VectorXd f, fp, fm;
    SparseMatrix K;
    model.assemble(u, f, &K, 0.7);
    const Eigen::MatrixXd Kd(K);
    Eigen::MatrixXd Kfd(Kd.rows(), Kd.cols());
    const double h = 1e-7;
    for (Eigen::Index i = 0; i < n; ++i) {
      const int j = model.free_index()[static_cast<std::size_t>(i)];
      if (j < 0) continue;
      Eigen::VectorXd up = u, um = u;
      up(i) += h;
      um(i) -= h;
      model.assemble(up, fp, nullptr, 0.7);
      model.assemble(um, fm, nullptr, 0.7);
      Kfd.col(j) = (model.restrict_free(fp) - model.restrict_free(fm)) / (2 * h);
    }
    EXPECT_LT((Kd - Kfd).norm() / Kd.norm(), 1e-6);
  }
}

TEST(FollowerPressure, UniformCompressionMatchesClosedForm) {
  const double p = 3e5, lambda = 2e6, mu = 1e6;
  // sigma_11(a) + p = 0 by Newton on a.
  double a = 1.0;
  for (int it = 0; it < 50; ++it) {
    const double g = (mu * (a * a - 1) + lambda * std::log(a * a)) / (a * a) + p;
    const double dg = (2 * mu * a + 2 * lambda / a) / (a * a) -
                      2 * (mu * (a * a - 1) + lambda * std::log(a * a)) / (a * a * a);
    a -= g / dg;
  }
  const Model model = square("closed_form", CellShape::quad, p);
  StaticLoads loads{Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()))};
  StaticOptions opt;
  opt.load_steps = 2;
  opt.tolerance = 1e-12;
  const StaticResult res = solve_static(model, loads, opt);
  EXPECT_EQ(res.linear_solver, LinearSolverKind::umfpack);
  double err = 0.0;
  for (std::size_t i = 0; i < model.mesh().nodes.size(); ++i)
    for (int k = 0; k < 2; ++k)
      err = std::max(err, std::abs(res.u(static_cast<Eigen::Index>(2 * i + k)) -
                                   (a - 1) * model.mesh().nodes[i][k]));
  EXPECT_LT(err / std::abs(a - 1), 1e-9) << "stretch a = " << a;
  EXPECT_LT(a, 0.96);  // a 4.5 % compression, where follower and dead loads differ by 4.5 %
}

}  // namespace
}  // namespace partita::fem
