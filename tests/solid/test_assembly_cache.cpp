// What Model::finalize caches (per element its DOFs, pattern slots, dN/dX and dV; per boundary
// curve its facets' DOFs, slots and shape functions) and the matrices reused from one Newton
// iteration to the next must not go stale: on distorted quad9 and tri6 meshes the cached
// assembly equals an element-by-element assembly through internal_force(type, X, ...), which
// recomputes the reference geometry; two models with different meshes used alternately in one
// process, with the same matrices handed back and forth, give what each gives alone; two
// generalized-alpha integrators stepped alternately give what each gives stepped alone. And the
// factorization kept over a step's Newton iterations (NewtonMatrix::kept_while_contracting)
// reaches full Newton's answer to within the Newton tolerance with fewer factorizations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <iostream>

#include "fem_test_util.hpp"
#include "partita/fem/dynamic_solver.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/kernel.hpp"
#include "partita/fem/linear_solver.hpp"
#include "partita/fem/model.hpp"

namespace partita::fem {
namespace {

// A 1 m x 0.5 m rectangle, 4 x 2 cells, clamped on `left`; `top` and `right` are loaded edges.
const char* kRect = R"(
Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 0.5, 0}; Point(4) = {0, 0.5, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = 5;
Transfinite Curve{2, 4} = 3;
Transfinite Surface{1};
Physical Surface("body") = {1};
Physical Curve("right") = {2};
Physical Curve("top") = {3};
Physical Curve("left") = {4};
)";

// The rectangle's mesh with every node moved by a smooth field of amplitude `amp` (m): curved,
// non-affine elements whose dN/dX differ from element to element and from point to point.
Mesh distorted(const std::string& name, CellShape cells, double amp) {
  const auto dir = test::scratch_dir("assembly_cache_" + name);
  Mesh mesh = read_mesh(
      MeshSource{test::write_file(dir, "rect.geo", kRect), 0.0, 2, cells, SecondOrder::complete});
  for (auto& X : mesh.nodes) {
    const double x = X[0], y = X[1];
    X[0] += amp * std::sin(3.0 * y + 1.0) * x;
    X[1] += amp * std::cos(2.0 * x) * y;
  }
  return mesh;
}

std::unique_ptr<Model> model_on(Mesh mesh, std::shared_ptr<const Material> material) {
  auto m = std::make_unique<Model>(std::move(mesh));
  m->add_region("body", std::move(material), 1000.0);
  m->constrain("left", {true, true, false}, {0, 0, 0});
  m->finalize();
  return m;
}

// A smooth displacement field, large enough for a nonlinear response (strains ~ 10 %).
Eigen::VectorXd displacement(const Model& model, double scale) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n) {
    const auto& X = model.mesh().nodes[n];
    u(static_cast<Eigen::Index>(2 * n)) = scale * X[0] * X[0] * std::cos(X[1]);
    u(static_cast<Eigen::Index>(2 * n + 1)) = scale * (0.5 * X[0] * X[0] + 0.3 * X[0] * X[1]);
  }
  for (std::size_t i = 0; i < model.num_dofs(); ++i)
    if (model.is_prescribed()[i]) u(static_cast<Eigen::Index>(i)) = 0.0;
  return u;
}

