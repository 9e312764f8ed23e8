// What partita-fluid2d as a participant reports besides its coupling fields
// (fluid/ns2d/include/partita/ns2d/participant.hpp): the force on every body, the stress
// traction, the outline geometry and the interface segments.
//  - in process: with one fixed sharp cylinder and one coupled body at rest, body_forces() of
//    the sharp body equal, window by window, the standalone Solver's SharpBody::body_force for
//    the same steps, and the coupled body's the standalone DirectForcing::body_force;
//  - through `fsi run` with implicit coupling (IQN-ILS, windows iterated several times):
//    `fluid.forces.csv` has one row per accepted window, the coupled body's columns equal the
//    force the coupler accepted (interface.h5), the total is the sum of the bodies;
//  - the stress traction (`traction = "stress"`) integrated over the outline against the
//    momentum-balance force of direct forcing, on a CFD1-like cylinder and the cylinder_flag
//    shape, on two grids;
//  - outline normals and weights (closed forms on a circle), interface segments.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/ns2d/case.hpp"
#include "partita/ns2d/participant.hpp"
#include "partita/ns2d/stress.hpp"

namespace partita::ns2d {
namespace {

namespace fs = std::filesystem;
using partita::testing::fsi;
using partita::testing::interface_field;
using partita::testing::source;

constexpr double kPi = std::numbers::pi;
const fs::path kCase = source("tests/fluid_participant/case_cylinder.toml");

// A CSV with a header as {column: values}.
std::map<std::string, std::vector<double>> read_columns(const fs::path& file,
                                                       std::vector<std::string>* order = nullptr) {
  std::ifstream in(file);
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  while (std::getline(hs, cell, ',')) names.push_back(cell);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    for (const auto& n : names) {
      std::getline(ss, cell, ',');
      cols[n].push_back(std::stod(cell));
    }
  }
  if (order) *order = names;
  return cols;
}

// A channel with a parabolic inflow (Turek-Hron's, shortened to 1 m: a CFD1-like flow at
// Re = Ubar D / nu = 20), one coupled body, h = `h` m; `bodies` more [[body]] tables.
Config channel(double h, const std::string& coupled, const std::string& bodies = "",
               double mean_velocity = 0.2) {
  const int nx = static_cast<int>(std::lround(1.0 / h)), ny = static_cast<int>(std::lround(0.41 / h));
  std::ostringstream os;
  os << "[fluid]\ndensity = 1000.0\nkinematic_viscosity = 1.0e-3\n"
     << "[grid]\norigin = [0.0, 0.0]\nsize = [1.0, 0.41]\ncells = [" << nx << ", " << ny << "]\n"
     << "[boundary]\nwest = \"inflow\"\neast = \"outflow\"\nsouth = \"wall\"\nnorth = \"wall\"\n"
     << "[inflow]\nprofile = \"parabolic\"\nmean_velocity = " << mean_velocity
     << "\nramp_time = 0.5\n"
     << "[time]\ncfl = 0.5\nmax_cfl = 0.8\nvelocity_scale = 0.45\n"
     << "[[body]]\n" << coupled << "\ncoupling = \"velocity\"\n" << bodies;
  return Config::parse(os.str(), "channel.toml");
}

// Runs `windows` windows of W with the coupled body at rest (velocity 0, no displacement).
void run_at_rest(CoupledFluid& f, int windows, double W) {
  const std::vector<double> zero(2 * f.points(), 0.0);
  for (int w = 0; w < windows; ++w) f.solve_window(W, zero, {}, {});
}

// ---------------------------------------------------------------------------------------------
// 1. The force on every body.

TEST(FluidOutputs, FixedBodyForcesEqualTheStandaloneSolversForTheSameSteps) {
  // The coupled circle (diffuse) upstream, a fixed sharp cylinder downstream, h = D/10.
  const Config c = channel(0.01, "shape = \"circle\"\ncenter = [0.2, 0.2]\nradius = 0.05",
                           "[[body]]\nshape = \"circle\"\ncenter = [0.5, 0.21]\nradius = 0.05\n"
                           "forcing = \"sharp\"\n");
  const CaseSpec spec = read_case(c, true);
  ParticipantSettings ps;
  ps.substeps = 3;
  CoupledFluid f(spec, ps);
  ASSERT_EQ(f.coupled_body(), 0u);
  // The standalone solver of the same case: every body at rest, the same steps.
  CaseSpec alone = spec;
  alone.participant = false;
  alone.bodies[0].coupling = BodyCoupling::none;
  auto s = make_solver(alone);
  ASSERT_EQ(s->sharp_bodies().size(), 1u);
  ASSERT_EQ(s->bodies().size(), 1u);
  const double W = 0.03, rho = spec.density;
  const std::vector<double> zero(2 * f.points(), 0.0);
  double worst_sharp = 0.0, worst_diffuse = 0.0, scale = 0.0;
  for (int w = 0; w < 8; ++w) {
    f.solve_window(W, zero, {}, {});
    std::array<double, 2> sharp{0, 0}, diffuse{0, 0};
    for (int j = 0; j < ps.substeps; ++j) {
      s->step(W / ps.substeps);
      const auto a = s->sharp_bodies()[0]->body_force(rho);
      const auto b = s->bodies()[0]->body_force(rho);
      for (int k = 0; k < 2; ++k) {
        sharp[k] += a[k];
        diffuse[k] += b[k];
      }
    }
    for (int k = 0; k < 2; ++k) {  // the window average: the impulse over the window / W
      sharp[k] /= ps.substeps;
      diffuse[k] /= ps.substeps;
    }
    const auto& got = f.body_forces();
    ASSERT_EQ(got.size(), 2u);
    for (int k = 0; k < 2; ++k) {
      worst_sharp = std::max(worst_sharp, std::abs(got[1][k] - sharp[k]));
      worst_diffuse = std::max(worst_diffuse, std::abs(got[0][k] - diffuse[k]));
      scale = std::max({scale, std::abs(sharp[k]), std::abs(diffuse[k])});
      EXPECT_EQ(f.total_body_force()[k], got[0][k] + got[1][k]);
    }
    EXPECT_EQ(got[0], f.total_force());  // velocity mode: the coupled body's own force
  }
  std::cout << "fixed bodies vs standalone: sharp " << worst_sharp << ", diffuse "
            << worst_diffuse << " N/m of " << scale << " N/m\n";
  ASSERT_GT(scale, 1e-3);  // the flow has started: real forces
  // The sharp body: the same operations on the same doubles (measured 0: bit for bit). The
  // coupled body: its per-point sum rho (-F_k dV_k) averaged per point first, against the
  // standalone -rho sum_k F_k dV_k: the summation order only (relative 1e-15 measured; 1e-12).
  EXPECT_EQ(worst_sharp, 0.0);
  EXPECT_LT(worst_diffuse, 1e-12 * scale);
}

// Through fsi: the spring-mounted cylinder of case_cylinder.toml, iterated (IQN-ILS), beside a
// fixed sharp cylinder.
TEST(FluidOutputs, ForcesCsvHasOneRowPerAcceptedWindowWithEveryBody) {
  const auto r = fsi(
      "run", kCase,
      {"run.end_time=0.1", "participants.body.settings.mode=\"spring\"",
       "participants.fluid.settings.grid.cells=[64,64]",
       "participants.fluid.settings.body=[{shape=\"circle\",center=[0.01,0.0],radius=0.1,"
       "coupling=\"velocity\",forcing_iterations=0},{shape=\"circle\",center=[0.45,0.0],"
       "radius=0.1,forcing=\"sharp\"}]",
       "coupling.scheme=\"serial-implicit\"", "coupling.max_iterations=30",
       "coupling.convergence=[{field=\"force\",kind=\"relative\",limit=1e-8}]",
       "coupling.acceleration={kind=\"iqn-ils\",initial_relaxation=0.1}",
       // The outline's geometry too (the partner does not read it; the coupler records it).
       "participants.fluid.settings.participant.writes=[\"force\",\"normal\",\"weight\"]",
       "coupling.exchange=[{field=\"velocity\",from=\"body\",to=\"fluid\",components=2},"
       "{field=\"displacement\",from=\"body\",to=\"fluid\",components=2},"
       "{field=\"force\",from=\"fluid\",to=\"body\",components=2},"
       "{field=\"normal\",from=\"fluid\",to=\"body\",components=2},"
       "{field=\"weight\",from=\"fluid\",to=\"body\",components=1}]"},
      "fluidout-forces");
  ASSERT_EQ(r.code, 0) << r.output;
  std::vector<std::string> names;
  auto cols = read_columns(r.dir / "fluid.forces.csv", &names);
  EXPECT_EQ(names, (std::vector<std::string>{"window", "time", "body1_fx", "body1_fy", "body2_fx",
                                             "body2_fy", "fx", "fy", "momentum_x", "momentum_y",
                                             "courant", "slip", "substeps"}));
  const auto it = read_columns(r.dir / "coupling.csv");
  ASSERT_EQ(it.at("iterations").size(), 10u);
  double iterations = 0;
  for (double x : it.at("iterations")) iterations += x;
  std::cout << "implicit run: " << iterations << " iterations in 10 windows\n";
  EXPECT_GT(iterations, 20.0);  // windows were repeated: the rows below must not show them
  const Eigen::MatrixXd F = interface_field(r.dir, "force");
  ASSERT_EQ(F.rows(), 10);
  ASSERT_EQ(cols.at("window").size(), 10u);  // one row per accepted window, none per iteration
  double sharp = 0.0;
  for (int w = 0; w < 10; ++w) {
    const auto k = static_cast<std::size_t>(w);
    EXPECT_EQ(cols.at("window")[k], w);
    EXPECT_NEAR(cols.at("time")[k], 0.01 * (w + 1), 1e-12);
    // The coupled body's columns are the force the coupler accepted for that window (17 digits
    // in the CSV; the sums in the same order: 1e-14 relative).
    const double fx = F.row(w)(Eigen::seq(0, Eigen::last, 2)).sum();
    const double fy = F.row(w)(Eigen::seq(1, Eigen::last, 2)).sum();
    EXPECT_NEAR(cols.at("body1_fx")[k], fx, 1e-14 * std::abs(fx) + 1e-18) << "window " << w;
    EXPECT_NEAR(cols.at("body1_fy")[k], fy, 1e-14 * std::abs(fx) + 1e-18) << "window " << w;
    EXPECT_NEAR(cols.at("fx")[k], cols.at("body1_fx")[k] + cols.at("body2_fx")[k],
                1e-15 * std::abs(fx));
    sharp = std::max(sharp, std::abs(cols.at("body2_fx")[k]));
  }
  std::cout << "implicit run: max |sharp body f_x| = " << sharp << " N/m\n";
  EXPECT_GT(sharp, 1e-6);  // the moving cylinder's flow reaches it: a real, not a zero, column
  // normal and weight of the moved circle (R = 0.1 m, centred at x0 + d): radial unit normals
  // and equal weights 2 R sin(pi/n) (closed form; 1e-12 for the points' rounding).
  const Eigen::MatrixXd N = interface_field(r.dir, "normal");
  const Eigen::MatrixXd Wt = interface_field(r.dir, "weight");
  const Eigen::MatrixXd D = interface_field(r.dir, "displacement");
  ASSERT_EQ(N.rows(), 10);
  ASSERT_EQ(Wt.cols() * 2, N.cols());
  const auto n = static_cast<double>(Wt.cols());
  for (Eigen::Index k = 0; k < Wt.cols(); ++k) {
    EXPECT_NEAR(Wt(9, k), 2 * 0.1 * std::sin(kPi / n), 1e-12);
    EXPECT_NEAR(std::hypot(N(9, 2 * k), N(9, 2 * k + 1)), 1.0, 1e-12);
  }
  EXPECT_GT(std::abs(D(9, 0)), 1e-5);  // it moved: the geometry written is the current one
}

// ---------------------------------------------------------------------------------------------
// 2. The stress traction against the momentum-balance force.

// Sum over the outline of sigma(X_k + d n_k) n_k w_k at the fluid's current state (w_k: the
// outline's arc lengths, or the probe polygon's when `probe_lengths`).
std::array<double, 2> stress_total(const CoupledFluid& f, double d, bool probe_lengths) {
  const auto xy = f.current_positions();
  const auto nrm = outline_normals(xy);
  std::vector<double> probe(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) probe[i] = xy[i] + d * nrm[i];
  const auto w = outline_weights(probe_lengths ? probe : xy);
  const StressSampler s(f.solver().layout());
  std::array<double, 2> t{0.0, 0.0};
  for (std::size_t k = 0; k < xy.size() / 2; ++k) {
    const auto sg = s.stress(f.solver().u(), f.solver().v(), f.solver().p(), f.density(),
                             f.solver().viscosity(), probe[2 * k], probe[2 * k + 1]);
    t[0] += (sg[0] * nrm[2 * k] + sg[1] * nrm[2 * k + 1]) * w[k];
    t[1] += (sg[1] * nrm[2 * k] + sg[2] * nrm[2 * k + 1]) * w[k];
  }
  return t;
}

// At rest in the CFD1-like channel (Re 20, after 3 s of flow; both forces are of the same
// state, so the comparison does not need the steady state), the participant's
// `traction = "stress"` (window average, probes 2h out, scaled to the probe polygon's lengths)
// integrated with the outline's weights, against the momentum-balance force of the direct
// forcing (total_force()), on h = D/10 and D/20. Measured (this test's output): drag +3.1 % and
// +1.0 % (cylinder), +2.2 % and +0.5 % (cylinder_flag); lift, as a fraction of the drag,
// +0.05 % and +0.008 % (cylinder, lift 0.035 N/m: +14 % and +2.6 % of itself) and +0.03 % and
// +0.16 % (flag, lift 1.05 N/m: +0.4 % and +2.2 %). Asserted: drag within 4 % at D/10 and
// 1.5 % at D/20, the gap smaller on the finer grid (first order: the probe sits O(h) off the
// wall), lift within 0.5 % of the drag. Without the probe-length scaling the drag is 16 % low at
// D/20 (measured 9.75 against 11.59 N/m): the test fails.
TEST(FluidOutputs, StressTractionTotalMeetsTheMomentumBalanceForce) {
  const std::string cylinder = "shape = \"circle\"\ncenter = [0.2, 0.2]\nradius = 0.05";
  const std::string flag = "shape = \"cylinder_flag\"\ncenter = [0.2, 0.2]\nradius = 0.05\n"
                           "flag_length = 0.35\nflag_thickness = 0.02";
  for (const auto& [name, shape] : {std::pair{"cylinder", cylinder}, std::pair{"cylinder_flag", flag}}) {
    double coarse_gap = 0.0;
    for (const double h : {0.01, 0.005}) {
      const CaseSpec spec = read_case(channel(h, shape + "\ntraction = \"stress\""), true);
      CoupledFluid f(spec, ParticipantSettings{});
      run_at_rest(f, 30, 0.1);
      const auto F = f.total_force();
      const auto tr = f.traction();
      const auto w = f.current_weights();
      std::array<double, 2> T{0, 0};
      for (std::size_t k = 0; k < w.size(); ++k) {
        T[0] += tr[2 * k] * w[k];
        T[1] += tr[2 * k + 1] * w[k];
      }
      const double gap = (T[0] - F[0]) / F[0], lift_gap = (T[1] - F[1]) / F[0];
      std::cout << name << " D/" << 0.1 / h << ": momentum balance (" << F[0] << ", " << F[1]
                << ") N/m; stress traction (" << T[0] << ", " << T[1] << "): drag "
                << 100 * gap << " %, lift " << 100 * lift_gap << " % of the drag";
      for (const double d : {1.5, 3.0}) {  // at the window's end, other probe distances
        const auto a = stress_total(f, d * h, true);
        std::cout << "; probes at " << d << "h: (" << a[0] << ", " << a[1] << ")";
      }
      std::cout << "\n";
      EXPECT_GT(F[0], 10.0);  // a real drag (about 11.6 and 14.8 N/m)
      EXPECT_LT(std::abs(gap), h > 0.0075 ? 0.04 : 0.015) << name << " h = " << h;
      EXPECT_LT(std::abs(lift_gap), 0.005) << name << " h = " << h;
      if (h > 0.0075) {
        coarse_gap = std::abs(gap);
      } else {
        EXPECT_LT(std::abs(gap), coarse_gap) << name;
      }
    }
  }
}

// A cylinder (r = 0.05 m) oscillating across a channel at rest, y = A sin(omega t), A = 2 mm,
// 5 Hz, D/10: the probe polygon 2 h out encloses a layer of fluid (m_l = rho 2 pi r d (1 + d/2r)
// = 6.9 kg/m if it moved with the cylinder), so the stress total is the force on the cylinder
// plus the rate of change of that layer's momentum. The momentum-balance force of the direct
// forcing (`total_force()`, which carries the fluid inside the outline) is the reference; it is
// -2.03 m_l a here (the confined added mass). Measured over the second period: the gap of the
// lift is 0.40 m_l a (RMS 4.58 N/m) without the layer term (around a cylinder the layer does not
// move rigidly: potential flow slips past it), and RMS 0.56 N/m with the layer's momentum sampled
// before and after each substep. A rigid-layer term (rho A_k a_k) overshot: RMS 6.6 N/m. Bounds:
// more than 2 N/m without (half the measured), less than 0.3 x that with (2.5x margin).
// The RMS gap between the stress total's lift and the momentum-balance force over the second of
// two periods of a cylinder oscillating across the channel, y = A sin(omega t), A = 2 mm, 5 Hz,
// D/10, in the channel at rest (mean inflow 1e-9 m/s) or in a mean flow.
double oscillating_cylinder_lift_gap(const std::string& inertia, double mean_velocity) {
  const double A = 0.002, omega = 2 * kPi * 5.0, W = 0.002;
  const int windows = 200;  // two periods
  const std::string body = std::string("shape = \"circle\"\ncenter = [0.2, 0.2]\nradius = 0.05\n") +
                           "traction = \"stress\"\ntraction_inertia = \"" + inertia + "\"";
  CaseSpec spec = read_case(channel(0.01, body, "", mean_velocity), true);
  CoupledFluid f(spec, ParticipantSettings{});
  const std::size_t n = f.points();
  double sum = 0.0;
  int count = 0;
  for (int w = 1; w <= windows; ++w) {
    const double t = w * W;
    std::vector<double> u(2 * n, 0.0), d(2 * n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      u[2 * k + 1] = A * omega * std::cos(omega * t);
      d[2 * k + 1] = A * std::sin(omega * t);
    }
    f.solve_window(W, u, d, {});
    const auto F = f.total_force();
    const auto tr = f.traction();
    const auto wt = f.current_weights();
    double T = 0.0;
    for (std::size_t k = 0; k < n; ++k) T += tr[2 * k + 1] * wt[k];
    if (w > windows / 2) {
      sum += (T - F[1]) * (T - F[1]);
      ++count;
    }
  }
  return std::sqrt(sum / count);
}

TEST(FluidOutputs, LayerInertiaTermRemovesTheProbeLayersMassFromTheStressTraction) {
  std::map<std::string, double> rms;
  for (const std::string inertia : {"none", "layer", "layer-flux"}) {
    rms[inertia] = oscillating_cylinder_lift_gap(inertia, 1e-9);
    std::cout << "at rest, traction_inertia = " << inertia << ": RMS gap of the lift "
              << rms[inertia] << " N/m\n";
  }
  EXPECT_GT(rms["none"], 2.0) << "the layer's inertia should show without the term";
  EXPECT_LT(rms["layer"], 0.3 * rms["none"]);
  // At rest the flux through the probe polygon is second order in the motion: "layer-flux"
  // keeps what "layer" gains (the bound of "layer"'s).
  EXPECT_LT(rms["layer-flux"], 0.3 * rms["none"]);
}

// The same cylinder in a mean flow of 1 m/s (Re 100, ramped over 0.5 s: the flow is still
// starting during the two periods). The probe polygon is then crossed by the stream, and the
// momentum it carries through the moving polygon, rho u ((u - U).n), is part of the layer's
// balance, which "layer" leaves out and "layer-flux" subtracts. Measured: RMS gap of the lift
// 1.030 N/m with "layer", 0.827 N/m with "layer-flux" (0.80x; at 0.5 m/s 0.571 and 0.513, at
// 0.2 m/s 0.549 and 0.541: the term grows with the stream). Bound: 0.9x (the measured ratio
// with a margin of half the gain); both must stay below the at-rest "none" gap's 30 %.
TEST(FluidOutputs, LayerFluxTermNarrowsTheGapInAMeanFlow) {
  const double layer = oscillating_cylinder_lift_gap("layer", 1.0);
  const double flux = oscillating_cylinder_lift_gap("layer-flux", 1.0);
  std::cout << "mean flow 1 m/s: RMS gap of the lift, layer " << layer << " N/m, layer-flux "
            << flux << " N/m\n";
  EXPECT_LT(flux, 0.9 * layer);
  EXPECT_LT(layer, 0.3 * 4.58);  // the at-rest gap without the term (test above)
}

// For an affine field u = a x + b y, v = c x - a y (divergence free) and p = e x + f y, bilinear
// interpolation and central differences are exact, so the sampled stress is the closed form
// -rho p I + rho nu (grad u + grad u^T) to round-off, on a uniform and a stretched grid and at
// points off every sample line.
TEST(FluidOutputs, StressSamplerIsExactForAnAffineField) {
  const double a = 0.3, b = -0.7, c = 1.1, e = 2.0, f = -0.5, rho = 1000.0, nu = 1e-3;
  BoundaryConditions bc;
  for (const Grid& g : {Grid::uniform(20, 16, -0.5, 0.1, 1.0, 0.8),
                        Grid::from_faces({0.0, 0.1, 0.25, 0.3, 0.5, 0.6, 0.8, 1.0},
                                         {0.0, 0.2, 0.3, 0.45, 0.7, 0.9})}) {
    const MacLayout lay(g, bc);
    Vec u(lay.n_u()), v(lay.n_v()), p(lay.n_p());
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < lay.nux(); ++i) u[lay.u_index(i, j)] = a * g.xf(i) + b * g.yc(j);
    for (int j = 0; j < lay.nvy(); ++j)
      for (int i = 0; i < g.nx(); ++i) v[lay.v_index(i, j)] = c * g.xc(i) - a * g.yf(j);
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) p[lay.p_index(i, j)] = e * g.xc(i) + f * g.yc(j);
    const StressSampler s(lay);
    double worst = 0.0;
    for (const auto& [x, y] : {std::pair{g.x0() + 0.37 * g.lx(), g.y0() + 0.41 * g.ly()},
                               std::pair{g.x0() + 0.61 * g.lx(), g.y0() + 0.55 * g.ly()}}) {
      const auto sg = s.stress(u, v, p, rho, nu, x, y);
      const double P = rho * (e * x + f * y), mu = rho * nu;
      worst = std::max({worst, std::abs(sg[0] - (-P + 2 * mu * a)), std::abs(sg[1] - mu * (b + c)),
                        std::abs(sg[2] - (-P - 2 * mu * a))});
    }
    EXPECT_LT(worst, 1e-12) << "grid " << g.nx() << " x " << g.ny();  // |P| ~ 1e3 Pa: round-off
  }
}

