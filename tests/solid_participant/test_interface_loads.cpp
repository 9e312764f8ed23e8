// partita-solid's participant modes for a coupler that maps between non-matching interfaces
// (partita/fem/participant.hpp): a free body (no [[dirichlet]]) in Dirichlet-Neumann mode, in
// process and through `fsi run`; participant.load = "follower" | "dead" and participant.reads =
// "traction" | "force"; the interface's segments; [[dirichlet]] clamps on an IFEM solid.
//
// Closed forms: a free body's centre of mass, sum_a m_a u_a / m with the consistent mass's row
// sums m_a, moves as F t^2 / (2 m) under a constant total force F, however it deforms (the
// internal forces are self-equilibrated; generalized-alpha keeps sum M a_{n+1-am} = F).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <fstream>
#include <map>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"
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
constexpr double kDt = 0.01;                  // s
constexpr double kMass = 1000.0 * 1.0 * 0.1;  // kg/m: rho A of the 1 m x 0.1 m beam

// Settings of a Dirichlet-Neumann solid on beam.geo (quad9, SVK, E = 1 MPa): `participant`
// lines go into [participant], `tables` at the end; clamped at X = 0 unless `clamp` is false.
Config dn_settings(const std::string& participant, bool clamp = true,
                   const std::string& tables = "", const std::string& geo = "beam.geo",
                   const fs::path& base = kDir) {
  const fs::path dir = fresh_dir("fem-loads");
  std::ofstream(dir / "solid.toml") << "analysis = \"dynamic\"\n[participant]\n"
                                       "mode = \"dirichlet-neumann\"\n"
                                    << participant << "\n[mesh]\nfile = \"" << geo << R"("
size = 0.05
order = 2
cells = "quad"
[[materials]]
group = "beam"
model = "saint-venant-kirchhoff"
density = 1000.0
youngs_modulus = 1.0e6
poisson_ratio = 0.3
[dynamic]
rho_inf = 0.8
)" << (clamp ? "[[dirichlet]]\ngroup = \"clamp\"\n" : "")
                                    << tables;
  return Config::load(dir / "solid.toml", base);
}

struct Dn {
  explicit Dn(const Config& s)
      : settings(s),
        ps(read_participant_settings(s)),
        sc(setup_participant_case(s, ps)),
        solid(sc, ps, s) {
    solid.start(kDt);
  }
  Config settings;
  ParticipantSettings ps;
  SolidCase sc;
  DirichletNeumannSolid solid;
  // The mass-weighted mean displacement (m).
  Eigen::Vector2d centre_of_mass() const {
    const Eigen::VectorXd ma = 1000.0 * solid.model().nodal_volumes();
    Eigen::Vector2d com = Eigen::Vector2d::Zero();
    for (Eigen::Index a = 0; a < ma.size(); ++a)
      for (int c = 0; c < 2; ++c) com(c) += ma(a) * solid.integrator().u()(2 * a + c) / kMass;
    return com;
  }
};

std::vector<double> uniform(std::size_t points, double tx, double ty) {
  std::vector<double> t(2 * points);
  for (std::size_t i = 0; i < points; ++i) {
    t[2 * i] = tx;
    t[2 * i + 1] = ty;
  }
  return t;
}