// The uncached path: per element, the reference geometry recomputed from X by
// internal_force(type, X, ...), assembled into a dense matrix over the free DOFs.
void reference_assembly(const Model& model, const Material& material, const Eigen::VectorXd& u,
                        Eigen::VectorXd& f, Eigen::MatrixXd& K) {
  const auto nf = static_cast<Eigen::Index>(model.num_free());
  f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  K = Eigen::MatrixXd::Zero(nf, nf);
  const auto& free = model.free_index();
  for (const auto& blk : model.mesh().group("body").blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      Eigen::MatrixXd X(static_cast<Eigen::Index>(npe), 2);
      Eigen::VectorXd ue(static_cast<Eigen::Index>(2 * npe));
      std::vector<int> dofs;
      for (std::size_t a = 0; a < npe; ++a) {
        const std::size_t node = blk.connectivity[e * npe + a];
        for (int c = 0; c < 2; ++c) {
          X(static_cast<Eigen::Index>(a), c) =
              model.mesh().nodes[node][static_cast<std::size_t>(c)];
          dofs.push_back(static_cast<int>(2 * node) + c);
          ue(static_cast<Eigen::Index>(2 * a) + c) = u(dofs.back());
        }
      }
      Eigen::VectorXd fe;
      Eigen::MatrixXd Ke;
      internal_force(blk.type, X, ue, material, blk.ids[e], fe, Ke, Tangent::compute);
      for (std::size_t i = 0; i < dofs.size(); ++i) {
        f(dofs[i]) += fe(static_cast<Eigen::Index>(i));
        for (std::size_t j = 0; j < dofs.size(); ++j) {
          const int fi = free[static_cast<std::size_t>(dofs[i])];
          const int fj = free[static_cast<std::size_t>(dofs[j])];
          if (fi >= 0 && fj >= 0)
            K(fi, fj) += Ke(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        }
      }
    }
  }
}

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(AssemblyCache, TwoDistortedMeshesMatchTheUncachedPathThroughOneMatrix) {
  const std::shared_ptr<const Material> svk(make_saint_venant_kirchhoff(2e6, 1e6));
  const std::shared_ptr<const Material> nh(make_neo_hookean(3e6, 1.5e6));
  const auto a = model_on(distorted("quad9", CellShape::quad, 0.04), svk);
  const auto b = model_on(distorted("tri6", CellShape::simplex, 0.06), nh);
  const Eigen::VectorXd ua = displacement(*a, 0.1), ub = displacement(*b, 0.08);
  {
    // The transfinite quad9 and tri6 meshes have the same nodes, so K has the same size in both
    // but not the same entries (the triangles' diagonals): a reuse check on sizes alone fails.
    SparseMatrix Ka, Kb;
    Eigen::VectorXd fa;
    a->assemble(ua, fa, &Ka);
    b->assemble(ub, fa, &Kb);
    ASSERT_EQ(Ka.rows(), Kb.rows());
    ASSERT_FALSE(same_pattern(Ka, Kb));
  }
  Eigen::VectorXd fa_ref, fb_ref, f;
  Eigen::MatrixXd Ka_ref, Kb_ref;
  reference_assembly(*a, *svk, ua, fa_ref, Ka_ref);
  reference_assembly(*b, *nh, ub, fb_ref, Kb_ref);
  // The same kernel on the same element data, summed in the same element order: equal to
  // round-off (1e-13 of the largest entry); a stale or misplaced geometry, DOF list or slot is
  // an O(1) difference, and a K kept with the other model's pattern would not even fit.
  constexpr double kRoundOff = 1e-13;
  SparseMatrix K;  // one matrix through a, b, a: the pattern must follow the model
  for (int pass = 0; pass < 2; ++pass) {
    a->assemble(ua, f, &K);
    EXPECT_LT(relative_difference(Eigen::MatrixXd(K), Ka_ref), kRoundOff) << "pass " << pass;
    EXPECT_LT(relative_difference(f, fa_ref), kRoundOff) << "pass " << pass;
    b->assemble(ub, f, &K);
    EXPECT_LT(relative_difference(Eigen::MatrixXd(K), Kb_ref), kRoundOff) << "pass " << pass;
    EXPECT_LT(relative_difference(f, fb_ref), kRoundOff) << "pass " << pass;
  }
  // The assembly does not fill a matrix's old values in: a second assembly at another u into
  // the same K gives that u's tangent, not a sum.
  const Eigen::VectorXd ua2 = displacement(*a, -0.05);
  reference_assembly(*a, *svk, ua2, fa_ref, Ka_ref);
  a->assemble(ua, f, &K);
  a->assemble(ua2, f, &K);
  EXPECT_LT(relative_difference(Eigen::MatrixXd(K), Ka_ref), kRoundOff);
}

