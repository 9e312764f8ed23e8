// The boundary conditions of docs/fluid_ns2d.md through partita-fluid2d as a user runs it: a
// pressure-driven Poiseuille channel (`west = "pressure-inlet"`) on three grids against its
// closed form, and a closed box (a lid-driven cavity, `north_speed`), which must neither take a
// first step of 1e9 s, nor stop as "steady" while it spins up, nor step past `end`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "partita/common/config.hpp"

namespace {

std::filesystem::path out_dir(const std::string& name) {
  const auto out = std::filesystem::path(PARTITA_BINARY_DIR) / "test-output" / name;
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  return out;
}

// Runs partita-fluid2d on `text` (written to DIR/case.toml), returns the exit status.
int run(const std::filesystem::path& out, const std::string& text, const std::string& args) {
  std::ofstream(out / "case.toml") << text;
  const std::string cmd = std::string(PARTITA_BINARY_DIR) + "/bin/partita-fluid2d " +
                          (out / "case.toml").string() + " " + args + " --quiet --output " +
                          out.string() + " > " + (out / "log.txt").string() + " 2>&1";
  return std::system(cmd.c_str());
}

std::string log_of(const std::filesystem::path& out) {
  std::ifstream f(out / "log.txt");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The channel of test_ns2d_boundary.cpp: L = 2 m, H = 1 m, rho = 1 kg/m^3, nu = 0.1 m^2/s,
// 0.16 Pa static at the inlet against 0 at the outflow: u_max = (dp/L) H^2 / (8 mu) = 0.1 m/s.
const char* kPoiseuille = R"(
[fluid]
density = 1.0
kinematic_viscosity = 0.1
[grid]
origin = [0.0, 0.0]
size = [2.0, 1.0]
cells = [9, 9]
[boundary]
west = "pressure-inlet"
east = "outflow"
south = "wall"
north = "wall"
[inflow]
static_pressure = 0.16
[time]
end = 20.0
dt = 0.05
)";

}  // namespace

TEST(Ns2dBoundaryProgram, PressureDrivenPoiseuilleThroughTheProgram) {
  // u_max on three grids: the discrete solution's centre value at odd ny is high by (h/H)^2
  // exactly (test_ns2d_boundary.cpp), to 1 % of that; order from the three.
  const double umax = 0.1;
  double err[3];
  const int grids[3] = {9, 27, 81};
  for (int g = 0; g < 3; ++g) {
    const int n = grids[g];
    const auto out = out_dir("poiseuille_pressure_" + std::to_string(n));
    const std::string cells = std::to_string(n) + "x" + std::to_string(n);
    ASSERT_EQ(run(out, kPoiseuille, "--cells " + cells), 0) << log_of(out);
    const auto s = partita::Config::load(out / "summary.toml");
    err[g] = (s.number("max_u") - umax) / umax;
    std::printf("program Poiseuille %s: u_max %.8f m/s, rel. error %.3e ((h/H)^2 = %.3e), "
                "inlet pressure %.6f Pa\n",
                cells.c_str(), s.number("max_u"), err[g], 1.0 / (n * n),
                s.number("inlet_pressure"));
    EXPECT_NEAR(err[g], 1.0 / (n * n), 0.01 / (n * n));
    EXPECT_NEAR(s.number("inlet_pressure"), 0.16, 1e-12);
  }
  for (int g = 0; g < 2; ++g) {
    const double order = std::log(err[g] / err[g + 1]) / std::log(3.0);
    std::printf("program Poiseuille order %.3f\n", order);
    EXPECT_NEAR(order, 2.0, 0.05);
  }
}

TEST(Ns2dBoundaryProgram, PressureInletKeysAreChecked) {
  std::string both = kPoiseuille;
  both.replace(both.find("static_pressure"), 15, "total_pressure = 1.0\nstatic_pressure");
  const auto out = out_dir("poiseuille_bad_keys");
  EXPECT_NE(run(out, both, ""), 0);
  EXPECT_NE(log_of(out).find("either `total_pressure` or `static_pressure`"), std::string::npos)
      << log_of(out);
  std::string south = kPoiseuille;
  south.replace(south.find("south = \"wall\""), 14, "south = \"pressure-inlet\"");
  EXPECT_NE(run(out, south, ""), 0);
  EXPECT_NE(log_of(out).find("west side only"), std::string::npos) << log_of(out);
}

