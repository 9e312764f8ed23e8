// Follower (Cauchy) traction given per node (Model::follower_traction_load): its tangent against
// finite differences; under a rigid rotation the nodal forces are the reference ones (the
// traction keeps its direction, the length is unchanged); under a rotation with a uniform
// scaling lambda they are lambda times the reference ones (the current length element is
// lambda dL exactly); a pressure-like traction on a stretched edge gives the force on the
// stretched length.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "fem_test_util.hpp"
#include "partita/fem/dynamic_solver.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/model.hpp"

namespace partita::fem {
namespace {

// The unit square, 3 x 3 cells: `top` (Y = 1) is the loaded edge.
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

Model square(const std::string& name, CellShape cells, int order) {
  const auto dir = test::scratch_dir("follower_traction_" + name);
  MeshSource src{test::write_file(dir, "square.geo", kSquare), 0.0, order, cells,
                 SecondOrder::complete};
  Model model(read_mesh(src));
  model.add_region("body", make_neo_hookean(2e6, 1e6), 1000.0);
  model.constrain("left", {true, false, false}, {0, 0, 0});
  model.constrain("bottom", {false, true, false}, {0, 0, 0});
  model.finalize();
  return model;
}

// A nodal traction (Pa, all DOFs) on the group's nodes: t(X) = t0 + t1 sin(3 X) (not uniform,
// so the interpolation matters).
Eigen::VectorXd nodal_traction(const Model& model, const std::string& group,
                               const Eigen::Vector2d& t0, const Eigen::Vector2d& t1) {
  Eigen::VectorXd t = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  for (std::size_t n : model.mesh().group(group).nodes)
    for (int c = 0; c < 2; ++c)
      t(static_cast<Eigen::Index>(2 * n) + c) =
          t0(c) + t1(c) * std::sin(3.0 * model.mesh().nodes[n][0]);
  return t;
}

// u = (lambda R(theta) - I) X at every node.
Eigen::VectorXd rotate_scale(const Model& model, double theta, double lambda) {
  Eigen::VectorXd u(static_cast<Eigen::Index>(model.num_dofs()));
  const double c = std::cos(theta), s = std::sin(theta);
  for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n) {
    const double X = model.mesh().nodes[n][0], Y = model.mesh().nodes[n][1];
    u(static_cast<Eigen::Index>(2 * n)) = lambda * (c * X - s * Y) - X;
    u(static_cast<Eigen::Index>(2 * n + 1)) = lambda * (s * X + c * Y) - Y;
  }
  return u;
}

TEST(FollowerTraction, TangentMatchesFiniteDifferences) {
  for (auto [cells, order] : {std::pair{CellShape::quad, 2}, std::pair{CellShape::simplex, 2},
                              std::pair{CellShape::quad, 1}}) {
    const Model model =
        square("fd" + std::to_string(order) + (cells == CellShape::quad ? "q" : "t"), cells, order);
    const auto n = static_cast<Eigen::Index>(model.num_dofs());
    // A general configuration: curved facets (quadratic) of varying length.
    Eigen::VectorXd u(n);
    for (Eigen::Index i = 0; i < n; ++i) u(i) = 0.05 * std::sin(1.7 * static_cast<double>(i));
    for (Eigen::Index i = 0; i < n; ++i)
      if (model.free_index()[static_cast<std::size_t>(i)] < 0) u(i) = 0.0;
    const Eigen::VectorXd t = nodal_traction(model, "top", {1e4, -3e4}, {5e3, 2e4}) +
                              nodal_traction(model, "right", {-2e4, 1e4}, {1e4, 0.0});
    Eigen::VectorXd f, fp, fm, ft;
    SparseMatrix K;
    model.follower_traction_load("top", u, t, f, &K);
    // Both loaded groups: the sum of their loads and tangents.
    SparseMatrix Kr;
    model.follower_traction_load("right", u, t, ft, &Kr);
    K += Kr;
    const Eigen::MatrixXd Kd(K);
    Eigen::MatrixXd Kfd = Eigen::MatrixXd::Zero(Kd.rows(), Kd.cols());
    const double h = 1e-6;  // m, against displacements of 0.05 m and lengths of 1/3 m
    for (Eigen::Index i = 0; i < n; ++i) {
      const int j = model.free_index()[static_cast<std::size_t>(i)];
      if (j < 0) continue;
      Eigen::VectorXd up = u, um = u;
      up(i) += h;
      um(i) -= h;
      model.follower_traction_load("top", up, t, fp);
      model.follower_traction_load("right", up, t, ft);
      fp += ft;
      model.follower_traction_load("top", um, t, fm);
      model.follower_traction_load("right", um, t, ft);
      fm += ft;
      Kfd.col(j) = (model.restrict_free(fp) - model.restrict_free(fm)) / (2 * h);
    }
    const double rel = (Kd - Kfd).norm() / Kd.norm();
    std::cout << "follower traction tangent (order " << order << "): |K - K_fd| / |K| = " << rel
              << "\n";
    ASSERT_GT(Kd.norm(), 1e3);  // N/m^2: a real tangent (t ~ 3e4 Pa)
    // Central differences: truncation h^2 |f'''| / 6 ~ 1e-12 relative (|x'| varies over 1/3 m)
    // and round-off eps |f| / h ~ 1e-10 relative; 1e-6 leaves a margin of 1e4 and fails for a
    // missing or mis-signed term (O(1) relative).
    EXPECT_LT(rel, 1e-6);
  }
}

TEST(FollowerTraction, RigidRotationRotatesNothingAndScalingScalesTheForce) {
  for (auto [cells, order] : {std::pair{CellShape::quad, 2}, std::pair{CellShape::simplex, 1}}) {
    const Model model = square("rot" + std::to_string(order), cells, order);
    const Eigen::VectorXd t = nodal_traction(model, "top", {2e3, -5e3}, {1e3, 3e3});
    const Eigen::VectorXd dead = model.nodal_traction_load("top", t);
    const double scale = dead.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 10.0);
    Eigen::VectorXd f;
    // Rigid rotation by 0.7 rad: the traction is the fluid's, in the current configuration, so
    // it is not rotated; the facet lengths are unchanged: the reference (dead) nodal forces.
    model.follower_traction_load("top", rotate_scale(model, 0.7, 1.0), t, f);
    EXPECT_LT((f - dead).cwiseAbs().maxCoeff(), 1e-12 * scale);  // round-off of |R tau| = |tau|
    // Rotation and uniform scaling by 1.3: every length element is 1.3 dL.
    model.follower_traction_load("top", rotate_scale(model, -0.4, 1.3), t, f);
    EXPECT_LT((f - 1.3 * dead).cwiseAbs().maxCoeff(), 1e-12 * scale);
    // Only the group's nodes are loaded.
    std::vector<bool> on_top(model.mesh().nodes.size(), false);
    for (std::size_t n : model.mesh().group("top").nodes) on_top[n] = true;
    for (std::size_t n = 0; n < on_top.size(); ++n)
      if (!on_top[n]) {
        EXPECT_EQ(f(static_cast<Eigen::Index>(2 * n)), 0.0);
        EXPECT_EQ(f(static_cast<Eigen::Index>(2 * n + 1)), 0.0);
      }
  }
}