TEST(AssemblyCache, FollowerTractionPerCurveAndPerModel) {
  const std::shared_ptr<const Material> svk(make_saint_venant_kirchhoff(2e6, 1e6));
  const auto a = model_on(distorted("ft_quad9", CellShape::quad, 0.04), svk);
  const auto b = model_on(distorted("ft_tri6", CellShape::simplex, 0.06), svk);
  auto traction = [](const Model& m) {
    Eigen::VectorXd t = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.num_dofs()));
    for (std::size_t n = 0; n < m.mesh().nodes.size(); ++n) {
      t(static_cast<Eigen::Index>(2 * n)) = 100.0 + 30.0 * std::sin(3.0 * m.mesh().nodes[n][0]);
      t(static_cast<Eigen::Index>(2 * n + 1)) = -250.0 + 40.0 * m.mesh().nodes[n][1];
    }
    return t;
  };
  const Eigen::VectorXd ua = displacement(*a, 0.1), ub = displacement(*b, 0.08);
  const Eigen::VectorXd ta = traction(*a), tb = traction(*b);
  // Each alone, into fresh matrices.
  Eigen::VectorXd fa_top, fa_right, fb_top, f;
  SparseMatrix Ga_top, Ga_right, Gb_top, G;
  a->follower_traction_load("top", ua, ta, fa_top, &Ga_top);
  a->follower_traction_load("right", ua, ta, fa_right, &Ga_right);
  b->follower_traction_load("top", ub, tb, fb_top, &Gb_top);
  ASSERT_GT(fa_top.norm(), 0.0);
  ASSERT_GT((fa_top - fa_right).norm(), 0.1 * fa_top.norm());  // the curves differ
  // Alternating curves and models through one matrix: bitwise the same (the same arithmetic).
  for (int pass = 0; pass < 2; ++pass) {
    a->follower_traction_load("top", ua, ta, f, &G);
    EXPECT_EQ((f - fa_top).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((Eigen::MatrixXd(G) - Eigen::MatrixXd(Ga_top)).cwiseAbs().maxCoeff(), 0.0);
    b->follower_traction_load("top", ub, tb, f, &G);
    EXPECT_EQ((f - fb_top).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((Eigen::MatrixXd(G) - Eigen::MatrixXd(Gb_top)).cwiseAbs().maxCoeff(), 0.0);
    a->follower_traction_load("right", ua, ta, f, &G);
    EXPECT_EQ((f - fa_right).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((Eigen::MatrixXd(G) - Eigen::MatrixXd(Ga_right)).cwiseAbs().maxCoeff(), 0.0);
  }
  // Uniform t = (1, 0) Pa on the straight top edge (1 m) of an undistorted mesh at u = 0: a
  // total force of 1 N/m, as degree-2p Gauss integrates it exactly (round-off: 1e-13). Checks
  // the cached shape functions and weights against the geometry.
  const auto c = model_on(distorted("ft_straight", CellShape::quad, 0.0), svk);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c->num_dofs()));
  Eigen::VectorXd t1 = zero;
  for (std::size_t n = 0; n < c->mesh().nodes.size(); ++n)
    t1(static_cast<Eigen::Index>(2 * n)) = 1.0;
  c->follower_traction_load("top", zero, t1, f);
  double fx = 0.0, fy = 0.0;
  for (Eigen::Index i = 0; i < f.size(); i += 2) {
    fx += f(i);
    fy += f(i + 1);
  }
  EXPECT_NEAR(fx, 1.0, 1e-13);
  EXPECT_NEAR(fy, 0.0, 1e-13);
}