// ---------------------------------------------------------------------------------------------
// 3. The outline's geometry and segments.

TEST(FluidOutputs, NormalsWeightsAndSegmentsOfTheCoupledOutline) {
  const CaseSpec spec = read_case(channel(0.01, "shape = \"circle\"\ncenter = [0.2, 0.2]\n"
                                                "radius = 0.05"), true);
  CoupledFluid f(spec, ParticipantSettings{});
  const std::size_t n = f.points();
  // A circle of n equal arcs: normals radial, weights the chord 2 R sin(pi/n) (closed forms).
  auto check = [&](double dx, double dy) {
    const auto xy = f.current_positions();
    const auto nrm = f.current_normals();
    const auto w = f.current_weights();
    ASSERT_EQ(nrm.size(), 2 * n);
    ASSERT_EQ(w.size(), n);
    for (std::size_t k = 0; k < n; ++k) {
      const double rx = xy[2 * k] - 0.2 - dx, ry = xy[2 * k + 1] - 0.2 - dy;
      const double r = std::hypot(rx, ry);
      EXPECT_NEAR(nrm[2 * k], rx / r, 1e-12) << k;  // the points' own rounding
      EXPECT_NEAR(nrm[2 * k + 1], ry / r, 1e-12) << k;
      EXPECT_NEAR(w[k], 2 * 0.05 * std::sin(kPi / n), 1e-14) << k;
    }
  };
  check(0.0, 0.0);
  // After a window with a displacement: the current, moved outline.
  std::vector<double> u(2 * n, 0.0), d(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    d[2 * k] = 0.003;
    d[2 * k + 1] = -0.002;
  }
  f.solve_window(0.01, u, d, {});
  check(0.003, -0.002);
  // Clockwise points: still outward.
  std::vector<double> cw;
  for (int k = 0; k < 8; ++k) {
    cw.push_back(std::cos(-2 * kPi * k / 8));
    cw.push_back(std::sin(-2 * kPi * k / 8));
  }
  const auto nc = outline_normals(cw);
  for (int k = 0; k < 8; ++k) EXPECT_GT(nc[2 * k] * cw[2 * k] + nc[2 * k + 1] * cw[2 * k + 1], 0.99);
  EXPECT_THROW(outline_normals({0, 0, 1, 0, 2, 0}), Error);  // no area
  // Segments: the closed polygon through the points in order.
  const auto seg = f.interface_segments();
  ASSERT_EQ(seg.size(), 2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_EQ(seg[2 * k], k);
    EXPECT_EQ(seg[2 * k + 1], (k + 1) % n);
  }
  // A force-coupled circle is an outline too; its segments are the same polygon.
  CaseSpec forced = spec;
  forced.bodies[0].coupling = BodyCoupling::force;
  EXPECT_EQ(CoupledFluid(forced, ParticipantSettings{}).interface_segments(), seg);
}