TEST(InterfaceLoads, DefaultIsAFollowerTractionAndBadCombinationsAreRefused) {
  const ParticipantSettings ps = read_participant_settings(Config::parse("", "inline"));
  EXPECT_EQ(ps.reads, InterfaceReads::traction);
  EXPECT_EQ(ps.load, InterfaceLoad::follower);
  auto error_of = [](const std::string& text) -> std::string {
    try {
      read_participant_settings(Config::parse(text, "inline"));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  };
  std::string m = error_of("[participant]\nreads = \"force\"\nload = \"dead\"\n");
  EXPECT_NE(m.find("not used with reads = \"force\""), std::string::npos) << m;
  m = error_of("[participant]\nload = \"folower\"\n");
  EXPECT_NE(m.find("follower"), std::string::npos) << m;
  m = error_of("[participant]\nmode = \"ifem-semi-implicit\"\nreads = \"force\"\n");
  EXPECT_NE(m.find("reads"), std::string::npos) << m;
  EXPECT_NE(m.find("velocity"), std::string::npos) << m;
  // A follower load's tangent is unsymmetric: CHOLMOD is refused when the solid is built (the
  // text after an unclamped dn_settings lands in its [dynamic] table).
  try {
    Dn dn(dn_settings("", false, "linear_solver = \"cholmod\"\n"));
    FAIL() << "cholmod with a follower traction was accepted";
  } catch (const ConfigError& e) {
    m = e.what();
    EXPECT_NE(m.find("linear_solver"), std::string::npos) << m;
    EXPECT_NE(m.find("participant.load = \"dead\""), std::string::npos) << m;
  }
  Dn dead(dn_settings("load = \"dead\"", false, "linear_solver = \"cholmod\"\n"));
  EXPECT_EQ(dead.ps.load, InterfaceLoad::dead);
}

TEST(InterfaceLoads, FreeBodyCentreOfMassMovesAsFOverM) {
  // No [[dirichlet]]: before the fix Model::finalize read an empty matrix and crashed. A dead
  // traction (0, -200) Pa on the top edge (1 m): F = -200 N/m on m = 100 kg/m.
  Dn dn(dn_settings("load = \"dead\"", false));
  EXPECT_TRUE(dn.sc.model->rigid_modes_free());
  const auto t = uniform(dn.solid.points(), 30.0, -200.0);
  double worst = 0.0;
  for (int n = 1; n <= 20; ++n) {
    dn.solid.solve_window(t);
    const double time = n * kDt;
    worst = std::max(
        worst,
        (dn.centre_of_mass() - Eigen::Vector2d(30.0, -200.0) / kMass * 0.5 * time * time).norm());
  }
  const double scale = 200.0 / kMass * 0.5 * 0.2 * 0.2;
  std::cout << "DN free body, dead traction: max |u_com - F t^2/(2m)| = " << worst << " m of "
            << scale << " m\n";
  EXPECT_LT(worst, 1e-9 * scale);  // Newton's relative residual tolerance 1e-10, 20 steps
}

TEST(InterfaceLoads, ForcesAreAddedAsReadAndEqualTheirConsistentTraction) {
  // reads = "force": a free body under nodal forces that are not uniform moves its centre of
  // mass with their sum; and the consistent nodal forces of a uniform traction,
  // int N_a dA t (Model::nodal_traction_load), through "force" give the displacement of that
  // traction through "traction" with load = "dead" (the same load vector, to round-off).
  {
    Dn dn(dn_settings("reads = \"force\"", false));
    std::vector<double> f(2 * dn.solid.points());
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < dn.solid.points(); ++i) {
      f[2 * i] = 1.5 * std::sin(static_cast<double>(i));
      f[2 * i + 1] = -4.0 - std::cos(0.3 * static_cast<double>(i));
      sum += Eigen::Vector2d(f[2 * i], f[2 * i + 1]);
    }
    for (int n = 0; n < 10; ++n) dn.solid.solve_window(f);
    const Eigen::Vector2d expect = sum / kMass * 0.5 * 0.1 * 0.1;
    std::cout << "DN free body, nodal forces (sum " << sum.transpose()
              << " N/m): u_com = " << dn.centre_of_mass().transpose()
              << " m, F t^2/(2m) = " << expect.transpose() << " m\n";
    EXPECT_LT((dn.centre_of_mass() - expect).norm(), 1e-9 * expect.norm());
  }
  Dn by_traction(dn_settings("load = \"dead\"")), by_force(dn_settings("reads = \"force\""));
  const auto t = uniform(by_traction.solid.points(), 0.0, -200.0);
  Eigen::VectorXd tn =
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(by_traction.sc.model->num_dofs()));
  const auto& nodes = by_traction.sc.model->boundary_nodes("interface").nodes;
  for (std::size_t n : nodes) tn(static_cast<Eigen::Index>(2 * n + 1)) = -200.0;
  const Eigen::VectorXd consistent = by_traction.sc.model->nodal_traction_load("interface", tn);
  std::vector<double> f;
  for (std::size_t n : nodes)
    for (int c = 0; c < 2; ++c) f.push_back(consistent(static_cast<Eigen::Index>(2 * n) + c));
  double worst = 0.0, scale = 0.0;
  for (int n = 0; n < 20; ++n) {
    by_traction.solid.solve_window(t);
    by_force.solid.solve_window(f);
    const auto a = by_traction.solid.displacement(), b = by_force.solid.displacement();
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, std::abs(a[i] - b[i]));
      scale = std::max(scale, std::abs(a[i]));
    }
  }
  std::cout << "traction (dead) vs its consistent nodal forces: max |du| / max |u| = "
            << worst / scale << "\n";
  EXPECT_GT(scale, 1e-3);
  EXPECT_LT(worst, 1e-12 * scale);  // the same load vector, copied instead of integrated
}

