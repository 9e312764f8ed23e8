// partita-solid as a participant (solid/fem/include/partita/fem/participant.hpp).
//
// Dirichlet-Neumann, real processes (`fsi run` of case_dn.toml with traction_fluid.py as the
// "fluid"): a constant traction gives the standalone solid's response to round-off (explicit
// coupling); a traction that depends on the received displacement (implicit coupling, the
// fixed point being the standalone response) converges to it within the coupling tolerance;
// a missing interface group and a traction of the wrong size are refused with errors naming them.
// IFEM, in process: a rigid translation with constant acceleration gives zero internal force and
// the analytic excess inertia (quad9, tri6, quad8); a uniform stretch gives SVK's closed-form
// internal force; the force's order in the window size is measured.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <iomanip>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/dynamic_solver.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/participant.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {
namespace {

namespace fs = std::filesystem;
using partita::testing::fresh_dir;
using partita::testing::fsi;
using partita::testing::interface_field;
using partita::testing::source;

const fs::path kDir = source("tests/solid_participant");
const fs::path kCase = kDir / "case_dn.toml";
constexpr int kWindows = 20;    // case_dn.toml: end_time / window_size
constexpr double kDt = 0.01;    // s
constexpr double kTy = -200.0;  // Pa, participants.fluid.settings.traction

// The solid's settings of case_dn.toml as `fsi run` hands them over (relative paths against
// the case folder), optionally with extra TOML text appended at the root.
Config participant_settings() {
  const Config root = Config::load(kCase);
  return root.table("participants").table("solid").table("settings");
}

// The same solid standalone: [[traction]] on `interface`, generalized-alpha from rest, the
// library calls partita-solid makes. Returns u at the interface nodes after each step.
Eigen::MatrixXd standalone_response(std::vector<std::size_t>& nodes,
                                    Eigen::MatrixXd* velocity = nullptr) {
  const fs::path dir = fresh_dir("fem-standalone");
  std::ofstream(dir / "solid.toml") << R"(
analysis = "dynamic"
[mesh]
file = "beam.geo"
size = 0.05
order = 2
cells = "quad"
[[materials]]
group = "beam"
model = "saint-venant-kirchhoff"
density = 1000.0
youngs_modulus = 1.0e6
poisson_ratio = 0.3
[[dirichlet]]
group = "clamp"
[[traction]]
group = "interface"
value = [0.0, -200.0]
[dynamic]
time_step = 0.01
end_time = 0.2
rho_inf = 0.8
)";
  SolidCase sc = setup_solid_case(Config::load(dir / "solid.toml", kDir));
  nodes = sc.model->boundary_nodes("interface").nodes;
  GeneralizedAlpha ga(*sc.model, sc.loads.force, sc.dynamics);
  const Eigen::VectorXd zero =
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sc.model->num_dofs()));
  ga.start(zero, zero);
  Eigen::MatrixXd out(kWindows, static_cast<Eigen::Index>(2 * nodes.size()));
  if (velocity) velocity->resize(out.rows(), out.cols());
  for (int n = 0; n < kWindows; ++n) {
    ga.step();
    for (std::size_t i = 0; i < nodes.size(); ++i)
      for (int c = 0; c < 2; ++c) {
        const auto k = static_cast<Eigen::Index>(nodes[i]) * 2 + c;
        out(n, static_cast<Eigen::Index>(2 * i) + c) = ga.u()(k);
        if (velocity) (*velocity)(n, static_cast<Eigen::Index>(2 * i) + c) = ga.v()(k);
      }
  }
  return out;
}

// Interface points of the participant (same mesh, same order) for the Python fluid.
fs::path write_points(const fs::path& dir) {
  const Config s = participant_settings();
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  DirichletNeumannSolid solid(sc, ps, s);
  const fs::path file = dir / "points.csv";
  std::ofstream os(file);
  os << std::setprecision(17);
  const auto& x = solid.coordinates();
  for (std::size_t i = 0; i < solid.points(); ++i) os << x[2 * i] << "," << x[2 * i + 1] << "\n";
  return file;
}

class DirichletNeumann : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fresh_dir("fem-dn"));
    points_ = new fs::path(write_points(*dir_));
    reference_velocity_ = new Eigen::MatrixXd;
    reference_ = new Eigen::MatrixXd(standalone_response(nodes_, reference_velocity_));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete points_;
    delete reference_;
    delete reference_velocity_;
  }
  static std::vector<std::string> sets(std::vector<std::string> extra) {
    extra.push_back("participants.fluid.settings.points_file=\"" + points_->string() + "\"");
    return extra;
  }
  static fs::path* dir_;
  static fs::path* points_;
  static Eigen::MatrixXd* reference_;
  static Eigen::MatrixXd* reference_velocity_;
  static std::vector<std::size_t> nodes_;
};
fs::path* DirichletNeumann::dir_ = nullptr;
fs::path* DirichletNeumann::points_ = nullptr;
Eigen::MatrixXd* DirichletNeumann::reference_ = nullptr;
Eigen::MatrixXd* DirichletNeumann::reference_velocity_ = nullptr;
std::vector<std::size_t> DirichletNeumann::nodes_;

