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