// The keys: `traction` only on a velocity-coupled body, `traction_probe` only with "stress".
TEST(FluidOutputs, TractionKeysAreCheckedWhereTheyDoNotApply) {
  auto fails = [](const std::string& body, const std::string& what) {
    try {
      read_case(channel(0.01, body), true);
      ADD_FAILURE() << "accepted: " << body;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  const std::string circle = "shape = \"circle\"\ncenter = [0.2, 0.2]\nradius = 0.05\n";
  fails(circle + "traction = \"pressure\"", "stress");
  fails(circle + "traction_probe = 2.0", "applies to `traction = \"stress\"` only");
  fails(circle + "traction = \"stress\"\ntraction_probe = 0.5", "traction_probe");
  fails(circle + "traction_inertia = \"layer\"", "applies to `traction = \"stress\"` only");
  fails(circle + "traction = \"stress\"\ntraction_inertia = \"fluid\"", "traction_inertia");
  try {  // on a body that is not velocity-coupled
    read_case(channel(0.01, circle, "[[body]]\n" + std::string("shape = \"circle\"\n") +
                                        "center = [0.6, 0.2]\nradius = 0.05\ntraction = \"stress\"\n"),
              true);
    ADD_FAILURE() << "traction on a body at rest accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("coupling = \"velocity\"` only"), std::string::npos)
        << e.what();
  }
}