TEST_F(DirichletNeumann, ConstantTractionMatchesStandaloneToRoundOff) {
  const auto r =
      fsi("run", kCase,
          sets({"participants.solid.settings.participant.geometry_fields=true",
                "coupling.exchange=[{field=\"traction\",from=\"fluid\",to=\"solid\",components=2},"
                "{field=\"displacement\",from=\"solid\",to=\"fluid\",components=2},"
                "{field=\"velocity\",from=\"solid\",to=\"fluid\",components=2},"
                "{field=\"normal\",from=\"solid\",to=\"fluid\",components=2},"
                "{field=\"weight\",from=\"solid\",to=\"fluid\"}]"}),
          "fem-dn-explicit");
  ASSERT_EQ(r.code, 0) << r.output;
  const Eigen::MatrixXd u = interface_field(r.dir, "displacement");
  ASSERT_EQ(u.rows(), kWindows);
  ASSERT_EQ(u.cols(), reference_->cols());
  const double scale = reference_->cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1e-4);  // the beam moved: a real comparison
  const double err = (u - *reference_).cwiseAbs().maxCoeff() / scale;
  // Round-off: the same generalized-alpha steps; the loads differ only in summation order
  // (nodal interpolation of a uniform traction, sum N_b = 1 to 1e-16), Newton's stopping
  // tolerance is 1e-10, so 1e-12 leaves room for one ulp-level difference per step to grow.
  RecordProperty("relative_difference", std::to_string(err));
  std::cout << "explicit, constant traction: max |u - u_standalone| / max |u| = " << err
            << " (max |u| = " << scale << " m)\n";
  EXPECT_LT(err, 1e-12);
  // The velocity written is the standalone run's, to the same round-off.
  const Eigen::MatrixXd v = interface_field(r.dir, "velocity");
  ASSERT_EQ(v.rows(), kWindows);
  ASSERT_EQ(v.cols(), reference_velocity_->cols());
  const double vscale = reference_velocity_->cwiseAbs().maxCoeff();
  ASSERT_GT(vscale, 1e-3);
  const double verr = (v - *reference_velocity_).cwiseAbs().maxCoeff() / vscale;
  std::cout << "explicit, constant traction: max |v - v_standalone| / max |v| = " << verr << "\n";
  EXPECT_LT(verr, 1e-12);
  // geometry_fields: the constant normals (0, 1) of the top edge and weights summing to its
  // length, in every window.
  const Eigen::MatrixXd normal = interface_field(r.dir, "normal");
  const Eigen::MatrixXd weight = interface_field(r.dir, "weight");
  ASSERT_EQ(normal.rows(), kWindows);
  for (Eigen::Index k = 0; k < normal.cols(); k += 2) {
    EXPECT_NEAR(normal(kWindows - 1, k), 0.0, 1e-14);
    EXPECT_NEAR(normal(kWindows - 1, k + 1), 1.0, 1e-14);
  }
  EXPECT_NEAR(weight.row(kWindows - 1).sum(), 1.0, 1e-13);
  // The declared points for a partner: same coordinates as the fluid's points file.
  {
    std::ifstream pts(r.dir / "solid.interface.csv"), ours(*points_);
    std::string header, a, b;
    std::getline(pts, header);
    EXPECT_EQ(header, "x,y,weight,nx,ny");
    int n = 0;
    while (std::getline(ours, b)) {
      ASSERT_TRUE(std::getline(pts, a)) << "row " << n;
      double x1, y1, x2, y2;
      ASSERT_EQ(std::sscanf(a.c_str(), "%lf,%lf", &x1, &y1), 2);
      ASSERT_EQ(std::sscanf(b.c_str(), "%lf,%lf", &x2, &y2), 2);
      EXPECT_EQ(x1, x2);
      EXPECT_EQ(y1, y2);
      ++n;
    }
    EXPECT_EQ(n, static_cast<int>(nodes_.size()));
  }
  // The solid's own output: one row per accepted window with the tip probe (1, 0.1), which is
  // an interface point: the same numbers as interface.h5 (12 digits written).
  std::ifstream csv(r.dir / "solid.points.csv");
  std::string line, last;
  int rows = 0;
  std::getline(csv, line);
  EXPECT_EQ(line, "window,time,tip_ux,tip_uy");
  while (std::getline(csv, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, kWindows);
  std::size_t tip = nodes_.size();
  const Config s = participant_settings();
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const auto& X = sc.model->mesh().nodes[nodes_[i]];
    if (std::abs(X[0] - 1.0) < 1e-12 && std::abs(X[1] - 0.1) < 1e-12) tip = i;
  }
  ASSERT_LT(tip, nodes_.size());
  double window = 0, time = 0, ux = 0, uy = 0;
  ASSERT_EQ(std::sscanf(last.c_str(), "%lf,%lf,%lf,%lf", &window, &time, &ux, &uy), 4) << last;
  EXPECT_EQ(window, kWindows - 1);
  EXPECT_NEAR(time, kWindows * kDt, 1e-12);
  EXPECT_NEAR(uy, u(kWindows - 1, static_cast<Eigen::Index>(2 * tip) + 1), 1e-11 * scale);
}

// The fluid's traction t = t0 - k (u - u_ref), with u_ref the standalone response to t0, under
// an implicit scheme: returns max |u - u_ref| / max |u_ref| and the total coupling iterations.
std::pair<double, double> spring_run(const fs::path& dir, const Eigen::MatrixXd& reference,
                                     const std::vector<std::string>& scheme,
                                     const std::string& tag) {
  const fs::path ref = dir / "reference.csv";
  {
    std::ofstream os(ref);
    os << std::setprecision(17);
    for (Eigen::Index n = 0; n < reference.rows(); ++n) {
      for (Eigen::Index j = 0; j < reference.cols(); ++j) os << (j ? "," : "") << reference(n, j);
      os << "\n";
    }
  }
  std::vector<std::string> sets = scheme;
  for (const std::string& a :
       {std::string("coupling.max_iterations=60"),
        std::string("coupling.acceleration={kind=\"iqn-ils\",initial_relaxation=0.5}"),
        std::string("participants.fluid.settings.mode=\"spring\""),
        std::string("participants.fluid.settings.stiffness=2.0e4"),
        "participants.fluid.settings.reference_file=\"" + ref.string() + "\""})
    sets.push_back(a);
  const auto r = fsi("run", kCase, sets, tag);
  EXPECT_EQ(r.code, 0) << r.output;
  if (r.code != 0) return {1.0, 0.0};
  const double iterations = testing::summary_number(r.dir, "iterations");
  const Eigen::MatrixXd u = interface_field(r.dir, "displacement");
  EXPECT_EQ(u.rows(), kWindows);
  if (u.rows() != kWindows) return {1.0, iterations};
  return {(u - reference).cwiseAbs().maxCoeff() / reference.cwiseAbs().maxCoeff(), iterations};
}

TEST_F(DirichletNeumann, DisplacementDependentTractionConvergesToStandalone) {
  // Serial (fluid first): the iterated vector is the solid's displacement.
  const auto [err, iterations] = spring_run(
      *dir_, *reference_,
      sets({"coupling.scheme=\"serial-implicit\"",
            "coupling.convergence=[{field=\"displacement\",kind=\"relative\",limit=1e-9}]"}),
      "fem-dn-implicit");
  std::cout << "serial-implicit, spring traction: max |u - u_standalone| / max |u| = " << err
            << ", " << iterations << " coupling iterations in " << kWindows << " windows\n";
  EXPECT_GT(iterations, 2.0 * kWindows);  // it did iterate: checkpoints were restored
  // Coupling tolerance: relative 1e-9 per window on the displacement (measured 2.5e-11: IQN-ILS
  // overshoots the limit in its last iteration); an error left in one window is carried by the
  // dynamics into the next ones, so the bound is 10x the limit. A solid that did not restore
  // its checkpoint would advance twice per window (error O(1)).
  EXPECT_LT(err, 1e-8);
}