TEST(InterfaceLoads, FollowerTractionActsOnTheCurrentLengthWithAConvergingTangent) {
  // A clamped cantilever under (0, -200) Pa on its top edge, 20 windows. The follower load
  // integrates over the current (bent and stretched) edge: it differs from the dead load by the
  // order of the strain, and Newton converges as fast as with the dead load. (Here the load's
  // tangent is small against the beam's axial stiffness, t / E ~ 2e-4: the count does not tell
  // whether it is used; FollowerTraction.TangentMatchesFiniteDifferences checks it and
  // GeneralizedAlphaFollowerLoad.TangentGivesNewtonsOneStepConvergence its use in Newton.)
  Dn follower(dn_settings("")), dead(dn_settings("load = \"dead\""));
  EXPECT_EQ(follower.ps.load, InterfaceLoad::follower);
  const auto t = uniform(follower.solid.points(), 0.0, -200.0);
  int it_follower = 0, it_dead = 0;
  for (int n = 0; n < 20; ++n) {
    follower.solid.solve_window(t);
    dead.solid.solve_window(t);
    it_follower = std::max(it_follower, follower.solid.newton_iterations());
    it_dead = std::max(it_dead, dead.solid.newton_iterations());
  }
  const auto a = follower.solid.displacement(), b = dead.solid.displacement();
  double diff = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff = std::max(diff, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  std::cout << "follower vs dead traction: max |du| / max |u| = " << diff / scale
            << "; Newton iterations per step at most " << it_follower << " (follower), " << it_dead
            << " (dead)\n";
  EXPECT_GT(scale, 1e-2);
  EXPECT_GT(diff / scale, 1e-5);  // the loads differ...
  EXPECT_LT(diff / scale, 5e-2);  // ...by the order of the strain, not more
  EXPECT_LE(it_follower, it_dead + 1);
  // The restart blob's last input is a nodal traction here, a load vector there: refused.
  try {
    dead.solid.restore_state(follower.solid.save_state(20), 20);
    FAIL() << "a follower-traction blob was restored into a dead-traction solid";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dirichlet-neumann follower"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("reads or load"), std::string::npos) << e.what();
  }
}

// beam.geo with its bottom, right and top edges one group `wet`, as the Turek-Hron flag's
// three wetted sides.
fs::path wet_u_geo() {
  const fs::path dir = fresh_dir("fem-wet");
  std::string geo = testing::slurp(kDir / "beam.geo");
  geo += "Physical Curve(\"wet\") = {1, 2, 3};\n";
  std::ofstream(dir / "beam_wet.geo") << geo;
  return dir;
}

TEST(InterfaceLoads, SegmentsChainAlongTheInterface) {
  const fs::path dir = wet_u_geo();
  for (const char* order : {"1", "2"}) {
    const std::string mesh =
        std::string("\n[mesh]\nfile = \"beam_wet.geo\"\nsize = 0.05\norder = ") + order +
        "\ncells = \"quad\"\n";
    // dn_settings writes [mesh] itself: build this one by hand.
    const fs::path f = dir / (std::string("solid") + order + ".toml");
    std::ofstream(f) << "analysis = \"dynamic\"\n[participant]\ninterface = \"wet\"\n"
                     << mesh << R"([[materials]]
group = "beam"
model = "saint-venant-kirchhoff"
density = 1000.0
youngs_modulus = 1.0e6
poisson_ratio = 0.3
[[dirichlet]]
group = "clamp"
[dynamic]
rho_inf = 0.8
)";
    Dn dn(Config::load(f, dir));
    const std::vector<std::uint32_t> seg = dn.solid.segments();
    const std::size_t np = dn.solid.points();
    // 20 + 2 + 20 facets on an open curve: one point more than segments.
    const std::size_t facets = 42, per = order[0] == '2' ? 2 : 1;
    ASSERT_EQ(seg.size(), 2 * facets * per);
    EXPECT_EQ(np, facets * per + 1);
    std::vector<int> degree(np, 0);
    std::map<std::uint32_t, std::uint32_t> next;  // start -> end
    double length = 0.0;
    const auto& x = dn.solid.coordinates();
    for (std::size_t k = 0; k < seg.size(); k += 2) {
      ASSERT_LT(seg[k], np);
      ASSERT_LT(seg[k + 1], np);
      ++degree[seg[k]];
      ++degree[seg[k + 1]];
      EXPECT_TRUE(next.emplace(seg[k], seg[k + 1]).second) << "two segments start at " << seg[k];
      const double dx = x[2 * seg[k + 1]] - x[2 * seg[k]],
                   dy = x[2 * seg[k + 1] + 1] - x[2 * seg[k] + 1];
      length += std::hypot(dx, dy);
      // Counterclockwise about the body: the outward normal (dy, -dx) points away from the
      // beam's centre (0.5, 0.05).
      const double mx = 0.5 * (x[2 * seg[k]] + x[2 * seg[k + 1]]) - 0.5,
                   my = 0.5 * (x[2 * seg[k] + 1] + x[2 * seg[k + 1] + 1]) - 0.05;
      EXPECT_GT(dy * mx - dx * my, 0.0) << "segment " << k / 2 << " runs clockwise";
    }
    // Every declared point is on a segment; the two ends of the open U once, the others twice.
    int ends = 0;
    for (std::size_t i = 0; i < np; ++i) {
      EXPECT_GE(degree[i], 1) << "point " << i << " is on no segment";
      EXPECT_LE(degree[i], 2) << "point " << i;
      ends += degree[i] == 1;
    }
    EXPECT_EQ(ends, 2);
    // Consistently oriented, they chain: from the start with no predecessor, following `next`
    // visits every segment once and ends at the other end.
    std::vector<bool> has_pred(np, false);
    for (const auto& [a, b] : next) has_pred[b] = true;
    std::uint32_t p = 0;
    while (p < np && (has_pred[p] || !next.count(p))) ++p;
    ASSERT_LT(p, np);
    std::size_t walked = 0;
    while (next.count(p)) {
      p = next.at(p);
      ++walked;
    }
    EXPECT_EQ(walked, seg.size() / 2);
    EXPECT_NEAR(length, 2.1, 1e-12);  // bottom + right + top, m
  }
}

