// cases/cantilever_3d: a clamped block of 10-node tetrahedra against beam theory, statically
// (tip deflection) and dynamically (first bending frequency; mean of the undamped step
// response against the static deflection). References from cases/cantilever_3d/beam_theory.py
// (L = 1 m, b = 0.1 m, E = 1e6 Pa, nu = 0.3, rho = 1000 kg/m^3, P = 0.025 N):
//   tip deflection  Euler-Bernoulli 1.000000e-3 m, Timoshenko 1.007650e-3 m
//   first bending   Euler-Bernoulli 0.510835 Hz,   Timoshenko 0.506874 Hz
// Bounds from the convergence table in BENCHMARKS.md ("3D cantilever").
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/reactions.hpp"

namespace partita::fem {
namespace {

constexpr double kTimoshenko = 1.007650e-3;  // m
constexpr double kFrequency = 0.506874;      // Hz, Timoshenko

const std::filesystem::path kCase =
    std::filesystem::path(PARTITA_SOURCE_DIR) / "cases" / "cantilever_3d";

SolidCase load_case(const std::string& file, double size) {
  test::scratch_dir("cantilever_3d");
  return setup_solid_case(Config::load(kCase / file).table("solid"),
                          {.size = size, .order = {}, .time_step = {}, .end_time = {}});
}

// -u_y at point A (centre of the tip face) of the static solution.
double static_tip(SolidCase& sc) {
  const StaticResult r = solve_static(*sc.model, sc.loads, sc.statics);
  return -r.u(static_cast<Eigen::Index>(3 * sc.probes.at(0).node + 1));
}

// CI mesh h = 0.05 (480 tet10, 3000 free DOFs, about 1 s). Convergence table (BENCHMARKS.md,
// "3D cantilever"), d / d_Timoshenko at h = 0.05, 0.025, 0.0167 (uniform refinement: 2, 4, 6
// squares per side of the section, 20, 40, 60 layers): 0.98829, 0.99181, 0.99254; observed
// order 1.8, extrapolated limit 0.99322. So the 3D block converges to 0.68 % below Timoshenko
// (its clamped face also holds the Poisson contraction and the warping beam theory leaves
// free), and the CI mesh is 0.50 % below that limit. Bounds: within 1 % of the limit (twice
// the CI mesh's discretization error), within 1.5 % of Timoshenko (its measured 1.17 % plus a
// margin), and below it (the discrete block is too stiff, never too soft).
constexpr double kLimit = 0.99322 * kTimoshenko;

TEST(Cantilever3D, StaticTipDeflectionMatchesBeamTheory) {
  SolidCase sc = load_case("case.toml", 0.05);
  EXPECT_EQ(sc.model->dim(), 3);
  const double d = static_tip(sc);
  EXPECT_NEAR(d / kLimit, 1.0, 0.01) << d;
  EXPECT_NEAR(d / kTimoshenko, 1.0, 0.015) << d;
  EXPECT_LT(d, kLimit);
  std::cout << "h = 0.05: tip deflection " << d << " m, / Timoshenko " << d / kTimoshenko
            << "\n";
}

struct Oscillation {
  double d = 0.0;     // static tip deflection of the same mesh, m
  double f = 0.0;     // first bending frequency from the crossings of u_y = -d, Hz
  double mean = 0.0;  // mean tip deflection over whole periods, m
  std::size_t crossings = 0;
  int symbolic_analyses = 0;
};

// case_dynamic.toml at mesh size h and time step dt, from rest to end_time.
Oscillation oscillation(double h, double dt, double end_time) {
  SolidCase sc = load_case("case_dynamic.toml", h);
  sc.dynamics.time_step = dt;
  Oscillation o;
  const double d = o.d = static_tip(sc);
  GeneralizedAlpha ga(*sc.model, sc.loads.force, sc.dynamics);
  const Eigen::VectorXd zero =
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc.model->num_dofs()));
  ga.start(zero, zero);
  const auto a = static_cast<Eigen::Index>(3 * sc.probes.at(0).node + 1);
  std::vector<double> t{0.0}, uy{0.0};
  while (ga.time() < end_time - 1e-9) {
    ga.step();
    t.push_back(ga.time());
    uy.push_back(ga.u()(a));
  }
  std::vector<double> crossings;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const double y0 = uy[i] + d, y1 = uy[i + 1] + d;
    if (y0 * y1 < 0.0) crossings.push_back(t[i] - y0 * (t[i + 1] - t[i]) / (y1 - y0));
  }
  o.crossings = crossings.size();
  o.symbolic_analyses = ga.symbolic_analyses();
  if (crossings.size() < 5) return o;
  o.f = 0.5 * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
  // Mean over whole periods (an even number of half periods from the first crossing),
  // trapezoidal in time.
  const double t0 = crossings.front(), t1 = crossings[2 * ((crossings.size() - 1) / 2)];
  double integral = 0.0, span = 0.0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const double lo = std::max(t[i], t0), hi = std::min(t[i + 1], t1);
    if (hi <= lo) continue;
    auto at = [&](double s) {
      return uy[i] + (uy[i + 1] - uy[i]) * (s - t[i]) / (t[i + 1] - t[i]);
    };
    integral += 0.5 * (at(lo) + at(hi)) * (hi - lo);
    span += hi - lo;
  }
  o.mean = -integral / span;
  std::cout << "h = " << h << ", dt = " << dt << ", " << end_time << " s: static "
            << std::setprecision(7) << d << " m, mean " << o.mean << " m (/ static "
            << o.mean / d << "), f " << o.f << " Hz (/ Timoshenko " << o.f / kFrequency
            << ", / Euler-Bernoulli " << o.f / 0.510835 << ", " << 1.0 / (o.f * dt)
            << " steps per period) from " << crossings.size() << " crossings" << std::endl;
  return o;
}