TEST(FollowerTraction, PressureOnAStretchedEdgeActsOnTheStretchedLength) {
  // t = -p n, n = (0, 1) the top edge's normal, which a stretch along x keeps. u = (lambda - 1)
  // X e_x: the edge is lambda = 1.25 m long, the force -p lambda (per unit depth); the dead
  // load would give -p.
  const double p = 2e4, lambda = 1.25;
  const Model model = square("stretch", CellShape::quad, 2);
  Eigen::VectorXd t = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  for (std::size_t n : model.mesh().group("top").nodes)
    t(static_cast<Eigen::Index>(2 * n + 1)) = -p;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(t.size());
  for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n)
    u(static_cast<Eigen::Index>(2 * n)) = (lambda - 1.0) * model.mesh().nodes[n][0];
  Eigen::VectorXd f;
  model.follower_traction_load("top", u, t, f);
  double fx = 0.0, fy = 0.0;
  for (Eigen::Index i = 0; i < f.size(); i += 2) {
    fx += f(i);
    fy += f(i + 1);
  }
  EXPECT_NEAR(fy, -p * lambda, 1e-10 * p);  // round-off of the quadrature sum
  EXPECT_EQ(fx, 0.0);
  // Consistent nodal forces: lambda times those of the reference edge.
  const Eigen::VectorXd dead = model.nodal_traction_load("top", t);
  EXPECT_LT((f - lambda * dead).cwiseAbs().maxCoeff(), 1e-12 * p);
}