TEST(InterfaceLoads, FreeBodyThroughFsiMatchesInProcess) {
  // case_dn.toml without its [[dirichlet]] (a copy with absolute paths to its fluid and mesh):
  // the solid process runs to completion (it crashed in Model::finalize before) and its
  // interface history is the in-process free body's.
  std::string text = testing::slurp(kDir / "case_dn.toml");
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto k = text.find(from);
    ASSERT_NE(k, std::string::npos) << from;
    text.replace(k, from.size(), to);
  };
  replace("[[participants.solid.settings.dirichlet]]\ngroup = \"clamp\"\n", "");
  replace("\"./traction_fluid.py\"", "\"" + (kDir / "traction_fluid.py").string() + "\"");
  replace("file = \"beam.geo\"", "file = \"" + (kDir / "beam.geo").string() + "\"");
  const fs::path dir = fresh_dir("fem-dn-free-case");
  std::ofstream(dir / "case.toml") << text;
  const auto r = fsi("run", dir / "case.toml", {}, "fem-dn-free");
  ASSERT_EQ(r.code, 0) << r.output;
  const Eigen::MatrixXd u = interface_field(r.dir, "displacement");
  ASSERT_EQ(u.rows(), 20);
  Dn dn(dn_settings("load = \"dead\"", false));  // case_dn.toml's solid, pinned dead, free
  const auto t = uniform(dn.solid.points(), 0.0, -200.0);  // traction_fluid.py's (case_dn.toml)
  double worst = 0.0, scale = 0.0;
  for (Eigen::Index n = 0; n < u.rows(); ++n) {
    dn.solid.solve_window(t);
    const auto d = dn.solid.displacement();
    ASSERT_EQ(static_cast<std::size_t>(u.cols()), d.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
      worst = std::max(worst, std::abs(u(n, static_cast<Eigen::Index>(i)) - d[i]));
      scale = std::max(scale, std::abs(d[i]));
    }
  }
  std::cout << "free body through fsi vs in process: max |du| / max |u| = " << worst / scale
            << "\n";
  EXPECT_GT(scale, 1e-3);
  EXPECT_LT(worst, 1e-12 * scale);  // the same steps (as ConstantTractionMatchesStandalone...)
}

