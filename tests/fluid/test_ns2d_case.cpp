// Case-file errors of partita-fluid2d name the file, the key, the value and the fix.
#include <gtest/gtest.h>

#include "partita/common/error.hpp"
#include "partita/ns2d/case.hpp"

using namespace partita::ns2d;

namespace {

const char* kCase = R"(
[fluid]
density = 1000.0
kinematic_viscosity = 1.0e-3
[grid]
origin = [0.0, 0.0]
size = [2.5, 0.41]
cells = [50, 10]
[boundary]
west = "inflow"
east = "%EAST%"
south = "wall"
north = "wall"
[inflow]
profile = "parabolic"
mean_velocity = 0.2
[time]
end = 1.0
)";

std::string case_text(const std::string& east) {
  std::string s = kCase;
  s.replace(s.find("%EAST%"), 6, east);
  return s;
}

std::string error_of(const std::string& text) {
  try {
    read_case(partita::Config::parse(text, "case.toml"));
  } catch (const partita::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(Ns2dCase, ReadsAValidCase) {
  const auto spec = read_case(partita::Config::parse(case_text("outflow"), "case.toml"));
  EXPECT_EQ(spec.nx, 50);
  EXPECT_EQ(spec.bc[Side::east], BoundaryKind::outflow);
  EXPECT_NEAR(spec.bc.inflow(0.205, 10.0), 0.3, 1e-12);  // peak 1.5 Ubar at mid-channel
}

TEST(Ns2dCase, MisspelledBoundaryKindNamesKeyValueAndNearest) {
  const std::string msg = error_of(case_text("outflw"));
  EXPECT_NE(msg.find("case.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("`boundary.east`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"outflw\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("Did you mean `outflow`?"), std::string::npos) << msg;
}

TEST(Ns2dCase, InflowWithoutOutflowIsRejected) {
  const std::string msg = error_of(case_text("wall"));
  EXPECT_NE(msg.find("needs an `outflow`"), std::string::npos) << msg;
}

TEST(Ns2dCase, BadCellOverrideIsAnError) {
  auto spec = read_case(partita::Config::parse(case_text("outflow"), "case.toml"));
  EXPECT_THROW(override_cells(spec, "500by82"), partita::ConfigError);
  override_cells(spec, "100x20");
  EXPECT_EQ(spec.ny, 20);
}

namespace {
std::string stretched_text(const std::string& grid_lines) {
  std::string s = case_text("outflow");
  s.replace(s.find("cells = [50, 10]"), 16, grid_lines);
  return s;
}
}  // namespace

TEST(Ns2dCase, StretchedGridKeysBuildAUniformBlock) {
  auto spec = read_case(partita::Config::parse(
      stretched_text("spacing = 0.01\nblock_x = [0.1, 0.7]\nblock_y = [0.1, 0.3]\n"
                     "growth = 1.05\nmax_spacing = 0.04"),
      "case.toml"));
  ASSERT_TRUE(spec.stretch_x.has_value());
  const auto g = make_grid(spec);
  EXPECT_EQ(g.nx(), spec.nx);
  EXPECT_NEAR(g.min_hx(), 0.01, 1e-12);
  EXPECT_NEAR(g.max_hx(), 0.04, 1e-9);
  EXPECT_LT(spec.nx, 250);  // fewer than the uniform 250 cells of spacing 0.01
  EXPECT_DOUBLE_EQ(body_spacing(spec), 0.01);
  override_spacing(spec, "0.005");
  EXPECT_DOUBLE_EQ(body_spacing(spec), 0.005);
  EXPECT_GT(make_grid(spec).nx(), g.nx());
  override_cells(spec, "100x20");  // a uniform grid replaces the stretched one
  EXPECT_FALSE(spec.stretch_x.has_value());
  EXPECT_THROW(override_spacing(spec, "0.01"), partita::ConfigError);
}

TEST(Ns2dCase, StretchedGridErrorsNameTheKeyAndTheFix) {
  std::string msg = error_of(stretched_text("cells = [50, 10]\nspacing = 0.01"));
  EXPECT_NE(msg.find("`grid.spacing`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not both"), std::string::npos) << msg;
  msg = error_of(stretched_text("spacing = 0.01\nblock_x = [0.1, 0.7]\nblock_y = [0.1, 0.5]"));
  EXPECT_NE(msg.find("`grid.block_y`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("inside the domain"), std::string::npos) << msg;
  msg = error_of(stretched_text("spacing = 0.01\nblock_x = [0.1, 0.7]\nblock_y = [0.1, 0.3]\n"
                                "growth = 2.0"));
  EXPECT_NE(msg.find("`grid.growth`"), std::string::npos) << msg;
  msg = error_of(stretched_text("cells = [50, 10]\ngrowth = 1.1"));
  EXPECT_NE(msg.find("`grid.growth`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stretched"), std::string::npos) << msg;
}