// Two integrators (different meshes, one with a follower load) stepped alternately give
// bitwise what each gives stepped alone: the Newton matrices kept between steps are each
// integrator's own.
TEST(AssemblyCache, TwoIntegratorsSteppedAlternately) {
  const std::shared_ptr<const Material> svk(make_saint_venant_kirchhoff(2e5, 1e5));
  auto run = [&](bool alternate) {
    const auto a = model_on(distorted(alternate ? "ga_a2" : "ga_a1", CellShape::quad, 0.04), svk);
    const auto b =
        model_on(distorted(alternate ? "ga_b2" : "ga_b1", CellShape::simplex, 0.06), svk);
    const Eigen::VectorXd fa = a->gravity_load(Eigen::Vector3d(0.0, -20.0, 0.0));
    const Eigen::VectorXd fb = b->gravity_load(Eigen::Vector3d(0.0, -10.0, 0.0));
    DynamicOptions opt;
    opt.time_step = 0.01;
    opt.rho_inf = 0.8;
    GeneralizedAlpha ga(*a, fa, opt), gb(*b, fb, opt);
    Eigen::VectorXd t = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(b->num_dofs()));
    for (std::size_t n = 0; n < b->mesh().nodes.size(); ++n)
      t(static_cast<Eigen::Index>(2 * n + 1)) = -500.0;
    gb.set_follower_load([&](const Eigen::VectorXd& u, Eigen::VectorXd& g, SparseMatrix* dg) {
      b->follower_traction_load("right", u, t, g, dg);
    });
    const Eigen::VectorXd za = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(a->num_dofs()));
    const Eigen::VectorXd zb = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(b->num_dofs()));
    ga.start(za, za);
    gb.start(zb, zb);
    constexpr int kSteps = 5;
    if (alternate) {
      for (int k = 0; k < kSteps; ++k) {
        ga.step();
        gb.step();
      }
    } else {
      for (int k = 0; k < kSteps; ++k) ga.step();
      for (int k = 0; k < kSteps; ++k) gb.step();
    }
    return std::pair<Eigen::VectorXd, Eigen::VectorXd>(ga.u(), gb.u());
  };
  const auto [ua1, ub1] = run(false);
  const auto [ua2, ub2] = run(true);
  ASSERT_GT(ua1.cwiseAbs().maxCoeff(), 1e-4);  // it moved (m)
  ASSERT_GT(ub1.cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_EQ((ua1 - ua2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((ub1 - ub2).cwiseAbs().maxCoeff(), 0.0);
}

// Modified Newton against full Newton on a soft distorted strip swinging under gravity, with
// and without a follower traction (UMFPACK and CHOLMOD): the same displacements to within what
// the Newton tolerance (1e-10 of the residual) leaves, with fewer factorizations.
TEST(AssemblyCache, KeptFactorizationReachesFullNewtonsAnswer) {
  const std::shared_ptr<const Material> svk(make_saint_venant_kirchhoff(2e5, 1e5));
  for (bool follower : {false, true}) {
    auto run = [&](NewtonMatrix matrix, int& factorizations, int& iterations) {
      const auto m = model_on(distorted(std::string("mn_") + (follower ? "f" : "d") +
                                            (matrix == NewtonMatrix::every_iteration ? "0" : "1"),
                                        CellShape::quad, 0.04),
                              svk);
      DynamicOptions opt;
      opt.time_step = 0.01;
      opt.rho_inf = 0.8;
      opt.newton_matrix = matrix;
      GeneralizedAlpha ga(*m, m->gravity_load(Eigen::Vector3d(0.0, -10.0, 0.0)), opt);
      Eigen::VectorXd t = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m->num_dofs()));
      for (std::size_t n = 0; n < m->mesh().nodes.size(); ++n)
        t(static_cast<Eigen::Index>(2 * n)) = -200.0;  // Pa, pushes the tip edge inwards
      if (follower)
        ga.set_follower_load([&](const Eigen::VectorXd& u, Eigen::VectorXd& g, SparseMatrix* dg) {
          m->follower_traction_load("right", u, t, g, dg);
        });
      const Eigen::VectorXd z = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m->num_dofs()));
      ga.start(z, z);
      iterations = 0;
      for (int k = 0; k < 15; ++k) iterations += static_cast<int>(ga.step().residuals.size()) - 1;
      factorizations = ga.factorizations();
      return Eigen::VectorXd(ga.u());
    };
    int f_full = 0, f_kept = 0, it_full = 0, it_kept = 0;
    const Eigen::VectorXd u_full = run(NewtonMatrix::every_iteration, f_full, it_full);
    const double scale = u_full.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.05) << "the strip must swing into the nonlinear range (m)";
    for (NewtonMatrix kept :
         {NewtonMatrix::kept_while_contracting, NewtonMatrix::kept_across_steps}) {
      const bool across = kept == NewtonMatrix::kept_across_steps;
      const Eigen::VectorXd u_kept = run(kept, f_kept, it_kept);
      // Measured: 1.7e-12 (dead) and 1.3e-12 (follower) relative within a step, 6.1e-12 and
      // 1.2e-11 across steps; the bound leaves 1e-10 x 100 for the residual tolerance's effect
      // on u through the Newton matrix's conditioning.
      const double diff = (u_full - u_kept).cwiseAbs().maxCoeff() / scale;
      EXPECT_LT(diff, 1e-8) << "follower " << follower << " across " << across;
      EXPECT_LT(f_kept, f_full) << "follower " << follower << " across " << across;
      EXPECT_GE(f_kept, across ? 1 : 15);  // within a step: at least one per step
      EXPECT_GE(it_kept, it_full);
      std::cout << "follower " << follower << (across ? ", across steps" : ", within a step")
                << ": full Newton " << it_full << " iterations, " << f_full
                << " factorizations; kept " << it_kept << " iterations, " << f_kept
                << " factorizations; max |du| / max |u| = " << diff << "\n";
    }
  }
}

// CHOLMOD chooses simplicial or supernodal itself (linear_solver.cpp); either way `automatic`
// must still see an indefinite matrix as not positive definite and move to LU, which an LDL^T
// factorization (no failure on negative pivots) would not.
TEST(LinearSolver, AutomaticMovesToLuOnAnIndefiniteMatrixOnly) {
  auto matrix = [](double off) {
    SparseMatrix A(3, 3);
    std::vector<Eigen::Triplet<double>> t = {{0, 0, 2.0}, {1, 1, 2.0}, {2, 2, 2.0}, {0, 1, off},
                                             {1, 0, off}, {1, 2, 0.5}, {2, 1, 0.5}};
    A.setFromTriplets(t.begin(), t.end());
    A.makeCompressed();
    return A;
  };
  const Eigen::Vector3d b(1.0, -2.0, 0.5);
  for (double off : {0.5, 3.0}) {  // eigenvalues all > 0, then one < 0 (det < 0)
    const SparseMatrix A = matrix(off);
    SparseDirectSolver s(LinearSolverKind::automatic);
    s.factorize(A);
    const Eigen::VectorXd x = s.solve(b);
    EXPECT_LT((A * x - b).norm(), 1e-14);
    EXPECT_EQ(s.active(), off < 1.0 ? LinearSolverKind::cholmod : LinearSolverKind::umfpack)
        << "off-diagonal " << off;
  }
}

}  // namespace
}  // namespace partita::fem