TEST(InterfaceLoads, FollowerTractionAndNodalForcesThroughFsiMatchInProcess) {
  // The default load (follower) and reads = "force" through real processes: the coupled solid
  // reads the field of its setting and takes the steps of the in-process one (round-off).
  const std::string exchange_tail =
      "{field=\"displacement\",from=\"solid\",to=\"fluid\",components=2},"
      "{field=\"velocity\",from=\"solid\",to=\"fluid\",components=2}]";
  struct Variant {
    std::string tag, participant;
    std::vector<std::string> sets;
    std::vector<double> value;  // what the fluid sends every point
  };
  const std::vector<Variant> variants = {
      {"follower",
       "",
       {"participants.solid.settings.participant.load=\"follower\""},
       {0.0, -200.0}},
      {"force",
       "reads = \"force\"",
       {"participants.solid.settings.participant={mode=\"dirichlet-neumann\","
        "interface=\"interface\",reads=\"force\"}",
        "participants.fluid.settings.field=\"force\"",
        "participants.fluid.settings.traction=[0.5,-4.0]",
        "coupling.exchange=[{field=\"force\",from=\"fluid\",to=\"solid\",components=2}," +
            exchange_tail},
       {0.5, -4.0}}};
  for (const Variant& v : variants) {
    const auto r = fsi("run", kDir / "case_dn.toml", v.sets, "fem-dn-" + v.tag);
    ASSERT_EQ(r.code, 0) << v.tag << "\n" << r.output;
    const Eigen::MatrixXd u = interface_field(r.dir, "displacement");
    ASSERT_EQ(u.rows(), 20) << v.tag;
    Dn dn(dn_settings(v.participant));
    const auto t = uniform(dn.solid.points(), v.value[0], v.value[1]);
    double worst = 0.0, scale = 0.0;
    for (Eigen::Index n = 0; n < u.rows(); ++n) {
      dn.solid.solve_window(t);
      const auto d = dn.solid.displacement();
      ASSERT_EQ(static_cast<std::size_t>(u.cols()), d.size());
      for (std::size_t i = 0; i < d.size(); ++i) {
        worst = std::max(worst, std::abs(u(n, static_cast<Eigen::Index>(i)) - d[i]));
        scale = std::max(scale, std::abs(d[i]));
      }
    }
    std::cout << v.tag << " through fsi vs in process: max |du| / max |u| = " << worst / scale
              << " (max |u| = " << scale << " m)\n";
    EXPECT_GT(scale, 1e-3) << v.tag;
    EXPECT_LT(worst, 1e-12 * scale) << v.tag;  // the same steps
  }
}

}  // namespace
}  // namespace partita::fem
