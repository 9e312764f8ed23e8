// partita-fluid2d with partita-solid in the IFEM pairings, through `fsi run` (split from
// test_fluid_participant.cpp by concept): plain IFEM (case_ifem_disk.toml, disk.geo): the fluid's
// momentum plus the solid's excess momentum is the impulse of the excess weight; another mesh is
// refused; the explicit coupling's amplification is linear in rho_s / rho_f - 1 and q = 3
// diverges; a neutrally buoyant disk translates with a uniform flow. Semi-implicit IFEM
// (case_ifem_disk_semi.toml): stable at q = 3, the spread total is the excess weight, the mixture
// momentum meets the impulse to O(W), q = 1.5 agrees with plain IFEM within its window error;
// the solid density and gravity keys are checked.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <algorithm>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <thread>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/participant.hpp"
#include "partita/ns2d/case.hpp"
#include "partita/ns2d/participant.hpp"
#include "fluid_participant_support.hpp"

namespace partita::ns2d {
namespace {
using namespace fluid_participant_test;

// ---------------------------------------------------------------------------------------------
// 4b. IFEM with partita-solid (case_ifem_disk.toml): a heavy disk (disk.geo, tri3,
// rho_s = 1.5 rho_f) under gravity g in a periodic box of fluid at rest, serial-explicit (fluid
// first). Both programs mesh disk.geo; the fluid's force-coupled gmsh surface body declares the
// mesh nodes with their HRZ areas, which must be the solid's points (else the coupler refuses).
//
// Closed form (momentum of the whole, both codes): the solid returns after window k, with the
// velocity v^k the fluid returned (v^{-1} = 0), F_k = (rho_s - rho_f) (A g - sum_b m_b
// (v^k_b - v^{k-1}_b) / W) in total (f_int sums to zero; the consistent mass rows sum to the
// lumped m_b = int N_b dA, which for tri3 is the HRZ weight w_b); the fluid spreads F_k over
// window k+1 and its periodic box conserves momentum, M_r - M_{r-1} = W F_{r-1} (M_r the fluid's
// momentum after window r). Summed:
//     M_R + (rho_s - rho_f) sum_b w_b v^{R-1}_b = M_0 + (rho_s - rho_f) A g R W,
// the fluid's momentum plus the solid's excess momentum is the impulse of the excess weight. A
// sign error on either side (the fluid spreading -F, the solid returning its residual instead of
// the force on the fluid) breaks it at the size of the impulse.
TEST(FluidParticipant, IfemDiskWithPartitaSolidConservesMomentumAndFalls) {
  const fs::path home = fresh_dir("fluidpart-ifem-home");
  setenv("HOME", home.c_str(), 1);  // gmsh writes ~/.fltk
  const auto r = fsi("run", kDir / "case_ifem_disk.toml", {}, "fluidpart-ifem-disk");
  ASSERT_EQ(r.code, 0) << r.output;
  // The two programs declared the same points and weights (the coupler checked the coordinates).
  const std::string fluid_pts = slurp(r.dir / "fluid.interface.csv");
  const std::string solid_pts = slurp(r.dir / "solid.interface.csv");
  EXPECT_EQ(fluid_pts, solid_pts);
  std::vector<double> w;
  {
    std::stringstream ss(solid_pts);
    std::string line;
    std::getline(ss, line);
    while (std::getline(ss, line)) w.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  }
  const std::size_t n = w.size();
  ASSERT_GT(n, 20u);
  double area = 0.0;
  for (double x : w) area += x;
  EXPECT_NEAR(area, kPi * 0.05 * 0.05, 0.02 * kPi * 0.05 * 0.05);  // the meshed disk, r = 0.05 m

  std::ifstream in(r.dir / "fluid.forces.csv");
  std::string line;
  std::getline(in, line);
  std::vector<double> my, fy;
  while (std::getline(in, line)) {
    double vals[11];
    std::stringstream ss(line);
    std::string cell;
    for (double& x : vals) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    fy.push_back(-vals[3]);  // body1_fy: the fluid's force on the points, minus theirs on it
    my.push_back(vals[7]);
  }
  const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
  const Eigen::MatrixXd F = interface_field(r.dir, "force");
  const int windows = 20;
  ASSERT_EQ(static_cast<int>(my.size()), windows);
  ASSERT_EQ(v.rows(), windows);
  ASSERT_EQ(v.cols(), static_cast<Eigen::Index>(2 * n));
  const double W = 0.005, g = -1.0, drho = 0.5;  // case_ifem_disk.toml
  const double impulse_scale = drho * area * std::abs(g) * windows * W;
  double worst = 0.0;
  for (int R = 1; R < windows; ++R) {
    // The fluid used in window R the total the solid sent after window R-1.
    EXPECT_NEAR(fy[static_cast<std::size_t>(R)], F.row(R - 1)(Eigen::seq(1, Eigen::last, 2)).sum(),
                1e-12 * impulse_scale / W);
    double excess = 0.0;
    for (std::size_t b = 0; b < n; ++b) excess += drho * w[b] * v(R - 1, static_cast<Eigen::Index>(2 * b + 1));
    const double lhs = my[static_cast<std::size_t>(R)] + excess;
    const double rhs = my[0] + drho * area * g * R * W;
    worst = std::max(worst, std::abs(lhs - rhs));
    EXPECT_NEAR(lhs, rhs, 1e-10 * impulse_scale) << "window " << R;
  }
  std::cout << "IFEM disk: n = " << n << " points, area = " << area
            << " m^2, max |momentum balance error| = " << worst << " N s/m of impulse "
            << impulse_scale << "\n";
  // It falls, and pushes the fluid down.
  double vy = 0.0;
  for (std::size_t b = 0; b < n; ++b) vy += w[b] * v(windows - 1, static_cast<Eigen::Index>(2 * b + 1));
  vy /= area;
  const double t = windows * W;
  std::cout << "IFEM disk: mean v_y(t = " << t << " s) = " << vy << " m/s; inviscid start with "
            << "added mass rho_f A: (rho_s - rho_f) g t / (rho_s + rho_f) = " << drho * g * t / 2.5
            << " m/s; fluid momentum " << my.back() << " N s/m\n";
  EXPECT_LT(vy, 0.0);
  EXPECT_LT(my.back(), 0.0);
  EXPECT_TRUE(std::isfinite(vy));
}

// The same pairing with the fluid meshing disk.geo coarser (mesh_size 0.02 m: 74 nodes against
// the solid's 123): other nodes, which the coupler refuses without a `mapping` on the exchange
// instead of exchanging per-node values between different points, naming the fix.
TEST(FluidParticipant, IfemDiskOfAnotherMeshSizeIsRefusedByTheCoupler) {
  const fs::path home = fresh_dir("fluidpart-ifem-home2");
  setenv("HOME", home.c_str(), 1);
  const auto r = fsi("run", kDir / "case_ifem_disk.toml",
                     {"participants.fluid.settings.body=[{shape=\"gmsh\",geometry=\"disk.geo\","
                      "group=\"disk\",mesh_size=0.02,coupling=\"force\"}]"},
                     "fluidpart-ifem-disk-coarse");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("the interface points differ (`"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("declares 74 points in 2D"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("add `mapping = ` one of"), std::string::npos) << r.output;
}

// Explicit IFEM passes the excess inertia lagged by one window: a perturbation of the disk's
// velocity comes back multiplied by kappa = (q - 1) sigma / (1 + C) (q = rho_s / rho_f, C the
// added-mass coefficient of the mode, sigma <= 1 the fraction interpolation and spreading pass;
// docs/fluid_ns2d.md, "Why the method exists"), independent of the window: linear in q - 1, and
// the run diverges for kappa > 1. The coupler's stability probe measures the amplification of
// one coupling pass; at q = 1.5 and 2 it must be in the ratio 1 : 2, and q = 3 (kappa = 1.12 if
// sigma / (1 + C) is that of q = 1.5 and 2) must fail.
TEST(FluidParticipant, IfemDiskExplicitCouplingAmplificationIsLinearInTheExcessDensity) {
  const fs::path home = fresh_dir("fluidpart-ifem-home3");
  setenv("HOME", home.c_str(), 1);
  auto material = [](double rho) {
    return "participants.solid.settings.materials=[{group=\"disk\",model=\"saint-venant-"
           "kirchhoff\",density=" + std::to_string(rho) + ",youngs_modulus=1.0,poisson_ratio=0.45}]";
  };
  double slope[2];
  for (int i = 0; i < 2; ++i) {
    const double q = i == 0 ? 1.5 : 2.0;
    const auto r = fsi("run", kDir / "case_ifem_disk.toml", {material(q)}, "fluidpart-ifem-q");
    ASSERT_EQ(r.code, 0) << r.output;
    slope[i] = partita::testing::summary_number(r.dir, "probe_amplification") / (q - 1.0);
    ASSERT_TRUE(std::isfinite(slope[i])) << r.output;
  }
  std::cout << "IFEM disk: probe amplification / (q - 1) = " << slope[0] << " (q = 1.5), "
            << slope[1] << " (q = 2)\n";
  EXPECT_NEAR(slope[1], slope[0], 0.02 * slope[0]);
  EXPECT_GT(slope[0], 0.0);
  EXPECT_LT(slope[0], 1.0);  // sigma <= 1, C >= 0
  const double q_c = 1.0 + 1.0 / slope[0];
  EXPECT_GT(q_c, 2.0);  // the derived bracket [2, 3]
  EXPECT_LT(q_c, 3.0);
  const auto r = fsi("run", kDir / "case_ifem_disk.toml", {material(3.0), "run.end_time=0.5"},
                     "fluidpart-ifem-q3");
  EXPECT_NE(r.code, 0) << "q = 3 > q_c = " << q_c << " ran to the end:\n" << r.output;
}

// A neutrally buoyant disk (rho_s = rho_f, no gravity) in a uniform flow U of the periodic box
// (`[initial] velocity`): the uniform field is an exact solution (no gradients, no pressure), J u
// = U (the kernel's weights sum to one), a rigid translation has no strain, and the excess
// inertia is zero, so the force is zero to round-off and the disk translates with the flow. The
// solid starts at rest, so its first trapezoid window moves it by U W / 2:
// u(t_n) = U (t_n - W/2) at every node (probe E, the node (0.25, 0.2)).
TEST(FluidParticipant, IfemDiskNeutrallyBuoyantTranslatesWithAUniformFlow) {
  const fs::path home = fresh_dir("fluidpart-ifem-home4");
  setenv("HOME", home.c_str(), 1);
  const double U = 0.5, V = 0.25, W = 0.005;
  const auto r = fsi(
      "run", kDir / "case_ifem_disk.toml",
      {"participants.solid.settings.materials=[{group=\"disk\",model=\"saint-venant-kirchhoff\","
       "density=1.0,youngs_modulus=1.0,poisson_ratio=0.45}]",
       "participants.solid.settings.body_force.gravity=[0.0,0.0]",
       "participants.fluid.settings.initial.velocity=[0.5,0.25]",
       "participants.solid.settings.output.points=[{name=\"E\",position=[0.25,0.2]}]"},
      "fluidpart-ifem-uniform");
  ASSERT_EQ(r.code, 0) << r.output;
  const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
  const Eigen::MatrixXd F = interface_field(r.dir, "force");
  ASSERT_EQ(v.rows(), 20);
  for (Eigen::Index w = 0; w < v.rows(); ++w) {
    for (Eigen::Index i = 0; i < v.cols(); ++i) {
      ASSERT_NEAR(v(w, i), i % 2 == 0 ? U : V, 1e-14) << "window " << w << " value " << i;
      // Against the excess inertia of the start, rho_f A U / W = 0.78 N/m in total.
      ASSERT_LT(std::abs(F(w, i)), 1e-12) << "window " << w << " value " << i;
    }
  }
  std::ifstream in(r.dir / "solid.points.csv");
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line.substr(0, 11), "window,time");
  int rows = 0;
  while (std::getline(in, line)) {
    double vals[4];
    std::stringstream ss(line);
    std::string cell;
    for (double& x : vals) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    EXPECT_NEAR(vals[2], U * (vals[1] - W / 2), 1e-14) << line;
    EXPECT_NEAR(vals[3], V * (vals[1] - W / 2), 1e-14) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 20);
}

// ---------------------------------------------------------------------------------------------
// Semi-implicit IFEM (case_ifem_disk_semi.toml): partita-solid `ifem-semi-implicit` returns
// F = -f_int only; the fluid solves with the mixture density of the disk's nodes
// (`solid_density`) and spreads the excess weight (rho_s - rho_f) dV_k g with it.

const fs::path kSemiCase = kDir / "case_ifem_disk_semi.toml";

struct DiskRun {
  std::vector<double> fy, my, t;  // fluid.forces.csv
  Eigen::MatrixXd v, F;           // interface.h5
  std::vector<double> w;          // HRZ areas
  double area = 0.0;
  double mean_vy() const {  // area-weighted mean of the last window's velocity, m/s
    double s = 0.0;
    for (std::size_t b = 0; b < w.size(); ++b) s += w[b] * v(v.rows() - 1, static_cast<Eigen::Index>(2 * b + 1));
    return s / area;
  }
};

DiskRun read_disk_run(const fs::path& dir) {
  DiskRun d;
  std::stringstream ss(slurp(dir / "solid.interface.csv"));
  std::string line;
  std::getline(ss, line);
  while (std::getline(ss, line)) d.w.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  for (double x : d.w) d.area += x;
  std::ifstream in(dir / "fluid.forces.csv");
  std::getline(in, line);
  while (std::getline(in, line)) {
    double vals[11];
    std::stringstream row(line);
    std::string cell;
    for (double& x : vals) {
      std::getline(row, cell, ',');
      x = std::stod(cell);
    }
    d.t.push_back(vals[1]);
    d.fy.push_back(-vals[3]);  // body1_fy is the fluid's force on the points: minus the spread
    d.my.push_back(vals[7]);
  }
  d.v = interface_field(dir, "velocity");
  d.F = interface_field(dir, "force");
  return d;
}

// At q = rho_s / rho_f = 3, where plain explicit IFEM diverges
// (IfemDiskExplicitCouplingAmplificationIsLinearInTheExcessDensity), the semi-implicit pairing
// runs to the same end time and:
//  - the solid's force is internal: sum_a F_a = -sum_a f_int,a = 0 (to round-off of the
//    element forces); the fluid spreads it plus the excess weight, so fluid.forces.csv's total
//    is exactly (rho_s - rho_f) A g (A = sum of the HRZ areas): this fails with a wrong sign of g
//    or the weight left out;
//  - the mixture momentum P = rho_f sum_f r_f u_f V_f (CoupledFluid::momentum) against the
//    impulse (rho_s - rho_f) A g t. Not exact, derived: per step, sum_f V_f of the Helmholtz rows
//    gives dP = dt sum_k F_k - dt rho_f sum_f V_f r_f N_f (sum V L u = sum V G p = 0 in the
//    periodic box, the spread force sums to sum_k F_k); the Dodd-Ferrante projection adds
//    (dt rho_f / r0) sum_f V_f (r_f - r0) G(p^ - p^{n+1/2}) (the splitting; p^ = p on the first
//    step, so the start of gravity gives an O(W) defect), and the window-start set_solid jumps P
//    by rho_f sum V (r_new - r_old) u. So |P - impulse| is O(W): measured at W and W/2 it halves
//    (max over windows 2.16e-5, 1.09e-5 N s/m; ratio 1.99), about 0.28 of one window's impulse.
//    Asserted: ratio in [1.8, 2.2] and below half a window's impulse.
//  - the disk falls: mean v_y < 0; and it runs on to 0.5 s (plain IFEM's q = 3 run fails at 0.19 s).
TEST(FluidParticipant, IfemSemiImplicitDiskIsStableAtThreeTimesTheFluidDensity) {
  const fs::path home = fresh_dir("fluidpart-semi-home");
  setenv("HOME", home.c_str(), 1);
  const double g = -1.0, drho = 2.0;  // case_ifem_disk_semi.toml
  double e_max[2] = {0.0, 0.0};
  for (int pass = 0; pass < 2; ++pass) {
    const double W = pass == 0 ? 0.005 : 0.0025;
    const auto r = fsi("run", kSemiCase, {"run.window_size=" + std::to_string(W)},
                       "fluidpart-semi-q3");
    ASSERT_EQ(r.code, 0) << r.output;
    const DiskRun d = read_disk_run(r.dir);
    const int windows = pass == 0 ? 20 : 40;
    ASSERT_EQ(static_cast<int>(d.fy.size()), windows);
    ASSERT_EQ(d.v.rows(), windows);
    EXPECT_NEAR(d.t.back(), 0.1, 1e-12);
    const double weight = drho * d.area * g;  // N/m
    for (int R = 0; R < windows; ++R) {
      const double solid = d.F.row(R)(Eigen::seq(1, Eigen::last, 2)).sum();
      EXPECT_LT(std::abs(solid), 1e-12 * std::abs(weight)) << "window " << R;
      EXPECT_NEAR(d.fy[static_cast<std::size_t>(R)], weight, 1e-13 * std::abs(weight)) << "window " << R;
      const double e = std::abs(d.my[static_cast<std::size_t>(R)] - weight * d.t[static_cast<std::size_t>(R)]);
      e_max[pass] = std::max(e_max[pass], e);
    }
    EXPECT_LT(e_max[pass], 0.5 * std::abs(weight) * W) << "W = " << W;
    const double vy = d.mean_vy();
    std::cout << "semi-implicit IFEM, q = 3, W = " << W << ": mean v_y(0.1 s) = " << vy
              << " m/s, max |P - impulse| = " << e_max[pass] << " N s/m (one window's impulse "
              << std::abs(weight) * W << "), probe amplification "
              << partita::testing::summary_number(r.dir, "probe_amplification") << "\n";
    EXPECT_LT(vy, 0.0);
    EXPECT_TRUE(std::isfinite(vy));
  }
  const double ratio = e_max[0] / e_max[1];
  EXPECT_GT(ratio, 1.8);
  EXPECT_LT(ratio, 2.2);
  // To 0.5 s, where plain explicit IFEM at q = 3 fails at 0.19 s (element inverted).
  const auto r = fsi("run", kSemiCase, {"run.end_time=0.5"}, "fluidpart-semi-q3-long");
  ASSERT_EQ(r.code, 0) << r.output;
  const DiskRun d = read_disk_run(r.dir);
  ASSERT_EQ(d.v.rows(), 100);
  EXPECT_TRUE(d.v.allFinite());
  std::cout << "semi-implicit IFEM, q = 3: mean v_y(0.5 s) = " << d.mean_vy() << " m/s\n";
  EXPECT_LT(d.mean_vy(), 0.0);
}

// At q = 1.5 both pairings are stable and model the same disk; the semi-implicit one carries the
// excess inertia on the grid (rho_bar, spread from the HRZ areas), the plain one on the nodes
// (consistent mass M, lagged by the window). Their mean disk velocities after 0.1 s must agree
// within the plain IFEM's own window error, estimated by halving W (first order:
// |v(W) - v(W/2)| ~ the error of v(W)). Measured: plain -0.0118714 (W), -0.0118481 (W/2),
// semi -0.0118567 (W): difference 1.46e-5 m/s against the bound 2.33e-5 (the difference
// also has a W-independent part from the two spatial representations: 9.5e-6 at W/4).
// Without the mixture density (the solid's excess inertia left out) the semi-implicit disk
// reaches -0.013348 m/s: 1.5e-3 off, so this fails.
TEST(FluidParticipant, IfemSemiImplicitAgreesWithPlainIfemAtOneAndAHalf) {
  const fs::path home = fresh_dir("fluidpart-semi-home2");
  setenv("HOME", home.c_str(), 1);
  const auto plain = fsi("run", kDir / "case_ifem_disk.toml", {}, "fluidpart-semi-plain");
  ASSERT_EQ(plain.code, 0) << plain.output;
  const auto half = fsi("run", kDir / "case_ifem_disk.toml", {"run.window_size=0.0025"},
                        "fluidpart-semi-plain-half");
  ASSERT_EQ(half.code, 0) << half.output;
  const auto semi = fsi(
      "run", kSemiCase,
      {"participants.solid.settings.materials=[{group=\"disk\",model=\"saint-venant-kirchhoff\","
       "density=1.5,youngs_modulus=1.0,poisson_ratio=0.45}]",
       "participants.fluid.settings.body=[{shape=\"gmsh\",geometry=\"disk.geo\",group=\"disk\","
       "mesh_size=0.01,coupling=\"force\",solid_density=1.5}]"},
      "fluidpart-semi-q15");
  ASSERT_EQ(semi.code, 0) << semi.output;
  const double vp = read_disk_run(plain.dir).mean_vy();
  const double vh = read_disk_run(half.dir).mean_vy();
  const double vs = read_disk_run(semi.dir).mean_vy();
  const double bound = std::abs(vp - vh);
  std::cout << "q = 1.5, mean v_y(0.1 s): plain IFEM " << vp << " (W = 0.005), " << vh
            << " (W = 0.0025); semi-implicit " << vs << " (W = 0.005): |difference| "
            << std::abs(vs - vp) << " m/s, bound |v(W) - v(W/2)| = " << bound << "\n";
  EXPECT_LT(vp, 0.0);
  EXPECT_LT(std::abs(vs - vp), bound);
  EXPECT_GT(bound, 0.0);
  EXPECT_LT(bound, 0.01 * std::abs(vp));  // the window error itself is small
}

TEST(FluidParticipant, SolidDensityAndGravityAreChecked) {
  const fs::path home = fresh_dir("fluidpart-semi-home3");
  setenv("HOME", home.c_str(), 1);
  const std::string base = R"(
[fluid]
density = 1.0
kinematic_viscosity = 1.0e-2
gravity = [0.0, -1.0]
[grid]
origin = [0.0, 0.0]
size = [0.4, 0.4]
cells = [32, 32]
[boundary]
west = "periodic"
east = "periodic"
south = "periodic"
north = "periodic"
)";
  const std::string file = (kDir / "semi_errors.toml").string();
  auto expect_error = [&](const std::string& body, const std::string& key, const std::string& what) {
    try {
      read_case(Config::parse(base + body, file), true);
      ADD_FAILURE() << "accepted:\n" << body;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string gmsh = "[[body]]\nshape = \"gmsh\"\ngeometry = \"" + (kDir / "disk.geo").string() +
                           "\"\ngroup = \"disk\"\nmesh_size = 0.01\n";
  expect_error("[[body]]\nshape = \"circle\"\ncenter = [0.2, 0.2]\nradius = 0.05\n"
               "coupling = \"force\"\nsolid_density = 3.0\n",
               "solid_density", "gmsh surface group only");
  expect_error(gmsh + "coupling = \"velocity\"\nsolid_density = 3.0\n", "solid_density",
               "force-coupled body");
  expect_error(gmsh + "coupling = \"force\"\nsolid_density = 0.0\n", "solid_density", "0");
  expect_error(gmsh + "coupling = \"force\"\nsolid_density = -2.0\n", "solid_density", "-2");
  expect_error(gmsh + "coupling = \"force\"\n", "gravity", "solid_density");
  // Accepted: gravity with a solid_density body.
  const CaseSpec ok = read_case(Config::parse(base + gmsh + "coupling = \"force\"\nsolid_density = 3.0\n", file), true);
  ASSERT_EQ(ok.bodies.size(), 1u);
  EXPECT_EQ(ok.bodies[0].solid_density.value_or(0.0), 3.0);
  EXPECT_EQ(ok.gravity[1], -1.0);
}

// `[initial] velocity` is a solution only in a periodic box.
TEST(FluidParticipant, InitialVelocityNeedsAPeriodicBox) {
  const std::string extra = "\n[initial]\nvelocity = [1.0, -2.0]\n";
  const CaseSpec periodic = read_case(fluid_settings(kForceCase, extra), true);
  EXPECT_EQ(periodic.initial_velocity[0], 1.0);
  EXPECT_EQ(periodic.initial_velocity[1], -2.0);
  const auto solver = make_solver(periodic);
  EXPECT_EQ(solver->u().maxCoeff(), 1.0);
  EXPECT_EQ(solver->u().minCoeff(), 1.0);
  EXPECT_EQ(solver->v().minCoeff(), -2.0);
  try {
    read_case(fluid_settings(kCase, extra), true);  // a closed box
    ADD_FAILURE() << "[initial] velocity accepted in a box with walls";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("boundary.west"), std::string::npos) << e.what();
  }
}


}  // namespace
}  // namespace partita::ns2d