// The dynamic case on the coarsest mesh, h = 0.1 (240 tet10, 1500 free DOFs), dt = 0.05 s
// (39 steps per period), 5.5 s: load on at t = 0, rho_inf = 1. The tip then oscillates about
// the static deflection d of the same mesh; the frequency is taken from the crossings of
// u_y = -d (linear interpolation between steps), which the second mode (6.3 f1, ~3 % of the
// amplitude) shifts far less than it shifts the extrema (peak spacing: +/- 3 %).
// Expected: f / f_T - 1 = +0.97 % (this mesh's static deflection is 1.91 % below Timoshenko, f ~ sqrt(k))
// - 0.21 % (the trapezoidal rule's period elongation (w dt)^2 / 12) = +0.75 %; measured
// +0.82 % (BENCHMARKS.md). Bound 1.5 %, about twice that. The mean over whole periods is d within 0.5 %.
TEST(Cantilever3D, DynamicFirstBendingFrequencyMatchesBeamTheory) {
  const Oscillation o = oscillation(0.1, 0.05, 5.5);
  ASSERT_GE(o.crossings, 5u);
  EXPECT_NEAR(o.f / kFrequency, 1.0, 0.015);
  EXPECT_NEAR(o.mean / o.d, 1.0, 0.005);
  EXPECT_EQ(o.symbolic_analyses, 1);
}

// The dynamic rows of BENCHMARKS.md (not in CI: h = 0.05 takes tens of seconds):
//   test_fem_verification --gtest_also_run_disabled_tests
//     --gtest_filter='Cantilever3D.DISABLED_DynamicStudy'
// Runs from PARTITA_CANTILEVER3D_DYNAMIC, triples "h dt end_time" (default
// "0.1 0.05 5.5 0.05 0.04 6": the CI run and case_dynamic.toml's own settings).
TEST(Cantilever3D, DISABLED_DynamicStudy) {
  const char* env = std::getenv("PARTITA_CANTILEVER3D_DYNAMIC");
  std::istringstream in(env ? env : "0.1 0.05 5.5 0.05 0.04 6");
  for (double h, dt, end; in >> h >> dt >> end;) EXPECT_GE(oscillation(h, dt, end).crossings, 5u);
}