TEST(FluidOutputs, PerturbationActsInACoupledRunOnlyInItsWindow) {
  // `[perturbation]` in a participant's settings: the same uniform kick as standalone
  // (Ns2dCase.PerturbationIsAnImpulseInItsDiskAndWindowOnly), here from t = 0.01 s for 0.01 s in
  // a disk behind the body. Before the kick the two runs are bitwise the same; after it the
  // upward velocity at the disk's centre is larger by about a dt-weighted share of
  // acceleration x duration (1 x 0.01 m/s), less what the pressure spreads over the channel.
  const std::string circle = "shape = \"circle\"\ncenter = [0.2, 0.2]\nradius = 0.05\n";
  const std::string kick = "[perturbation]\nacceleration = [0.0, 1.0]\ncenter = [0.6, 0.2]\n"
                           "radius = 0.05\nstart = 0.01\nduration = 0.01\n";
  const CaseSpec plain = read_case(channel(0.02, circle), true);
  const CaseSpec kicked = read_case(channel(0.02, circle, kick), true);
  ASSERT_TRUE(kicked.perturbation.has_value());
  CoupledFluid a(plain, ParticipantSettings{}), b(kicked, ParticipantSettings{});
  auto v_at = [](const CoupledFluid& f) {
    const auto& m = f.solver().layout();
    const int i = static_cast<int>(std::lround(0.6 / 0.02 - 0.5)), j = static_cast<int>(std::lround(0.2 / 0.02));
    return f.solver().v()[m.v_index(i, j)];
  };
  run_at_rest(a, 1, 0.01);
  run_at_rest(b, 1, 0.01);
  EXPECT_EQ(v_at(a), v_at(b));
  EXPECT_EQ(a.traction(), b.traction());
  run_at_rest(a, 1, 0.01);
  run_at_rest(b, 1, 0.01);
  const double dv = v_at(b) - v_at(a);
  EXPECT_GT(dv, 1e-3) << "the kick did not reach the flow";
  EXPECT_LT(dv, 1.0 * 0.01 * (1.0 + 1e-9)) << "more than the impulse per unit mass";
}

}  // namespace
}  // namespace partita::ns2d