namespace {
// A lid-driven cavity, 1 m square, lid 1 m/s, nu = 0.01 m^2/s (Re = 100); no body, no inflow.
std::string cavity(const std::string& time_lines) {
  return "[fluid]\ndensity = 1.0\nkinematic_viscosity = 0.01\n"
         "[grid]\norigin = [0.0, 0.0]\nsize = [1.0, 1.0]\ncells = [16, 16]\n"
         "[boundary]\nwest = \"wall\"\neast = \"wall\"\nsouth = \"wall\"\nnorth = \"wall\"\n"
         "north_speed = 1.0\n[time]\n" + time_lines;
}
}  // namespace

TEST(Ns2dBoundaryProgram, ClosedBoxStepsFromTheLidSpeedAndEndsAtEnd) {
  // The first step from the lid's speed (cfl 0.5, h = 1/16: 0.03125 s, not 1e-12-based), the
  // box spinning up is not "steady" at 1e-3 (the forces are zero without a body, the kinetic
  // energy grows), and the last step is clipped so that the run ends at end = 2.7 s exactly.
  const auto out = out_dir("cavity_box");
  ASSERT_EQ(run(out, cavity("end = 2.7\nsteady_tolerance = 1e-3\n"), ""), 0) << log_of(out);
  const auto s = partita::Config::load(out / "summary.toml");
  EXPECT_FALSE(s.boolean("steady"));
  EXPECT_NEAR(s.number("time"), 2.7, 1e-12);
  EXPECT_GT(s.number("kinetic_energy"), 0.0);
  std::ifstream csv(out / "forces.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  const double t1 = std::stod(first.substr(0, first.find(',')));
  std::printf("cavity: first step %.6f s, t_end %.12f s, kinetic energy %.4e J/m\n", t1,
              s.number("time"), s.number("kinetic_energy"));
  EXPECT_NEAR(t1, 0.5 / 16.0, 1e-9);
  // A box driven by nothing that sets a speed: the case must give one.
  const auto out2 = out_dir("cavity_box_still");
  std::string still = cavity("end = 1.0\n");
  still.replace(still.find("north_speed = 1.0\n"), 18, "");
  EXPECT_NE(run(out2, still, ""), 0);
  EXPECT_NE(log_of(out2).find("velocity_scale`: is needed"), std::string::npos) << log_of(out2);
}

TEST(Ns2dBoundaryProgram, SharpBodyInAChannelDrivenByATotalPressure) {
  // The vocal-fold combination: a total-pressure inlet and a sharp body (the inlet faces are
  // one-cell rows of G, which the sharp projection's region check accepts like the outflow's).
  // It runs to the end, the body holds (slip measured 3.1e-6 m/s, bound 1e-4), is pushed
  // downstream, and the static inlet pressure is the total less a positive dynamic pressure
  // (measured 0.048479 of 0.05 Pa: ubar = 0.055 m/s).
  const auto out = out_dir("pressure_inlet_sharp_body");
  const std::string text = R"(
[fluid]
density = 1.0
kinematic_viscosity = 0.01
[grid]
origin = [0.0, 0.0]
size = [2.0, 1.0]
cells = [80, 40]
[boundary]
west = "pressure-inlet"
east = "outflow"
south = "wall"
north = "wall"
[inflow]
total_pressure = 0.05
[time]
end = 10.0
[[body]]
shape = "circle"
forcing = "sharp"
center = [0.6, 0.5]
radius = 0.15
)";
  ASSERT_EQ(run(out, text, ""), 0) << log_of(out);
  const auto s = partita::Config::load(out / "summary.toml");
  std::printf("pressure inlet + sharp body: drag %.6f N/m, slip %.2e m/s, inlet %.6f Pa\n",
              s.number("drag"), s.number("slip"), s.number("inlet_pressure"));
  EXPECT_NEAR(s.number("time"), 10.0, 1e-12);
  EXPECT_GT(s.number("drag"), 0.0);
  EXPECT_LT(s.number("slip"), 1e-4);
  EXPECT_GT(s.number("inlet_pressure"), 0.04);
  EXPECT_LT(s.number("inlet_pressure"), 0.05);
}