TEST_F(DirichletNeumann, DisplacementDependentTractionConvergesUnderParallelCoupling) {
  // Jacobi: fluid and solid solve at once, each from the other's last iterate.
  const auto [err, iterations] = spring_run(
      *dir_, *reference_,
      sets({"coupling.scheme=\"parallel-implicit\"",
            "coupling.convergence=[{field=\"displacement\",kind=\"relative\",limit=1e-9},"
            "{field=\"traction\",kind=\"relative\",limit=1e-9}]"}),
      "fem-dn-parallel");
  std::cout << "parallel-implicit, spring traction: max |u - u_standalone| / max |u| = " << err
            << ", " << iterations << " coupling iterations\n";
  EXPECT_GT(iterations, 2.0 * kWindows);
  EXPECT_LT(err, 1e-8);  // as the serial test (measured 9.4e-12)
}

TEST_F(DirichletNeumann, MissingInterfaceGroupListsTheMeshGroups) {
  const auto r =
      fsi("run", kCase, sets({"participants.solid.settings.participant.interface=\"wet\""}),
          "fem-dn-nogroup");
  EXPECT_NE(r.code, 0) << r.output;
  // The solid's message (its log; fsi shows the log's tail unless the coupler stopped the run
  // on the solid's mesh-less failure Hello first: a race in the coupler, see docs/solid_fem.md).
  const std::string log = testing::slurp(r.dir / "solid.log");
  EXPECT_NE(log.find("no physical group `wet`"), std::string::npos) << log;
  for (const char* g : {"`beam` (surface)", "`clamp` (curve)", "`interface` (curve)"})
    EXPECT_NE(log.find(g), std::string::npos) << g << "\n" << log;
  EXPECT_NE(log.find("participant.interface"), std::string::npos) << log;
  EXPECT_NE(r.output.find("solid"), std::string::npos) << r.output;
}

TEST_F(DirichletNeumann, TractionWithOneComponentIsRefused) {
  const auto r =
      fsi("run", kCase,
          sets({"coupling.exchange=[{field=\"traction\",from=\"fluid\",to=\"solid\",components=1},"
                "{field=\"displacement\",from=\"solid\",to=\"fluid\",components=2},"
                "{field=\"velocity\",from=\"solid\",to=\"fluid\",components=2}]",
                "participants.fluid.settings.components=1"}),
          "fem-dn-components");
  EXPECT_NE(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("field `traction` (read by the solid) has 1 component(s)"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("components = 2"), std::string::npos) << r.output;
}

TEST_F(DirichletNeumann, ExchangesTheModeDoesNotHaveAreRefusedNamingItsFields) {
  // The case asks the solid for `normal` without participant.geometry_fields.
  const auto r =
      fsi("run", kCase,
          sets({"coupling.exchange=[{field=\"traction\",from=\"fluid\",to=\"solid\",components=2},"
                "{field=\"displacement\",from=\"solid\",to=\"fluid\",components=2},"
                "{field=\"velocity\",from=\"solid\",to=\"fluid\",components=2},"
                "{field=\"normal\",from=\"solid\",to=\"fluid\",components=2}]"}),
          "fem-dn-fields");
  EXPECT_NE(r.code, 0) << r.output;
  // The library's refusal reaches the coupler (and fsi's headline) at once; the solid's own
  // message, with the mode's fields, is in its log (fsi may show the log's tail before the
  // solid wrote it: the coupler already stopped the run).
  EXPECT_NE(r.output.find("field `normal` has not been written"), std::string::npos) << r.output;
  const std::string log = testing::slurp(r.dir / "solid.log");
  EXPECT_NE(log.find("participant.geometry_fields = true"), std::string::npos) << log;
}

TEST_F(DirichletNeumann, WrongTractionSizeAndNonFiniteValuesAreRefused) {
  const Config s = participant_settings();
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  DirichletNeumannSolid solid(sc, ps, s);
  solid.start(kDt);
  std::vector<double> t(solid.points(), 0.0);  // one value per point instead of two
  try {
    solid.solve_window(t);
    FAIL() << "a traction of " << t.size() << " values was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("field `traction`: got " + std::to_string(t.size())),
              std::string::npos)
        << e.what();
  }
  t.assign(2 * solid.points(), 0.0);
  t[3] = std::nan("");
  try {
    solid.solve_window(t);
    FAIL() << "a NaN traction was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
}

TEST_F(DirichletNeumann, NormalsAndWeightsOfTheTopEdge) {
  const Config s = participant_settings();
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  DirichletNeumannSolid solid(sc, ps, s);
  const auto n = solid.normals();
  const auto w = solid.weights();
  double total = 0.0;
  for (std::size_t i = 0; i < solid.points(); ++i) {
    EXPECT_NEAR(n[2 * i], 0.0, 1e-14);  // the top edge y = 0.1: outward normal (0, 1)
    EXPECT_NEAR(n[2 * i + 1], 1.0, 1e-14);
    total += w[i];
  }
  EXPECT_NEAR(total, 1.0, 1e-13);  // the edge's length, m
}

TEST_F(DirichletNeumann, SubstepsFollowTheTractionRampBetweenWindows) {
  // participant.substeps = 2 with windows of 0.02 s against 1 substep with windows of 0.01 s
  // under a traction that is constant up to t = 0.02 s (the first big window, whose load is on
  // from t = 0) and then ramps linearly: the substep loads, interpolated linearly between the
  // window ends at t_{k+1-af}, are the ramp's values there, so both runs take the same steps
  // (to round-off: the interpolated loads are computed differently).
  const Config s = participant_settings();
  ParticipantSettings ps1 = read_participant_settings(s), ps2 = ps1;
  ps2.substeps = 2;
  SolidCase s1 = setup_participant_case(s, ps1), s2 = setup_participant_case(s, ps2);
  DirichletNeumannSolid one(s1, ps1, s), two(s2, ps2, s);
  one.start(kDt);
  two.start(2 * kDt);
  auto ramp = [&](double t) {
    std::vector<double> tr(2 * one.points(), 0.0);
    const double f = t <= 2 * kDt + 1e-12 ? 1.0 : 1.0 + (t - 2 * kDt) / 0.1;
    for (std::size_t i = 0; i < one.points(); ++i) tr[2 * i + 1] = kTy * f;
    return tr;
  };
  double worst = 0.0, scale = 0.0;
  for (int n = 0; n < kWindows / 2; ++n) {
    one.solve_window(ramp((2 * n + 1) * kDt));
    one.solve_window(ramp((2 * n + 2) * kDt));
    two.solve_window(ramp((2 * n + 2) * kDt));
    const auto a = one.displacement(), b = two.displacement();
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      scale = std::max(scale, std::abs(a[i]));
    }
  }
  std::cout << "substeps: max |u_2x0.01 - u_1x0.01| / max |u| = " << worst / scale << "\n";
  EXPECT_GT(scale, 1e-3);
  EXPECT_LT(worst, 1e-12 * scale);  // round-off (as the standalone comparison)
  // The integrator's time step is window / substeps.
  EXPECT_NEAR(two.integrator().time(), kWindows * kDt, 1e-12);
}