// Convergence study for BENCHMARKS.md (not run in CI: the finest mesh takes minutes):
//   test_fem_verification --gtest_also_run_disabled_tests
//     --gtest_filter='Cantilever3D.DISABLED_ConvergenceStudy'
// Sizes from PARTITA_CANTILEVER3D_SIZES (default "0.05 0.025 0.0166667": the cross-section
// split into 2, 4, 6 squares per side, 20, 40, 60 layers).
TEST(Cantilever3D, DISABLED_ConvergenceStudy) {
  const char* env = std::getenv("PARTITA_CANTILEVER3D_SIZES");
  std::istringstream in(env ? env : "0.05 0.025 0.0166667");
  for (double h; in >> h;) {
    const auto t0 = std::chrono::steady_clock::now();
    SolidCase sc = load_case("case.toml", h);
    const double d = static_tip(sc);
    std::cout << "h = " << h << ": " << sc.model->num_elements() << " tet10, "
              << sc.model->num_free() << " free DOFs, tip deflection " << std::setprecision(7)
              << d << " m, / Timoshenko " << d / kTimoshenko << ", / Euler-Bernoulli "
              << d / 1e-3 << ", "
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s" << std::endl;
  }
}

// The same block of hexahedra (case_hex.toml, beam_hex.geo: m x m squares per section, m even,
// n layers). The element is chosen by order and second_order, the case's other keys as they are.
double hex_tip(double h, int order, const std::string& second_order, std::size_t* elements) {
  const auto dir = test::scratch_dir("cantilever_3d_hex" + std::to_string(order) + second_order);
  std::filesystem::copy_file(kCase / "beam_hex.geo", dir / "beam_hex.geo",
                             std::filesystem::copy_options::overwrite_existing);
  std::ifstream in(kCase / "case_hex.toml");
  std::stringstream text;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("order = ", 0) == 0) line = "order = " + std::to_string(order);
    if (line.rfind("second_order = ", 0) == 0) line = "second_order = \"" + second_order + "\"";
    text << line << "\n";
  }
  const auto file = test::write_file(dir, "case.toml", text.str());
  SolidCase sc = setup_solid_case(Config::load(file).table("solid"),
                                  {.size = h, .order = {}, .time_step = {}, .end_time = {}});
  *elements = sc.model->num_elements();
  return static_tip(sc);
}

// Measured (docs/solid_fem.md, "Hexahedra"), d / kLimit at h = 0.05 (2 x 2 per section, 20
// layers) and 0.025: hex20 0.99636, 0.99881; hex27 0.99769, 0.99931; hex8 (F-bar, SVK) 0.98257,
// 0.99240 (the plain brick, before F-bar: 0.87508, 0.96405). hex20 and hex27 converge to the
// tet10 block's extrapolated limit from below: bound 0.5 % at h = 0.05 (their measured 0.36 and
// 0.23 % plus a margin). The F-bar hex8 still locks a little in bending (parasitic shear of the
// trilinear brick, which F-bar does not address): 1.7 % low on the coarse mesh, its error falling
// 2.3x per halving; bounds 3 % and a fall of at least 2x.
TEST(Cantilever3D, HexahedraConvergeToTheBlockLimit) {
  std::size_t elements = 0;
  for (const auto& [order, so] : {std::pair{2, "incomplete"}, std::pair{2, "complete"}}) {
    const double d = hex_tip(0.05, order, so, &elements);
    EXPECT_EQ(elements, 80u);
    EXPECT_LT(d, kLimit) << so;
    EXPECT_GT(d / kLimit, 0.995) << so << ": " << d;
    std::cout << (std::string(so) == "complete" ? "hex27" : "hex20") << " h = 0.05: tip "
              << d << " m, / limit " << d / kLimit << "\n";
  }
  const double coarse = hex_tip(0.05, 1, "complete", &elements);
  const double fine = hex_tip(0.025, 1, "complete", &elements);
  EXPECT_EQ(elements, 640u);
  EXPECT_GT(coarse / kLimit, 0.97);
  EXPECT_LT(fine, kLimit);
  EXPECT_GT((kLimit - coarse) / (kLimit - fine), 2.0) << coarse << " " << fine;
  std::cout << "hex8 h = 0.05, 0.025: tip / limit " << coarse / kLimit << ", " << fine / kLimit
            << "\n";
}

