// Data mapping: exactness on the fields each method is built to reproduce (constants; linear
// fields for projection and RBF with the polynomial), conservation of total force and moment by
// the conservative variants, and the polynomial reduction on degenerate (straight, flat) sets.
//
// Tolerance of the exactness tests, 1e-12 relative: in exact arithmetic the error is zero
// (projection: barycentric weights summing to one; RBF: a linear field is the polynomial part
// with alpha = 0). What is left is round-off: a few ulps per weight for projection, and for the
// dense RBF the LU's backward error times the growth through A^{-1} on sets of a few hundred
// scaled points. Measured worst case over these tests: 6.1e-15 (Wendland C2), a margin of 160.
#include <gtest/gtest.h>

#include <numeric>

#include "coupler/mapping/mapping.hpp"
#include "mapping_fixtures.hpp"
#include "partita/common/error.hpp"

namespace partita::coupler::mapping::test {
namespace {

constexpr double kExact = 1e-12;  // see the header comment

std::vector<double> linear2d(const double* x) {
  return {1.0 + 2.0 * x[0] - 3.0 * x[1], -0.5 + x[0] + 4.0 * x[1]};
}
std::vector<double> linear3d(const double* x) {
  return {1.0 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2], -0.5 + x[0] + 4.0 * x[1] - 2.0 * x[2]};
}
std::vector<double> constant(const double*) { return {3.25, -1.5}; }

// max |out - exact| / max |exact|, with a trace naming the method.
double relative_error(const PointCloud& from, const PointCloud& to, const Options& o,
                      const Field& f) {
  const auto out = map(from, to, o, sample(from, f), 2);
  const auto exact = sample(to, f);
  return max_diff(out, exact) / max_abs(exact);
}

const std::vector<Options> kLinearExact = {
    options(Method::nearest_projection), options(Method::rbf_thin_plate),
    options(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::dense),
    options(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::sparse)};
const std::vector<Options> kRbf = {
    options(Method::rbf_thin_plate),
    options(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::dense),
    options(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::sparse)};

std::string label(const Options& o) {
  return to_string(o.method) + (o.solver == RbfSolver::sparse  ? " (sparse)"
                                : o.solver == RbfSolver::dense ? " (dense)"
                                                               : "");
}

TEST(MappingExactness, LinearFieldOnACurveIn2D) {
  // Targets on the source's segments, so that projection is exact too (off the polyline it
  // would return the value at the projected point).
  const PointCloud from = circle(60, 0.05, 0.1);
  const PointCloud to = points_on_cells(from, 45, 7);
  for (const auto& o : kLinearExact)
    EXPECT_LT(relative_error(from, to, o, linear2d), kExact) << label(o);
}

TEST(MappingExactness, LinearFieldOnScatteredPointsIn2D) {
  const PointCloud from = scattered2d(200, 1), to = scattered2d(150, 2);
  for (const auto& o : kRbf) EXPECT_LT(relative_error(from, to, o, linear2d), kExact) << label(o);
}

TEST(MappingExactness, LinearFieldOnATriangulatedSurfaceIn3D) {
  const PointCloud from = surface3d(12);
  const PointCloud to = points_on_cells(from, 120, 3);
  for (const auto& o : kLinearExact)
    EXPECT_LT(relative_error(from, to, o, linear3d), kExact) << label(o);
  // RBF also off the surface: the polynomial is the full linear one (the surface is curved).
  PointCloud off = to;
  for (std::size_t i = 2; i < off.coords.size(); i += 3) off.coords[i] += 0.05;
  for (const auto& o : kRbf) EXPECT_LT(relative_error(from, off, o, linear3d), kExact) << label(o);
}

TEST(MappingExactness, ConstantsByEveryMethod) {
  const std::vector<Options> all = {
      options(Method::nearest_neighbor), options(Method::nearest_projection),
      options(Method::rbf_thin_plate), options(Method::rbf_wendland_c2)};
  // Off-curve targets: a constant survives any projection.
  const PointCloud from2 = circle(50, 0.05, 0.0), to2 = circle(37, 0.051, 0.3);
  const PointCloud from3 = surface3d(8);
  PointCloud to3d = surface3d(5);
  for (std::size_t i = 2; i < to3d.coords.size(); i += 3) to3d.coords[i] += 0.01;
  for (const auto& o : all) {
    EXPECT_LT(relative_error(from2, to2, o, constant), kExact) << label(o) << " 2D";
    EXPECT_LT(relative_error(from3, to3d, o, constant), kExact) << label(o) << " 3D";
  }
}

// Conservative: total force and (where the transposed operator reproduces linear fields at the
// source points) total moment kept. Tolerance 1e-12 of sum |f|: the sums are of O(100) terms,
// each exact up to a few ulps.
struct Loads {
  std::vector<double> force, moment;  // moment about the origin; 1 component in 2D, 3 in 3D
};

Loads loads(const PointCloud& c, const std::vector<double>& f) {
  const auto dim = static_cast<std::size_t>(c.dim);
  Loads l{std::vector<double>(dim, 0.0), std::vector<double>(dim == 2 ? 1 : 3, 0.0)};
  for (std::size_t i = 0; i < c.points(); ++i) {
    const double* x = &c.coords[i * dim];
    const double* fi = &f[i * dim];
    for (std::size_t d = 0; d < dim; ++d) l.force[d] += fi[d];
    if (dim == 2) {
      l.moment[0] += x[0] * fi[1] - x[1] * fi[0];
    } else {
      l.moment[0] += x[1] * fi[2] - x[2] * fi[1];
      l.moment[1] += x[2] * fi[0] - x[0] * fi[2];
      l.moment[2] += x[0] * fi[1] - x[1] * fi[0];
    }
  }
  return l;
}

std::vector<double> random_forces(std::size_t n, int dim, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> f(n * static_cast<std::size_t>(dim));
  for (double& x : f) x = u(g);
  return f;
}

void expect_conserved(const PointCloud& from, const PointCloud& to, Method method, bool moment_too,
                      const std::string& what) {
  const Options o = options(method, Constraint::conservative);
  const auto in = random_forces(from.points(), from.dim, 11);
  const auto out = map(from, to, o, in, from.dim);
  const Loads a = loads(from, in), b = loads(to, out);
  double scale = 0.0;
  for (double x : in) scale += std::abs(x);
  for (std::size_t d = 0; d < a.force.size(); ++d)
    EXPECT_LT(std::abs(a.force[d] - b.force[d]), 1e-12 * scale) << to_string(method) << " " << what;
  if (!moment_too) return;
  for (std::size_t d = 0; d < a.moment.size(); ++d)
    EXPECT_LT(std::abs(a.moment[d] - b.moment[d]), 1e-12 * scale)
        << to_string(method) << " moment " << what;
}

TEST(MappingConservation, ForceByEveryMethodMomentByTheLinearOnesIn2D) {
  // Conservative projection needs cells on `to`. The moment is kept when the `from` points lie
  // on `to`'s cells (the transposed operator then reproduces x at them): forces sampled at
  // points of the polyline, as a fluid samples an immersed boundary.
  const PointCloud to = circle(50, 0.05, 0.0);
  const PointCloud from = points_on_cells(to, 80, 5);
  expect_conserved(from, to, Method::nearest_neighbor, false, "2D");
  expect_conserved(from, to, Method::nearest_projection, true, "2D");
  expect_conserved(from, to, Method::rbf_thin_plate, true, "2D");
  expect_conserved(from, to, Method::rbf_wendland_c2, true, "2D");
  // RBF keeps the moment from anywhere: off the polyline.
  const PointCloud off = circle(80, 0.052, 0.2, false);
  expect_conserved(off, to, Method::rbf_thin_plate, true, "2D off the curve");
  expect_conserved(off, to, Method::rbf_wendland_c2, true, "2D off the curve");
  expect_conserved(off, to, Method::nearest_projection, false, "2D off the curve");
}

TEST(MappingConservation, ForceByEveryMethodMomentByTheLinearOnesIn3D) {
  const PointCloud to = surface3d(10);
  const PointCloud from = points_on_cells(to, 150, 9);
  expect_conserved(from, to, Method::nearest_neighbor, false, "3D");
  expect_conserved(from, to, Method::nearest_projection, true, "3D");
  expect_conserved(from, to, Method::rbf_thin_plate, true, "3D");
  expect_conserved(from, to, Method::rbf_wendland_c2, true, "3D");
}

TEST(MappingConservation, NearestNeighborMovesEachForceToOnePoint) {
  // from point 0 at (0,0), 1 at (1,0); to points at (0.1,0) and (0.8,0): forces go unsplit.
  PointCloud from, to;
  from.coords = {0, 0, 1, 0};
  to.coords = {0.1, 0, 0.8, 0};
  const auto out =
      map(from, to, options(Method::nearest_neighbor, Constraint::conservative), {1, 2, 3, 4}, 2);
  EXPECT_EQ(out, (std::vector<double>{1, 2, 3, 4}));
  const auto swapped = map(from, to, options(Method::nearest_neighbor), {1, 2, 3, 4}, 2);
  EXPECT_EQ(swapped, (std::vector<double>{1, 2, 3, 4}));
}

TEST(MappingDegenerate, StraightFlagEdgeDropsThePolynomialDirectionItCannotSee) {
  // The top edge of the flag: all points on y = 0.21. P = [1 x y] has rank 2 there; the mapping
  // keeps 1 and the direction along the edge, and still reproduces a linear field on the edge.
  PointCloud from, to;
  for (int i = 0; i <= 40; ++i) from.coords.insert(from.coords.end(), {0.25 + 0.35 * i / 40, 0.21});
  for (int i = 0; i < 27; ++i) to.coords.insert(to.coords.end(), {0.251 + 0.348 * i / 26, 0.21});
  for (const auto& o : kRbf) {
    const Mapping m(from, to, o);
    EXPECT_EQ(m.polynomial_terms(), 2) << label(o);
    EXPECT_LT(relative_error(from, to, o, linear2d), kExact) << label(o);
  }
  // A tilted straight line: the dropped direction is not a coordinate axis.
  PointCloud tilted_from = from, tilted_to = to;
  for (PointCloud* c : {&tilted_from, &tilted_to})
    for (std::size_t i = 0; i < c->coords.size(); i += 2) c->coords[i + 1] = 0.5 * c->coords[i];
  const Mapping t(tilted_from, tilted_to, options(Method::rbf_thin_plate));
  EXPECT_EQ(t.polynomial_terms(), 2);
  EXPECT_LT(relative_error(tilted_from, tilted_to, options(Method::rbf_thin_plate), linear2d),
            kExact);
}

TEST(MappingDegenerate, FlatAndStraightSetsIn3D) {
  PointCloud plane = surface3d(6), line;
  for (std::size_t i = 2; i < plane.coords.size(); i += 3) plane.coords[i] = 0.4;
  const PointCloud on_plane = points_on_cells(plane, 30, 4);
  line.dim = 3;
  for (int i = 0; i < 20; ++i)
    line.coords.insert(line.coords.end(), {0.1 * i, 0.05 * i, -0.02 * i});
  PointCloud on_line = line;
  on_line.coords.resize(on_line.coords.size() - 3);
  for (std::size_t i = 0; i < on_line.coords.size(); ++i) on_line.coords[i] *= 1.03;
  for (const auto& o : kRbf) {
    EXPECT_EQ(Mapping(plane, on_plane, o).polynomial_terms(), 3) << label(o);
    EXPECT_LT(relative_error(plane, on_plane, o, linear3d), kExact) << label(o) << " plane";
    EXPECT_EQ(Mapping(line, on_line, o).polynomial_terms(), 2) << label(o);
    EXPECT_LT(relative_error(line, on_line, o, linear3d), kExact) << label(o) << " line";
  }
  EXPECT_EQ(Mapping(surface3d(6), on_plane, options(Method::rbf_thin_plate)).polynomial_terms(), 4);
}

TEST(MappingRbf, DenseAndSparseWendlandAgree) {
  const PointCloud from = scattered2d(300, 3), to = scattered2d(100, 4);
  const Field f = [](const double* x) {
    return std::vector<double>{std::sin(3 * x[0]) * std::cos(2 * x[1])};
  };
  const auto in = sample(from, f);
  const Mapping dense(from, to,
                      options(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::dense));
  const Mapping sparse(from, to,
                       options(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::sparse));
  EXPECT_FALSE(dense.sparse_solver());
  EXPECT_TRUE(sparse.sparse_solver());
  EXPECT_DOUBLE_EQ(dense.support_radius(), sparse.support_radius());
  std::vector<double> a, b;
  dense.apply(in, 1, a);
  sparse.apply(in, 1, b);
  // Two LU factorizations of the same matrix agree to about its condition times eps; measured
  // 3e-15 here and 1.6e-11 for the transposed pair below (the automatic radius on random points
  // covers much of the square, so A is poorly conditioned): a margin of 6 on the worse one.
  EXPECT_LT(max_diff(a, b), 1e-10);
  // The same for the conservative (transposed) operator.
  const auto in2 = sample(to, f);
  const Mapping dc(to, from,
                   options(Method::rbf_wendland_c2, Constraint::conservative, RbfSolver::dense));
  const Mapping sc(to, from,
                   options(Method::rbf_wendland_c2, Constraint::conservative, RbfSolver::sparse));
  dc.apply(in2, 1, a);
  sc.apply(in2, 1, b);
  EXPECT_LT(max_diff(a, b), 1e-10);
}

TEST(MappingRbf, ConservativeIsTheTransposeOfTheReverseConsistent) {
  // <Mc^T f, g>_to == <f, Mc g>_from for every method: the definition in mapping.hpp.
  const PointCloud a = circle(40, 0.05, 0.0), b = circle(29, 0.05, 0.4);
  const auto f = random_forces(a.points(), 1, 1), g = random_forces(b.points(), 1, 2);
  for (Method m : {Method::nearest_neighbor, Method::nearest_projection, Method::rbf_thin_plate,
                   Method::rbf_wendland_c2}) {
    const auto cf = map(a, b, options(m, Constraint::conservative), f, 1);  // on b
    const auto cg = map(b, a, options(m, Constraint::consistent), g, 1);    // on a
    const double lhs = std::inner_product(cf.begin(), cf.end(), g.begin(), 0.0);
    const double rhs = std::inner_product(f.begin(), f.end(), cg.begin(), 0.0);
    EXPECT_NEAR(lhs, rhs, 1e-12 * (std::abs(lhs) + 1.0)) << to_string(m);
  }
}

TEST(MappingProjection, BeyondTheEndsOfAnOpenPolylineTheValueIsTheEndPoints) {
  // Segments (0,0)-(1,0)-(2,0); f = 10 x + 1 at the nodes. Targets at x = -0.5 (beyond the
  // start), 1.25 at y = 0.3 (off the line, projects to x = 1.25) and 3 (beyond the end).
  PointCloud line;
  line.coords = {0, 0, 1, 0, 2, 0};
  line.cell_vertices = 2;
  line.cells = {0, 1, 1, 2};
  PointCloud to;
  to.coords = {-0.5, 0.1, 1.25, 0.3, 3, 0};
  const auto out = map(line, to, options(Method::nearest_projection), {1, 11, 21}, 1);
  EXPECT_DOUBLE_EQ(out[0], 1.0);
  EXPECT_DOUBLE_EQ(out[1], 13.5);
  EXPECT_DOUBLE_EQ(out[2], 21.0);
}

TEST(MappingRbf, ASupportRadiusFarLargerThanTheMeshIsANumericalError) {
  // rho = 1e4 m on points 0.05 m apart: every phi is 1 - O(1e-11), A is singular to working
  // precision and the dense path says so instead of returning noise.
  Options o = options(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::dense);
  o.support_radius = 1e4;
  const PointCloud c = circle(20, 0.05, 0.0);
  EXPECT_THROW(Mapping(c, c, o), NumericalError);
}

TEST(MappingNames, RoundTripAndDefaults) {
  for (const auto& n : method_names()) EXPECT_EQ(to_string(method_from(n)), n);
  for (const auto& n : constraint_names()) EXPECT_EQ(to_string(constraint_from(n)), n);
  EXPECT_EQ(method_names().size(), 4u);
  const Options o;
  EXPECT_EQ(o.method, Method::rbf_thin_plate);
  EXPECT_EQ(o.constraint, Constraint::consistent);
  EXPECT_TRUE(o.polynomial);
}

}  // namespace
}  // namespace partita::coupler::mapping::test