TEST_F(DirichletNeumann, TimeVaryingTractionIsLoadedAtTheGeneralizedAlphaPoint) {
  // Pins the load's time level against an in-process generalized-alpha loop that evaluates the
  // traction history g at t_{n+1-af} = t_n + (1 - af) dt (dynamic_solver.hpp's convention,
  // af = rho_inf / (1 + rho_inf) = 0.44 here), g being the coupled run's history: the first
  // window's traction is on from t = 0 (constant over the first window, which also sets a0),
  // then linear between the window ends. The windows receive g(t_{n+1}) = T(1 + t/0.1) (a
  // steep ramp, so a load taken at t_n + af dt instead, or a start from zero load, is off by
  // ~1e-3 relative). With substeps = 1 and 2 (windows dt and 2 dt, steps of dt).
  const Config s = participant_settings();
  const double slope = 1.0 / 0.1;  // 1/s
  for (int substeps : {1, 2}) {
    ParticipantSettings ps = read_participant_settings(s);
    ps.substeps = substeps;
    SolidCase sd = setup_participant_case(s, ps), sr = setup_participant_case(s, ps);
    DirichletNeumannSolid solid(sd, ps, s);
    solid.start(substeps * kDt);
    const double first_end = substeps * kDt;  // g is constant up to the first window's end
    auto g = [&](double t) { return kTy * (1.0 + slope * std::max(t, first_end)); };
    // Reference: the standalone library calls with the load set per step.
    const Model& model = *sr.model;
    sr.dynamics.time_step = kDt;
    GeneralizedAlpha ga(model, sr.loads.force, sr.dynamics);
    const std::vector<std::size_t>& nodes = model.boundary_nodes("interface").nodes;
    const auto nd = static_cast<Eigen::Index>(model.num_dofs());
    auto load = [&](double t) {
      Eigen::VectorXd tr = Eigen::VectorXd::Zero(nd);
      for (std::size_t n : nodes) tr(static_cast<Eigen::Index>(n) * 2 + 1) = g(t);
      return Eigen::VectorXd(sr.loads.force + model.nodal_traction_load("interface", tr));
    };
    ga.set_external_force(load(0.0));
    ga.start(Eigen::VectorXd::Zero(nd), Eigen::VectorXd::Zero(nd));
    const double af = ga.alpha_f();
    ASSERT_GT(std::abs(1.0 - 2.0 * af), 0.1);  // the two time levels differ
    double worst = 0.0, scale = 0.0;
    std::vector<double> tr(2 * solid.points(), 0.0);
    for (int w = 0; w < kWindows / substeps; ++w) {
      for (std::size_t i = 0; i < solid.points(); ++i) tr[2 * i + 1] = g((w + 1) * substeps * kDt);
      solid.solve_window(tr);
      for (int k = 0; k < substeps; ++k) {
        const int n = w * substeps + k;
        ga.set_external_force(load(n * kDt + (1.0 - af) * kDt));
        ga.step();
      }
      const auto u = solid.displacement();
      for (std::size_t i = 0; i < nodes.size(); ++i)
        for (int c = 0; c < 2; ++c) {
          const double ref = ga.u()(static_cast<Eigen::Index>(nodes[i]) * 2 + c);
          worst = std::max(worst, std::abs(u[2 * i + static_cast<std::size_t>(c)] - ref));
          scale = std::max(scale, std::abs(ref));
        }
    }
    std::cout << "substeps " << substeps << ", traction ramp: max |u - u_ga(f(t_{n+1-af}))| / "
              << "max |u| = " << worst / scale << "\n";
    EXPECT_GT(scale, 1e-3);
    // Round-off: the same steps, the loads interpolated instead of evaluated (both linear).
    EXPECT_LT(worst, 1e-12 * scale) << "substeps = " << substeps;
  }
}

TEST_F(DirichletNeumann, RestartStateContinuesBitForBit) {
  // A solid saved at the start of window 10 and restored into a fresh one continues exactly as
  // the original (the restart checkpoint's promise); a blob for another window, or a cut one,
  // is refused with an error saying what did not match.
  const Config s = participant_settings();
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sa = setup_participant_case(s, ps), sb = setup_participant_case(s, ps);
  DirichletNeumannSolid a(sa, ps, s), b(sb, ps, s);
  a.start(kDt);
  b.start(kDt);
  std::vector<double> t(2 * a.points());
  auto traction = [&](int n) {  // a ramp, so the previous window's load matters
    for (std::size_t i = 0; i < a.points(); ++i) t[2 * i + 1] = kTy * (n + 1) / kWindows;
    return std::span<const double>(t);
  };
  std::vector<std::uint8_t> blob;
  for (int n = 0; n < kWindows; ++n) {
    if (n == 10) blob = a.save_state(10);
    a.solve_window(traction(n));
  }
  b.restore_state(blob, 10);
  for (int n = 10; n < kWindows; ++n) b.solve_window(traction(n));
  EXPECT_EQ(a.displacement(), b.displacement());
  EXPECT_EQ(a.velocity(), b.velocity());
  EXPECT_GT(std::abs(a.displacement()[1]), 0.0);
  try {
    b.restore_state(blob, 11);
    FAIL() << "a blob of window 10 was accepted for window 11";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("saved at the start of window 10"), std::string::npos)
        << e.what();
  }
  const std::vector<std::uint8_t> cut(blob.begin(),
                                      blob.begin() + static_cast<long>(blob.size() / 2));
  EXPECT_THROW(b.restore_state(cut, 10), Error);
}