// The follower-load hook of generalized-alpha (GeneralizedAlpha::set_follower_load): test_dynamics'
// one-mode bar (two free DOFs moving together, m q'' + k q = f) with a configuration-dependent
// load g(u) = -k_s u on them, a ground spring of k_s = 20 k: the mode becomes
// m q'' + (k + k_s) q = f, q = f/(k + k_s) (1 - cos w t), w^2 = (k + k_s)/m. The problem is
// linear, so with the load's tangent in the Newton matrix every step converges after one
// update; with the tangent left out (dg = 0) Newton iterates as a fixed point (more iterations).
struct SpringRun {
  double error = 0.0;   // |q(t) - exact| / (f/(k + k_s)) at 1.3 periods
  int max_updates = 0;  // the most Newton updates in a step
};
SpringRun ground_spring(bool with_tangent) {
  Model model(test::bar_mesh());
  model.add_region("body", make_linear_elastic(0.0, 5e5), 1000.0);
  model.constrain("clamp", {true, false, false}, {0, 0, 0});
  model.constrain("all", {false, true, false}, {0, 0, 0});
  model.finalize();
  Eigen::VectorXd f = Eigen::VectorXd::Zero(8), fint;
  f(2) = f(4) = 10.0;  // N/m
  SparseMatrix K;
  model.assemble(Eigen::VectorXd::Zero(8), fint, &K);
  const Eigen::Vector2d one(1.0, 1.0);
  const double k = one.dot(K * one), m = one.dot(model.mass() * one), fq = 20.0;
  const double ks = 20.0 * k / 2.0;  // per DOF: 1^T (ks I) 1 = 2 ks = 20 k
  const double omega = std::sqrt((k + 2.0 * ks) / m), period = 2 * M_PI / omega;
  DynamicOptions opt;
  opt.time_step = period / 40;
  opt.rho_inf = 0.8;
  opt.tolerance = 1e-12;
  GeneralizedAlpha ga(model, f, opt);
  ga.set_follower_load([&](const Eigen::VectorXd& u, Eigen::VectorXd& g, SparseMatrix* dg) {
    g = Eigen::VectorXd::Zero(u.size());
    g(2) = -ks * u(2);
    g(4) = -ks * u(4);
    if (!dg) return;
    *dg = K;  // the model's pattern (free DOFs 0 and 1 are u(2), u(4))
    std::fill(dg->valuePtr(), dg->valuePtr() + dg->nonZeros(), 0.0);
    if (with_tangent) dg->coeffRef(0, 0) = dg->coeffRef(1, 1) = -ks;
  });
  ga.start(Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8));
  SpringRun out;
  const int steps = 52;  // 1.3 periods
  for (int n = 0; n < steps; ++n)
    out.max_updates = std::max(out.max_updates, static_cast<int>(ga.step().residuals.size()) - 1);
  const double q_exact = fq / (k + 2.0 * ks) * (1.0 - std::cos(omega * ga.time()));
  out.error = std::abs(0.5 * (ga.u()(2) + ga.u()(4)) - q_exact) / (fq / (k + 2.0 * ks));
  return out;
}

TEST(GeneralizedAlphaFollowerLoad, TangentGivesNewtonsOneStepConvergence) {
  const SpringRun with = ground_spring(true), without = ground_spring(false);
  std::cout << "ground spring k_s = 20 k: error at 1.3 periods " << with.error
            << " (40 steps per period), Newton updates per step at most " << with.max_updates
            << " with the load's tangent, " << without.max_updates << " without\n";
  // A linear problem: one update, then the residual is round-off (the second evaluation stops).
  EXPECT_LE(with.max_updates, 1);
  EXPECT_GT(without.max_updates, with.max_updates + 2);
  // The load acts at u_{n+1-af} like f_int: generalized-alpha's second-order phase error at 40
  // steps per period, (w dt)^2 / 12 ~ 2e-3 of the phase after 1.3 periods: ~2e-2 of q.
  EXPECT_LT(with.error, 5e-2);
}

}  // namespace
}  // namespace partita::fem
