// Data mapping on the interfaces it is made for: the outline of Turek-Hron's flag sampled as a
// fluid and as a solid sample it, mapped both ways, and the order of the interpolation error
// measured over refinements of a circle.
#include <gtest/gtest.h>

#include <cstdio>

#include "coupler/mapping/mapping.hpp"
#include "mapping_fixtures.hpp"
#include "partita/common/error.hpp"

namespace partita::coupler::mapping::test {
namespace {

// The flag's first bending mode, tip deflection A: u_y = A xi^2 (3 - xi) / 2, xi = (x - 0.25)/L
// (a cantilever under a tip load), and the sections rotate with it: u_x = -(y - 0.2) u_y'(x).
constexpr double kA = 0.03, kL = 0.35;  // m
std::vector<double> bending(const double* x) {
  const double xi = (x[0] - 0.25) / kL;
  const double slope = kA * (6 * xi - 3 * xi * xi) / (2 * kL);
  return {-(x[1] - 0.2) * slope, kA * xi * xi * (3 - xi) / 2};
}
// Bounds along the sides of the outline: |u''| <= 3A/L^2 (u_y'' at xi = 0; u_x'' on the long
// sides is 0.01 * 3A/L^3, smaller; on the short sides u is linear in y), |u'| <= 3A/(2L).
constexpr double kSecond = 3 * kA / (kL * kL), kFirst = 3 * kA / (2 * kL);

// Solid: element nodes 0.35/64 m apart along the flag (136 points, with segments). Fluid:
// immersed-boundary points 2.5e-3 m apart (296 points, no cells), like a grid of D/40.
const double kSolidH = 0.35 / 64, kFluidH = 2.5e-3;

TEST(MappingFlag, DisplacementsFromTheSolidToTheFluid) {
  const PointCloud solid = flag_outline(kSolidH), fluid = flag_outline(kFluidH, false);
  ASSERT_EQ(solid.points(), 136u);
  ASSERT_EQ(fluid.points(), 296u);
  const auto u = sample(solid, bending), exact = sample(fluid, bending);
  // The fluid points lie on the solid's segments, so projection is linear interpolation along
  // each side: |error| <= h^2/8 max|u''| (closed form); nearest neighbour: <= h/2 max|u'|.
  const double nn = max_diff(map(solid, fluid, options(Method::nearest_neighbor), u, 2), exact);
  const double pr = max_diff(map(solid, fluid, options(Method::nearest_projection), u, 2), exact);
  const double tps = max_diff(map(solid, fluid, options(Method::rbf_thin_plate), u, 2), exact);
  const double wc2 = max_diff(map(solid, fluid, options(Method::rbf_wendland_c2), u, 2), exact);
  std::printf("flag solid->fluid max error: nn %.3g pr %.3g tps %.3g wc2 %.3g (bounds %.3g %.3g)\n",
              nn, pr, tps, wc2, kSolidH / 2 * kFirst, kSolidH * kSolidH / 8 * kSecond);
  EXPECT_LE(nn, kSolidH / 2 * kFirst);
  EXPECT_LE(pr, kSolidH * kSolidH / 8 * kSecond);
  EXPECT_GT(pr, 0.0);  // the cubic is not linear: the bound is met, not trivially
  // RBF: no closed-form bound. Measured: thin-plate 5.5e-6 (largest at the clamped corner,
  // u_x), asserted below 1e-5 (margin 1.8); Wendland C2 with the automatic radius (0.027 m, five
  // solid spacings) 1.2e-4, below 2.5e-4 (margin 2): the saturation of a stationary radius (see
  // MappingOrder below); with a radius of the flag's size, 0.4 m, 2.1e-6, below projection's bound.
  EXPECT_LE(tps, 1e-5);
  EXPECT_LE(wc2, 2.5e-4);
  Options wide = options(Method::rbf_wendland_c2);
  wide.support_radius = 0.4;
  EXPECT_LE(max_diff(map(solid, fluid, wide, u, 2), exact), kSolidH * kSolidH / 8 * kSecond);
}

TEST(MappingFlag, ForcesFromTheFluidToTheSolid) {
  const PointCloud solid = flag_outline(kSolidH), fluid = flag_outline(kFluidH, false);
  // Nodal forces of a pressure p = 100 + 400 xi Pa on the outline (h * p * outward normal) plus
  // a shear along it: smooth, with a net force and moment.
  std::vector<double> f;
  for (std::size_t i = 0; i < fluid.points(); ++i) {
    const double x = fluid.coords[2 * i], y = fluid.coords[2 * i + 1];
    const double p = 100 + 400 * (x - 0.25) / kL;
    double nx = 0, ny = 0;
    if (std::abs(y - 0.19) < 1e-12)
      ny = -1;
    else if (std::abs(y - 0.21) < 1e-12)
      ny = 1;
    else
      nx = x > 0.4 ? 1 : -1;
    f.push_back(-kFluidH * p * nx + kFluidH * 5.0 * ny);
    f.push_back(-kFluidH * p * ny);
  }
  double sum_abs = 0.0;
  for (double v : f) sum_abs += std::abs(v);
  for (Method m : {Method::nearest_neighbor, Method::nearest_projection, Method::rbf_thin_plate,
                   Method::rbf_wendland_c2}) {
    const auto out = map(fluid, solid, options(m, Constraint::conservative), f, 2);
    double fx[2] = {0, 0}, fy[2] = {0, 0}, mz[2] = {0, 0};
    for (int side = 0; side < 2; ++side) {
      const PointCloud& c = side ? solid : fluid;
      const auto& v = side ? out : f;
      for (std::size_t i = 0; i < c.points(); ++i) {
        fx[side] += v[2 * i];
        fy[side] += v[2 * i + 1];
        mz[side] += c.coords[2 * i] * v[2 * i + 1] - c.coords[2 * i + 1] * v[2 * i];
      }
    }
    // Round-off of ~300-term sums: 1e-12 of sum |f| (measured below 1e-15).
    EXPECT_NEAR(fx[1], fx[0], 1e-12 * sum_abs) << to_string(m);
    EXPECT_NEAR(fy[1], fy[0], 1e-12 * sum_abs) << to_string(m);
    // The fluid points lie on the solid's segments: projection keeps the moment too.
    if (m != Method::nearest_neighbor) {
      EXPECT_NEAR(mz[1], mz[0], 1e-12 * sum_abs) << to_string(m);
    }
    std::printf("flag fluid->solid %s: dFx %.2g dFy %.2g dM %.2g (sum|f| %.3g, M %.4g)\n",
                to_string(m).c_str(), fx[1] - fx[0], fy[1] - fy[0], mz[1] - mz[0], sum_abs, mz[0]);
  }
}

TEST(MappingFlag, TheFluidSideHasNoCellsForProjection) {
  const PointCloud solid = flag_outline(kSolidH), fluid = flag_outline(kFluidH, false);
  // Consistent fluid -> solid by projection needs cells on the fluid's points: refused; RBF
  // does it and reproduces the bending mode to the same accuracy as the other way.
  EXPECT_THROW(Mapping(fluid, solid, options(Method::nearest_projection)), ConfigError);
  const auto out = map(fluid, solid, options(Method::rbf_thin_plate), sample(fluid, bending), 2);
  EXPECT_LE(max_diff(out, sample(solid, bending)), kFluidH * kFluidH / 8 * kSecond);
}

// Order of the interpolation error: a smooth field sin(40x) cos(30y) (m^-1) sampled on a circle
// of radius 0.05 m at N = 32..256 points (projection from its polyline), evaluated at 301 points
// on the true circle. Order = least-squares slope of log(error) against log(h).
double measured_order(const Options& o, std::vector<double>* errors = nullptr) {
  const Field f = [](const double* x) {
    return std::vector<double>{std::sin(40 * x[0]) * std::cos(30 * x[1])};
  };
  const PointCloud to = circle(301, 0.05, 0.123, false);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int k = 0;
  for (int n : {32, 64, 128, 256}) {
    const PointCloud from = circle(n, 0.05, 0.0);
    const double e = max_diff(map(from, to, o, sample(from, f), 1), sample(to, f));
    if (errors) errors->push_back(e);
    const double x = std::log(1.0 / n), y = std::log(e);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++k;
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

TEST(MappingOrder, NearestNeighborIsFirstOrder) {
  // Measured 0.96; pairwise 0.91-1.04.
  EXPECT_NEAR(measured_order(options(Method::nearest_neighbor)), 1.0, 0.1);
}

TEST(MappingOrder, ProjectionIsSecondOrder) {
  // Measured 1.99 (chord interpolation and the O(h^2) gap between chord and circle).
  EXPECT_NEAR(measured_order(options(Method::nearest_projection)), 2.0, 0.1);
}

TEST(MappingOrder, ThinPlateSplineIsThirdOrderHere) {
  // Measured 3.04 (pairs 3.10, 3.02, 2.99), above projection's 2 on the same points.
  EXPECT_NEAR(measured_order(options(Method::rbf_thin_plate)), 3.0, 0.2);
}

TEST(MappingOrder, WendlandFixedRadiusIsFourthOrderAutomaticRadiusSaturates) {
  // Fixed support radius 0.03 m (non-stationary): measured 4.01. With the automatic radius
  // (5 spacings, stationary: the support shrinks with h) the error stops falling at 6.5e-4,
  // as stationary RBF interpolation does (Wendland 2005): a fixed radius in metres
  // is the choice for accuracy, the automatic one for a cost that stays linear in N.
  Options fixed = options(Method::rbf_wendland_c2);
  fixed.support_radius = 0.03;
  EXPECT_NEAR(measured_order(fixed), 4.0, 0.2);
  std::vector<double> e;
  measured_order(options(Method::rbf_wendland_c2), &e);
  EXPECT_LT(e.back(), 1e-3);        // measured 6.5e-4 at N = 256
  EXPECT_GT(e.back(), 0.5 * e[1]);  // and 6.8e-4 at N = 64: saturated
}

}  // namespace
}  // namespace partita::coupler::mapping::test