TEST_F(DirichletNeumann, FsiRestartContinuesTheInterfaceHistoryBitForBit) {
  // serial-implicit with restart checkpoints every 5 windows; the last checkpoint is removed
  // and the run restarted from window 10: the interface history must equal the uninterrupted
  // one to the last bit (the solid's blob holds u, v, a, t and the previous window's load).
  const auto help = fsi("--help", "", {}, "fem-dn-help");
  if (help.output.find("--restart") == std::string::npos)
    GTEST_SKIP() << "this fsi has no `run --restart` yet";
  const std::vector<std::string> implicit = {
      "coupling.scheme=\"serial-implicit\"", "run.checkpoint_interval=5",
      "coupling.convergence=[{field=\"displacement\",kind=\"relative\",limit=1e-9}]"};
  const auto r = fsi("run", kCase, sets(implicit), "fem-dn-restart");
  ASSERT_EQ(r.code, 0) << r.output;
  const Eigen::MatrixXd full = interface_field(r.dir, "displacement");
  ASSERT_TRUE(fs::remove(r.dir / "checkpoints" / "w15.h5")) << "no checkpoint of window 15";
  const std::string cmd = "'" + testing::binary("fsi").string() + "' run --restart '" +
                          r.dir.string() + "' --quiet > '" + (r.dir / "restart.out").string() +
                          "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::slurp(r.dir / "restart.out");
  EXPECT_NE(testing::slurp(r.dir / "solid.log").find("restarted at window 10"), std::string::npos);
  const Eigen::MatrixXd again = interface_field(r.dir, "displacement");
  ASSERT_EQ(again.rows(), full.rows());
  EXPECT_EQ((again - full).cwiseAbs().maxCoeff(), 0.0);
  // The solid's points CSV keeps windows 0-9 and continues from 10: 0..19 once each.
  std::ifstream csv(r.dir / "solid.points.csv");
  std::string line;
  std::getline(csv, line);
  int expected = 0;
  while (std::getline(csv, line)) EXPECT_EQ(std::atoi(line.c_str()), expected++) << line;
  EXPECT_EQ(expected, kWindows);
}

// --- IFEM ------------------------------------------------------------------------------------

// mesh: the [mesh] keys (default quad9 on beam.geo).
constexpr const char* kQuad9 = "file = \"beam.geo\"\nsize = 0.05\norder = 2\ncells = \"quad\"\n";
Config ifem_settings(const std::string& mode, const std::string& extra = "",
                     const std::string& mesh = kQuad9) {
  const fs::path dir = fresh_dir("fem-ifem");
  std::ofstream(dir / "solid.toml") << "[participant]\nmode = \"" << mode << "\"\n"
                                    << (mode == "ifem" ? "fluid_density = 400.0\n" : "") << R"(
[mesh]
)" << mesh << R"(
[[materials]]
group = "beam"
model = "saint-venant-kirchhoff"
density = 1000.0
youngs_modulus = 1.0e6
poisson_ratio = 0.3
)" << extra;
  return Config::load(dir / "solid.toml", kDir);
}

TEST(Ifem, RigidTranslationWithConstantAccelerationGivesTheExcessInertia) {
  const Config s = ifem_settings("ifem");
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  ImmersedSolid solid(sc, ps, s);
  const Eigen::Vector2d a0(0.3, -1.2);  // m/s^2
  const double dt = 0.01, area = 1.0 * 0.1, rho_s = 1000.0, rho_f = 400.0;
  std::vector<double> v(2 * solid.points());
  for (int n = 1; n <= 5; ++n) {
    for (std::size_t i = 0; i < solid.points(); ++i)
      for (int c = 0; c < 2; ++c) v[2 * i + static_cast<std::size_t>(c)] = a0(c) * n * dt;
    solid.solve_window(v, dt);
  }
  // Trapezoidal displacement of v = a0 t: exact, u = a0 t^2 / 2.
  const double t = 5 * dt;
  for (Eigen::Index i = 0; i < solid.u().size(); i += 2)
    ASSERT_NEAR(solid.u()(i), 0.5 * a0(0) * t * t, 1e-15);
  // No strain, no internal force (round-off of F = I + grad(constant) relative to E = 1e6 Pa:
  // grad of a constant field is ~1e-16 u / h, stress ~E 1e-16 u/h, times area).
  EXPECT_LT(solid.internal_force().cwiseAbs().maxCoeff(), 1e-9);
  // Excess inertia: sum over the nodes of each component = (rho_s - rho_f) area a0 (the
  // consistent mass of a rigid acceleration sums to the body's mass), and every node
  // F_a = -(rho_s - rho_f) int N_a dV a0 (rows of the consistent mass sum to the lumped mass).
  const auto F = solid.force();
  const auto w = solid.weights();
  Eigen::Vector2d total = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < solid.points(); ++i)
    for (int c = 0; c < 2; ++c) {
      const double f = F[2 * i + static_cast<std::size_t>(c)];
      total(c) += f;
      EXPECT_NEAR(f, -(rho_s - rho_f) * w[i] * a0(c), 1e-12 * (rho_s - rho_f) * area * a0.norm());
    }
  for (int c = 0; c < 2; ++c)
    EXPECT_NEAR(total(c), -(rho_s - rho_f) * area * a0(c), 1e-12 * (rho_s - rho_f) * area);
}

// Rigid translation v = a0 t on a quadratic mesh whose corner nodes have int N_a dV <= 0 (tri6:
// exactly 0, quad8: -A/12): every node of the body is declared and moves, the weights are
// positive and sum to the area, and the force is the consistent excess inertia.
void rigid_translation_on(const std::string& mesh, std::size_t expect_points) {
  const Config s = ifem_settings("ifem", "", mesh);
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  ImmersedSolid solid(sc, ps, s);
  const Model& model = *sc.model;
  // Every node of the mesh is a node of some element of the beam (gmsh writes no others).
  EXPECT_EQ(solid.points(), model.mesh().nodes.size());
  EXPECT_EQ(solid.points(), expect_points);
  const Eigen::VectorXd row_sums = model.nodal_volumes();
  int nonpositive_row_sums = 0;
  for (Eigen::Index n = 0; n < row_sums.size(); ++n) nonpositive_row_sums += row_sums(n) < 1e-15;
  EXPECT_GT(nonpositive_row_sums, 0) << "the mesh does not exercise the corner nodes";
  const auto w = solid.weights();
  double total_w = 0.0;
  for (double wi : w) {
    EXPECT_GT(wi, 0.0);
    total_w += wi;
  }
  const double area = 1.0 * 0.1, drho = 1000.0 - 400.0, dt = 0.01;
  EXPECT_NEAR(total_w, area, 1e-14);
  const Eigen::Vector2d a0(0.3, -1.2);
  std::vector<double> v(2 * solid.points());
  for (int n = 1; n <= 5; ++n) {
    for (std::size_t i = 0; i < solid.points(); ++i)
      for (int c = 0; c < 2; ++c) v[2 * i + static_cast<std::size_t>(c)] = a0(c) * n * dt;
    solid.solve_window(v, dt);
  }
  const double t = 5 * dt;
  for (Eigen::Index i = 0; i < solid.u().size(); ++i)
    ASSERT_NEAR(solid.u()(i), 0.5 * a0(i % 2) * t * t, 1e-15) << "dof " << i << " did not move";
  EXPECT_LT(solid.internal_force().cwiseAbs().maxCoeff(), 1e-9);
  const auto F = solid.force();
  Eigen::Vector2d total = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < solid.points(); ++i)
    for (int c = 0; c < 2; ++c) {
      const double f = F[2 * i + static_cast<std::size_t>(c)];
      total(c) += f;
      // Consistent mass: node a's share is the row sum int N_a dV (0 at tri6 corners).
      EXPECT_NEAR(f, -drho * row_sums(static_cast<Eigen::Index>(i)) * a0(c),
                  1e-12 * drho * area * a0.norm());
    }
  for (int c = 0; c < 2; ++c) EXPECT_NEAR(total(c), -drho * area * a0(c), 1e-12 * drho * area);
}

