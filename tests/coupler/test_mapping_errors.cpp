// Data mapping: every refused input, with the message text that tells the user what to fix.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "coupler/mapping/mapping.hpp"
#include "mapping_fixtures.hpp"
#include "partita/common/error.hpp"

namespace partita::coupler::mapping::test {
namespace {

// The message of the exception `f` throws, which must be of type E.
template <class E, class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return {};
  }
  ADD_FAILURE() << "no exception";
  return {};
}

std::string config_error(const PointCloud& from, const PointCloud& to, const Options& o) {
  return message_of<ConfigError>([&] { Mapping m(from, to, o); });
}

::testing::AssertionResult contains(const std::string& message, const std::string& part) {
  if (message.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "message \"" << message << "\" lacks \"" << part << "\"";
}

const PointCloud kGood = circle(10, 0.05, 0.0);

TEST(MappingErrors, EmptyPointSets) {
  PointCloud empty;
  EXPECT_TRUE(contains(config_error(empty, kGood, {}), "the mesh mapped from has no points"));
  EXPECT_TRUE(contains(config_error(kGood, empty, {}), "the mesh mapped to has no points"));
}

TEST(MappingErrors, DimensionNotTwoOrThreeOrMismatched) {
  PointCloud d4 = kGood;
  d4.dim = 4;
  d4.cell_vertices = 0;
  d4.cells.clear();
  d4.coords.resize(8);
  EXPECT_TRUE(
      contains(config_error(d4, kGood, {}), "the mesh mapped from has dim = 4; accepted: 2 or 3"));
  const std::string msg = config_error(kGood, surface3d(2), {});
  EXPECT_TRUE(contains(msg, "the mesh mapped from has dim = 2 but the mesh mapped to has dim = 3"));
}

TEST(MappingErrors, CoordinateCountNotAMultipleOfDim) {
  PointCloud odd;
  odd.coords = {0, 0, 1, 0, 2};
  EXPECT_TRUE(contains(config_error(kGood, odd, {}),
                       "the mesh mapped to has 5 coordinates, not a multiple of dim = 2"));
}

TEST(MappingErrors, NonFiniteCoordinates) {
  PointCloud bad = kGood;
  bad.coords[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(contains(config_error(bad, kGood, {}),
                       "the mesh mapped from has a non-finite coordinate at point 3"));
  bad.coords[7] = INFINITY;
  EXPECT_TRUE(contains(config_error(kGood, bad, {}), "non-finite coordinate at point 3"));
}

TEST(MappingErrors, DuplicatePointsForRbfNameTheIndicesAndCoordinates) {
  PointCloud dup;
  dup.coords = {0, 0, 1, 0, 0.5, 0.25, 1, 0};
  for (Method m : {Method::rbf_thin_plate, Method::rbf_wendland_c2}) {
    const std::string msg = config_error(dup, kGood, options(m));
    EXPECT_TRUE(contains(msg, "the mesh mapped from has points 1 and 3 at (1, 0)")) << msg;
    EXPECT_TRUE(contains(msg, "Remove the duplicate point"));
    // Conservative: the RBF system is built on `to`.
    EXPECT_TRUE(contains(config_error(kGood, dup, options(m, Constraint::conservative)),
                         "the mesh mapped to has points 1 and 3"));
  }
  // Nearest neighbour does not mind: the first of the two is taken.
  EXPECT_NO_THROW(Mapping(dup, kGood, options(Method::nearest_neighbor)));
}

TEST(MappingErrors, CellsOutOfRangeDegenerateOrOfTheWrongKind) {
  PointCloud c = kGood;
  c.cells[5] = 10;
  EXPECT_TRUE(contains(config_error(c, kGood, options(Method::nearest_projection)),
                       "the mesh mapped from: cell 2 refers to point 10, but the mesh has 10 "
                       "points (indices 0..9)"));
  c = kGood;
  c.cells[1] = c.cells[0];
  EXPECT_TRUE(contains(config_error(kGood, c, options(Method::nearest_projection)),
                       "the mesh mapped to: cell 0 is degenerate (zero length"));
  c = kGood;
  c.cell_vertices = 3;
  EXPECT_TRUE(
      contains(config_error(c, kGood, {}), "cell_vertices = 3 in dim 2; accepted: 2 (segments)"));
  c = kGood;
  c.cells.pop_back();
  EXPECT_TRUE(contains(config_error(c, kGood, {}), "19 cell indices, not a positive multiple"));
  PointCloud flat = surface3d(2);
  flat.cells[2] = flat.cells[1];
  EXPECT_TRUE(contains(config_error(flat, flat, options(Method::nearest_projection)),
                       "cell 0 is degenerate (zero area"));
}

TEST(MappingErrors, ProjectionWithoutTheCellsItNeedsSaysWhichMesh) {
  const PointCloud bare = circle(10, 0.05, 0.1, false);
  EXPECT_TRUE(contains(config_error(bare, kGood, options(Method::nearest_projection)),
                       "nearest-projection consistent needs cells (segments) on the mesh mapped "
                       "from, which has none"));
  EXPECT_TRUE(contains(
      config_error(kGood, bare, options(Method::nearest_projection, Constraint::conservative)),
      "nearest-projection conservative needs cells (segments) on the mesh "
      "mapped to"));
  // The other side's cells are not needed.
  EXPECT_NO_THROW(Mapping(kGood, bare, options(Method::nearest_projection)));
  EXPECT_NO_THROW(
      Mapping(bare, kGood, options(Method::nearest_projection, Constraint::conservative)));
}

TEST(MappingErrors, RbfOptions) {
  Options o = options(Method::rbf_wendland_c2);
  o.support_radius = -1.0;
  EXPECT_TRUE(contains(config_error(kGood, kGood, o), "support_radius = -1"));
  o.support_radius = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(contains(config_error(kGood, kGood, o), "support_radius"));
  Options tps = options(Method::rbf_thin_plate);
  tps.polynomial = false;
  EXPECT_TRUE(contains(config_error(kGood, kGood, tps), "rbf-thin-plate needs polynomial = true"));
  // Wendland without the polynomial: a target with no source point in the support would get 0.
  Options bare = options(Method::rbf_wendland_c2);
  bare.polynomial = false;
  bare.support_radius = 0.01;
  PointCloud far = kGood;
  far.coords[0] += 1.0;
  EXPECT_TRUE(contains(config_error(kGood, far, bare),
                       "the mesh mapped to has point 0 at (1.35, 0.2) with no point of the mesh "
                       "mapped from within the Wendland support radius"));
  bare.support_radius = 2.0;
  EXPECT_NO_THROW(Mapping(kGood, far, bare));
}

TEST(MappingErrors, DenseRbfTooLarge) {
  PointCloud big;
  for (std::size_t i = 0; i <= kMaxDenseRbfPoints; ++i)
    big.coords.insert(big.coords.end(), {std::cos(1e-3 * i) * (1 + 1e-4 * i), std::sin(1e-3 * i)});
  EXPECT_TRUE(contains(config_error(big, kGood, options(Method::rbf_thin_plate)),
                       "rbf-thin-plate on 8001 points of the mesh mapped from needs a dense"));
}

TEST(MappingErrors, ApplyWithTheWrongSize) {
  const Mapping m(kGood, circle(7, 0.05, 0.2), options(Method::nearest_neighbor));
  std::vector<double> out;
  const std::vector<double> in(19);
  EXPECT_TRUE(contains(message_of<std::invalid_argument>([&] { m.apply(in, 2, out); }),
                       "got 19 values, expected 10 points x 2 components = 20"));
  EXPECT_TRUE(
      contains(message_of<std::invalid_argument>([&] { m.apply(in, 0, out); }), "components = 0"));
  m.apply(std::vector<double>(30), 3, out);
  EXPECT_EQ(out.size(), 21u);
}

TEST(MappingErrors, UnknownNamesListTheAcceptedOnesAndTheNearest) {
  const std::string msg = message_of<ConfigError>([] { method_from("rbf-thin-plates"); });
  EXPECT_TRUE(contains(msg, "unknown mapping method `rbf-thin-plates`"));
  EXPECT_TRUE(contains(
      msg, "`nearest-neighbor`, `nearest-projection`, `rbf-wendland-c2`, `rbf-thin-plate`"));
  EXPECT_TRUE(contains(msg, "Did you mean `rbf-thin-plate`?"));
  EXPECT_TRUE(contains(message_of<ConfigError>([] { constraint_from("conservativ"); }),
                       "Did you mean `conservative`?"));
}

}  // namespace
}  // namespace partita::coupler::mapping::test