// Volumetric locking and the F-bar hex8 (fbar_hex8.cpp): a unit cube of 8 x 8 x 8 hexahedra
// between bonded platens, nu = 0.4999 (K / mu = 1e4 / 1.5), pressed by 1e-4 m (small strain).
// The plain trilinear brick (linear-elastic takes it) locks; the F-bar brick (any finite-strain
// law, here SVK, linear at this strain) does not. Measured reactions (N): plain hex8 8213.6,
// F-bar hex8 377.02, hex20 at the same size the reference. Bounds: the plain brick at least 10x
// the reference; F-bar within 3 % of it (measured against hex27: 2.1 % below).
double platen_reaction(int order, const std::string& second_order, const std::string& model) {
  const auto dir = test::scratch_dir("platens_" + model + std::to_string(order) + second_order);
  test::write_file(dir, "cube.geo", R"(
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Transfinite Curve{:} = 9;
Transfinite Surface{:};
Recombine Surface{:};
Transfinite Volume{1};
e = 1e-6;
Physical Volume("cube") = {1};
Physical Surface("bottom") = Surface In BoundingBox{-e, -e, -e, 1 + e, 1 + e, e};
Physical Surface("top") = Surface In BoundingBox{-e, -e, 1 - e, 1 + e, 1 + e, 1 + e};
)");
  const std::string text = "[solid]\n[solid.mesh]\nfile = \"cube.geo\"\ncells = \"quad\"\norder = " +
                           std::to_string(order) + "\nsecond_order = \"" + second_order +
                           "\"\n[[solid.materials]]\ngroup = \"cube\"\nmodel = \"" + model +
                           "\"\nshear_modulus = 1e6\npoisson_ratio = 0.4999\n"
                           "[[solid.dirichlet]]\ngroup = \"bottom\"\n"
                           "[[solid.dirichlet]]\ngroup = \"top\"\nvalue = [0.0, 0.0, -1e-4]\n";
  SolidCase sc =
      setup_solid_case(Config::load(test::write_file(dir, "case.toml", text)).table("solid"));
  const StaticResult res = solve_static(*sc.model, sc.loads, sc.statics);
  const Reactions reactions(*sc.model, sc.dirichlet, Eigen::Vector3d::Zero());
  return -reactions
              .evaluate(Reactions::static_residual(*sc.model, res.u, sc.loads.force, 1.0), res.u)
              .at(1)
              .force(2);
}

TEST(Cantilever3D, FbarHex8DoesNotLockNearIncompressibility) {
  const double plain = platen_reaction(1, "complete", "linear-elastic");
  const double fbar = platen_reaction(1, "complete", "saint-venant-kirchhoff");
  const double hex20 = platen_reaction(2, "incomplete", "saint-venant-kirchhoff");
  std::cout << "platen reaction: plain hex8 " << plain << " N, F-bar hex8 " << fbar
            << " N, hex20 " << hex20 << " N\n";
  EXPECT_GT(plain, 10.0 * hex20);
  EXPECT_NEAR(fbar / hex20, 1.0, 0.03);
}

}  // namespace
}  // namespace partita::fem