TEST(Ifem, RigidTranslationOnTri6DeclaresAndMovesTheCornerNodes) {
  // beam_tri.geo (no Recombine): 20 x 2 transfinite quads split in 80 tri6, 21 x 3 corners +
  // 60 + 42 + 40 midsides = 205 nodes, the default cells = "simplex", order = 2.
  rigid_translation_on(
      "file = \"beam_tri.geo\"\nsize = 0.05\norder = 2\ncells = \"simplex\"\n", 205);
}

TEST(Ifem, RigidTranslationOnQuad8DeclaresAndMovesTheCornerNodes) {
  // 20 x 2 quad8 cells: 21 x 3 corners + 20 x 3 + 21 x 2 midsides = 165 nodes.
  rigid_translation_on(
      "file = \"beam.geo\"\nsize = 0.05\norder = 2\ncells = \"quad\"\n"
      "second_order = \"incomplete\"\n",
      165);
}

TEST(Ifem, CoupledRunThroughFsiReturnsTheExcessInertia) {
  // The same rigid motion through `fsi run` (case_ifem.toml, velocity_fluid.py): the mode,
  // mesh and field names as a fluid sees them, and the force of every window.
  const Config s =
      Config::load(kDir / "case_ifem.toml").table("participants").table("solid").table("settings");
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  ImmersedSolid solid(sc, ps, s);
  const fs::path dir = fresh_dir("fem-ifem-run");
  {
    std::ofstream os(dir / "points.csv");
    os << std::setprecision(17);
    const auto& x = solid.coordinates();
    for (std::size_t i = 0; i < solid.points(); ++i) os << x[2 * i] << "," << x[2 * i + 1] << "\n";
  }
  const auto r =
      fsi("run", kDir / "case_ifem.toml",
          {"participants.fluid.settings.points_file=\"" + (dir / "points.csv").string() + "\""},
          "fem-ifem-run");
  ASSERT_EQ(r.code, 0) << r.output;
  const Eigen::MatrixXd F = interface_field(r.dir, "force");
  const Eigen::MatrixXd W = interface_field(r.dir, "weight");
  ASSERT_EQ(F.rows(), 5);
  ASSERT_EQ(F.cols(), static_cast<Eigen::Index>(2 * solid.points()));
  const auto w = solid.weights();
  const double drho = 1000.0 - 400.0, a0[2] = {0.3, -1.2};
  double err = 0.0;
  for (Eigen::Index n = 0; n < F.rows(); ++n)
    for (std::size_t i = 0; i < solid.points(); ++i) {
      EXPECT_DOUBLE_EQ(W(n, static_cast<Eigen::Index>(i)), w[i]);
      for (int c = 0; c < 2; ++c)
        err = std::max(err,
                       std::abs(F(n, static_cast<Eigen::Index>(2 * i) + c) + drho * w[i] * a0[c]));
    }
  // Round-off relative to the total force (rho_s - rho_f) A |a0| = 74 N/m.
  EXPECT_LT(err, 1e-12 * drho * 0.1 * 1.24) << "max |F - F_exact| = " << err;
}

TEST(Ifem, RestartStateContinuesBitForBit) {
  const Config s = ifem_settings("ifem");
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sa = setup_participant_case(s, ps), sb = setup_participant_case(s, ps);
  ImmersedSolid a(sa, ps, s), b(sb, ps, s);
  std::vector<double> v(2 * a.points());
  auto velocity = [&](int n) {  // a shear that grows: strain and acceleration both nonzero
    const auto& X = a.coordinates();
    for (std::size_t i = 0; i < a.points(); ++i) v[2 * i + 1] = 0.01 * n * n * X[2 * i];
    return std::span<const double>(v);
  };
  std::vector<std::uint8_t> blob;
  Eigen::VectorXd f_int3, inertia3;
  for (int n = 0; n < 6; ++n) {
    if (n == 3) {
      blob = a.save_state(3);
      f_int3 = a.internal_force();
      inertia3 = a.excess_inertia();
    }
    a.solve_window(velocity(n), 0.01);
  }
  b.restore_state(blob, 3);
  // The diagnostics of the restored state: f_int exactly (a function of u), the excess inertia
  // to round-off (recovered from the saved force).
  EXPECT_EQ((b.internal_force() - f_int3).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_GT(inertia3.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((b.excess_inertia() - inertia3).cwiseAbs().maxCoeff(),
            1e-12 * (f_int3.cwiseAbs().maxCoeff() + inertia3.cwiseAbs().maxCoeff()));
  for (int n = 3; n < 6; ++n) b.solve_window(velocity(n), 0.01);
  EXPECT_EQ(a.force(), b.force());
  EXPECT_GT(std::abs(a.internal_force().maxCoeff()), 0.0);
  // A Dirichlet-Neumann blob is not an IFEM state.
  const Config sd = participant_settings();
  const ParticipantSettings pd = read_participant_settings(sd);
  SolidCase sc = setup_participant_case(sd, pd);
  DirichletNeumannSolid dn(sc, pd, sd);
  dn.start(0.01);
  try {
    b.restore_state(dn.save_state(3), 3);
    FAIL() << "a Dirichlet-Neumann blob was accepted by an IFEM solid";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("participant.mode changed"), std::string::npos)
        << e.what();
  }
}

TEST(Ifem, CheckpointRestoreRepeatsTheWindow) {
  // Implicit coupling (the semi-implicit variant iterates within the window): a window solved
  // after restore_checkpoint() gives what it gave the first time, and a different velocity in
  // between leaves no trace.
  const Config s = ifem_settings("ifem-semi-implicit");
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  ImmersedSolid solid(sc, ps, s);
  const auto& X = solid.coordinates();
  std::vector<double> v(X.size()), w(X.size());
  for (std::size_t i = 0; i < solid.points(); ++i) {
    v[2 * i + 1] = 0.05 * X[2 * i];  // a bending-like shear
    w[2 * i] = -0.03 * X[2 * i + 1];
  }
  solid.solve_window(v, 0.01);
  solid.save_checkpoint();
  const Eigen::VectorXd f_int_saved = solid.internal_force();
  const std::vector<double> force_saved = solid.force();
  solid.solve_window(w, 0.01);
  const auto first = solid.force();
  const Eigen::VectorXd u_first = solid.u();
  solid.restore_checkpoint();
  // The diagnostic getters come back with the state (not the rejected iterate's).
  EXPECT_EQ((solid.internal_force() - f_int_saved).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(solid.force(), force_saved);
  solid.solve_window(v, 0.01);  // another iterate
  solid.restore_checkpoint();
  solid.solve_window(w, 0.01);
  EXPECT_EQ(solid.force(), first);
  EXPECT_EQ((solid.u() - u_first).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_NEAR(solid.time(), 0.02, 1e-15);
}

TEST(Ifem, BuoyantGravityAtRest) {
  const Config s = ifem_settings("ifem", "[body_force]\ngravity = [0.0, -9.81]\n");
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  ImmersedSolid solid(sc, ps, s);
  double fy = 0.0, fx = 0.0;
  for (std::size_t i = 0; i < solid.points(); ++i) {
    fx += solid.force()[2 * i];
    fy += solid.force()[2 * i + 1];
  }
  // The solid's weight less its buoyancy pushes the fluid down: (rho_s - rho_f) A g.
  EXPECT_NEAR(fy, (1000.0 - 400.0) * 0.1 * -9.81, 1e-10);
  EXPECT_NEAR(fx, 0.0, 1e-12);
}

TEST(Ifem, UniformStretchGivesTheStaticInternalForce) {
  // Semi-implicit: force = -f_int(u) only. A velocity field v = B X for one window of dt moves
  // the nodes to u = dt (v_0 + v_1)/2 = dt/2 B X from rest; compare with f_int at that u from a
  // standalone static solve with the same displacement prescribed on every node.
  const Config s = ifem_settings("ifem-semi-implicit");
  const ParticipantSettings ps = read_participant_settings(s);
  SolidCase sc = setup_participant_case(s, ps);
  ImmersedSolid solid(sc, ps, s);
  const double dt = 0.01, exx = 0.02, eyy = -0.01;  // 1/s: stretch rates
  const auto& X = solid.coordinates();
  std::vector<double> v(X.size());
  for (std::size_t i = 0; i < solid.points(); ++i) {
    v[2 * i] = 2.0 * exx / dt * X[2 * i];  // u = dt/2 v = exx X: 2 % stretch
    v[2 * i + 1] = 2.0 * eyy / dt * X[2 * i + 1];
  }
  solid.solve_window(v, dt);

  // Standalone static solve: the same displacement prescribed on the whole boundary (the
  // solver's own Dirichlet path), no load; a uniform stretch is a patch-test solution, so the
  // interior nodes follow it and f_int at the solution holds the boundary reactions.
  Mesh mesh = read_mesh(sc.mesh_source);
  Model ref(std::move(mesh));
  ref.add_region("beam", make_saint_venant_kirchhoff(lame_lambda(1.0e6, 0.3), lame_mu(1.0e6, 0.3)),
                 1000.0);
  for (const char* g : {"clamp", "interface", "bottom", "right"})
    ref.constrain(g, {true, true, false}, [&](const std::array<double, 3>& P) {
      return std::array<double, 3>{exx * P[0], eyy * P[1], 0.0};
    });
  ref.finalize();
  StaticLoads loads{Eigen::VectorXd::Zero(static_cast<Eigen::Index>(ref.num_dofs()))};
  StaticOptions opt;
  opt.load_steps = 2;
  const StaticResult res = solve_static(ref, loads, opt);
  Eigen::VectorXd f_ref;
  ref.assemble(res.u, f_ref, nullptr);
  const Eigen::VectorXd& u = res.u;
  ASSERT_EQ(f_ref.size(), solid.internal_force().size());
  const double scale = f_ref.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1.0);  // N/m: a real stress (E 2 % ~ 2e4 Pa over ~1e-3 m^2 per node)
  // Round-off: the static solution's interior nodes sit on the affine field to Newton's
  // tolerance (1e-10 relative residual; measured below), and f_int is the same function.
  const double du = (solid.u() - u).cwiseAbs().maxCoeff() / u.cwiseAbs().maxCoeff();
  const double df = (solid.internal_force() - f_ref).cwiseAbs().maxCoeff() / scale;
  std::cout << "uniform stretch: |u_ifem - u_static| / |u| = " << du
            << ", |f_int,ifem - f_int,static| / |f| = " << df << "\n";
  EXPECT_LT(du, 1e-10);
  EXPECT_LT(df, 1e-9);
  // Closed form (not the same assemble() twice): for the affine u, F = diag(1 + exx, 1 + eyy),
  // SVK's S = lambda tr(E) I + 2 mu E with E = (F^T F - I)/2 (plane strain), P = F S, constant;
  // f_int,a = int grad N_a . P dV = sum over the edges of P N int N_a dA. So on the `right`
  // edge (N = (1, 0)) the x reaction is P11 int N_a dA (the edge weights), summing to P11 t;
  // at nodes off the boundary f_int = 0.
  const double lambda = lame_lambda(1.0e6, 0.3), mu = lame_mu(1.0e6, 0.3);
  const double Exx = exx + 0.5 * exx * exx, Eyy = eyy + 0.5 * eyy * eyy;
  const double P11 = (1.0 + exx) * (lambda * (Exx + Eyy) + 2.0 * mu * Exx);
  const Model::BoundaryNodes right = sc.model->boundary_nodes("right");
  const Eigen::VectorXd& f = solid.internal_force();
  double sum = 0.0;
  for (std::size_t i = 0; i < right.nodes.size(); ++i) {
    const double fx = f(static_cast<Eigen::Index>(right.nodes[i]) * 2);
    EXPECT_NEAR(fx, P11 * right.weights(static_cast<Eigen::Index>(i)), 1e-10 * P11 * 0.1)
        << "right-edge node " << right.nodes[i];
    sum += fx;
  }
  EXPECT_NEAR(sum, P11 * 0.1, 1e-10 * P11 * 0.1);
  std::vector<bool> on_boundary(sc.model->mesh().nodes.size(), false);
  for (const char* g : {"clamp", "interface", "bottom", "right"})
    for (std::size_t n : sc.model->boundary_nodes(g).nodes) on_boundary[n] = true;
  for (std::size_t n = 0; n < on_boundary.size(); ++n) {
    if (on_boundary[n]) continue;
    for (int c = 0; c < 2; ++c) {
      EXPECT_NEAR(f(static_cast<Eigen::Index>(n) * 2 + c), 0.0, 1e-10 * P11 * 0.1)
          << "interior node " << n;
    }
  }
  // The force written is -f_int (semi-implicit: no inertia, no gravity).
  for (std::size_t i = 0; i < solid.points(); ++i)
    EXPECT_DOUBLE_EQ(solid.force()[2 * i],
                     -solid.internal_force()(static_cast<Eigen::Index>(2 * i)));
}

TEST(Ifem, ForceIsFirstOrderInTheWindowSize) {
  // The time levels of F = -(f_int(u_{n+1}) + (rho_s - rho_f) M a): u_{n+1} is trapezoidal
  // (second order), but a = (v_{n+1} - v_n)/dt is the acceleration at t_{n+1/2}, so against the
  // exact F(t_{n+1}) the inertia lags dt/2: first order. Measured on the prescribed motion
  // u = B X (1 - cos w t) (v = B X w sin w t, 0 at t = 0 as the solid's start from rest),
  // halving the window: the f_int error falls ~4x, the inertia error ~2x.
  const Config s = ifem_settings("ifem");
  const ParticipantSettings ps = read_participant_settings(s);
  const double w = 20.0, T = 0.1, exx = 0.01, eyy = -0.005;  // rad/s, s
  auto errors = [&](int windows) {
    SolidCase sc = setup_participant_case(s, ps);
    ImmersedSolid solid(sc, ps, s);
    const Model& model = *sc.model;
    const auto& X = solid.coordinates();
    const double dt = T / windows;
    EXPECT_EQ(solid.points(), model.mesh().nodes.size());  // point i is node i
    auto field = [&](double amplitude) {  // B X amplitude, all DOFs (every node is a point)
      Eigen::VectorXd f(static_cast<Eigen::Index>(model.num_dofs()));
      for (std::size_t i = 0; i < solid.points(); ++i) {
        f(static_cast<Eigen::Index>(2 * i)) = exx * X[2 * i] * amplitude;
        f(static_cast<Eigen::Index>(2 * i + 1)) = eyy * X[2 * i + 1] * amplitude;
      }
      return f;
    };
    for (int n = 1; n <= windows; ++n) {
      const Eigen::VectorXd v = field(w * std::sin(w * n * dt));
      solid.solve_window(std::span<const double>(v.data(), static_cast<std::size_t>(v.size())),
                         dt);
    }
    Eigen::VectorXd f_exact;
    model.assemble(field(1.0 - std::cos(w * T)), f_exact, nullptr);
    const Eigen::VectorXd m_exact = model.mass_action(field(w * w * std::cos(w * T)), 400.0);
    return std::pair{(solid.internal_force() - f_exact).cwiseAbs().maxCoeff(),
                     (solid.excess_inertia() - m_exact).cwiseAbs().maxCoeff()};
  };
  const auto e1 = errors(10), e2 = errors(20), e3 = errors(40);
  const double rf1 = e1.first / e2.first, rf2 = e2.first / e3.first;
  const double ri1 = e1.second / e2.second, ri2 = e2.second / e3.second;
  std::cout << "IFEM force, dt = 0.01/0.005/0.0025: f_int error " << e1.first << " " << e2.first
            << " " << e3.first << " (ratios " << rf1 << ", " << rf2 << "); inertia error "
            << e1.second << " " << e2.second << " " << e3.second << " (ratios " << ri1 << ", "
            << ri2 << ")\n";
  EXPECT_GT(rf2, 3.5);  // second order
  EXPECT_LT(rf2, 4.5);
  EXPECT_GT(ri2, 1.8);  // first order
  EXPECT_LT(ri2, 2.2);
}

TEST(Ifem, CompressibleMaterialIsWarnedAbout) {
  // IFEM drops the fluid's stress (pressure included) inside the solid: right for a nearly
  // incompressible solid. nu = 0.3 gets a warning naming the group (stderr, the solid's log),
  // nu = 0.49 none; neither is an error.
  const Config s = ifem_settings("ifem");
  const auto w = ifem_material_warnings(s);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("group `beam` has Poisson ratio 0.3"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("nearly incompressible"), std::string::npos) << w[0];
  ::testing::internal::CaptureStderr();
  {
    const ParticipantSettings ps = read_participant_settings(s);
    SolidCase sc = setup_participant_case(s, ps);
    ImmersedSolid solid(sc, ps, s);
  }
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("warning: IFEM material"),
            std::string::npos);
  const fs::path dir = fresh_dir("fem-ifem-nu");
  std::ofstream(dir / "solid.toml") << R"(
[participant]
mode = "ifem-semi-implicit"
[mesh]
file = "beam.geo"
[[materials]]
group = "beam"
model = "neo-hookean-unsplit"
density = 1000.0
youngs_modulus = 1.0e6
poisson_ratio = 0.49
)";
  EXPECT_TRUE(ifem_material_warnings(Config::load(dir / "solid.toml", kDir)).empty());
}

TEST(Ifem, SettingsItDoesNotTakeAreRefused) {
  {
    // (Clamps are taken: test_ifem_clamp.cpp.)
    const Config s =
        ifem_settings("ifem", "[[pressure]]\ngroup = \"interface\"\nvalue = 1.0\n");
    const ParticipantSettings ps = read_participant_settings(s);
    SolidCase sc = setup_participant_case(s, ps);
    try {
      ImmersedSolid solid(sc, ps, s);
      FAIL() << "a pressure on an immersed solid was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("no [[pressure]] condition"), std::string::npos)
          << e.what();
    }
  }
  {
    // fluid_density belongs to the original IFEM only.
    const Config bad = Config::parse(
        "[participant]\nmode = \"ifem-semi-implicit\"\nfluid_density = 1.0\n", "inline");
    EXPECT_THROW(read_participant_settings(bad), ConfigError);
  }
  {
    // ...and the original IFEM needs it.
    const Config bad = Config::parse("[participant]\nmode = \"ifem\"\n", "inline");
    try {
      read_participant_settings(bad);
      FAIL() << "mode = \"ifem\" without fluid_density was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("needs participant.fluid_density"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace partita::fem
