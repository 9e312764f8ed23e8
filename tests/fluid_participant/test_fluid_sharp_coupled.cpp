// A sharp coupled body of partita-fluid2d's participant (`forcing = "sharp"`,
// `coupling = "velocity"`; participant.hpp, docs/fluid_ns2d.md "A sharp coupled body"), in
// process with CoupledFluid:
//  - its declared points: the outline resampled at h/2 with the polygon's vertices kept,
//    closed segments;
//  - given zero motion, its force equals the fixed sharp body's for the same steps;
//  - a window solved, restored and solved again repeats bit for bit (and a restart blob);
//  - the keys that do not apply to a sharp body are refused, naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/ns2d/case.hpp"
#include "partita/ns2d/participant.hpp"
#include "partita/ns2d/stress.hpp"

namespace partita::ns2d {
namespace {

constexpr double kPi = std::numbers::pi;

// A channel 1 m x 0.41 m with Turek-Hron's parabolic inflow (Re 20 on D = 0.1 m), h = `h` m,
// its bodies the [[body]] tables in `bodies`.
std::string channel_text(double h, const std::string& bodies) {
  const int nx = static_cast<int>(std::lround(1.0 / h)), ny = static_cast<int>(std::lround(0.41 / h));
  std::ostringstream os;
  os << "[fluid]\ndensity = 1000.0\nkinematic_viscosity = 1.0e-3\n"
     << "[grid]\norigin = [0.0, 0.0]\nsize = [1.0, 0.41]\ncells = [" << nx << ", " << ny << "]\n"
     << "[boundary]\nwest = \"inflow\"\neast = \"outflow\"\nsouth = \"wall\"\nnorth = \"wall\"\n"
     << "[inflow]\nprofile = \"parabolic\"\nmean_velocity = 0.2\nramp_time = 0.1\n"
     << "[time]\ncfl = 0.5\nmax_cfl = 0.8\nvelocity_scale = 0.45\n"
     << bodies;
  return os.str();
}

// A block 0.3 m x 0.06 m (6 cells thick at h = 0.01), its corners off the grid lines.
const std::string kBlock =
    "[[body]]\nshape = \"polygon\"\nvertices = [0.303, 0.173, 0.503, 0.173, 0.503, 0.233, 0.303, 0.233]\n"
    "forcing = \"sharp\"\n";

TEST(FluidSharpCoupled, ResampledOutlineKeepsTheVerticesAndSplitsEdgesEqually) {
  // An edge of 1 m at 0.3 m: 4 pieces of 0.25 m; one of exactly 0.5 m at 0.25: 2 pieces.
  const auto r = resample_outline({{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.5}}, 0.3);
  ASSERT_EQ(r.size(), 4u + 2u + 4u);  // the hypotenuse, sqrt(1.25) = 1.118 m: 4 pieces
  EXPECT_EQ(r[0], (std::array<double, 2>{0.0, 0.0}));
  EXPECT_DOUBLE_EQ(r[1][0], 0.25);
  EXPECT_EQ(r[4], (std::array<double, 2>{1.0, 0.0}));
  EXPECT_EQ(r[6], (std::array<double, 2>{1.0, 0.5}));
  const auto r2 = resample_outline({{0.0, 0.0}, {0.5, 0.0}, {0.0, 0.5}}, 0.25);
  EXPECT_EQ(r2.size(), 2u + 3u + 2u);  // 0.5, 0.707 (3 pieces), 0.5
  EXPECT_THROW(resample_outline({{0.0, 0.0}, {1.0, 0.0}}, 0.1), Error);

  // The participant's points at h = 0.01: the block's edges of 0.2 m and 0.06 m at 0.005 m,
  // 40 and 12 pieces, 104 points; vertices at 0, 40, 52, 92.
  const CaseSpec spec =
      read_case(Config::parse(channel_text(0.01, kBlock + "coupling = \"velocity\"\n"), "block.toml"), true);
  ParticipantSettings ps;
  ps.substeps = 2;
  CoupledFluid f(spec, ps);
  ASSERT_EQ(f.points(), 104u);
  const auto& xy = f.reference_coordinates();
  const std::vector<std::array<double, 2>> corners = {
      {0.303, 0.173}, {0.503, 0.173}, {0.503, 0.233}, {0.303, 0.233}};
  const std::size_t at[4] = {0, 40, 52, 92};
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(xy[2 * at[c]], corners[c][0]) << "corner " << c;
    EXPECT_EQ(xy[2 * at[c] + 1], corners[c][1]) << "corner " << c;
  }
  double longest = 0.0, total = 0.0;
  const auto seg = f.interface_segments();
  ASSERT_EQ(seg.size(), 2 * f.points());
  for (std::size_t k = 0; k < f.points(); ++k) {
    EXPECT_EQ(seg[2 * k], k);
    EXPECT_EQ(seg[2 * k + 1], (k + 1) % f.points());  // closed
    const std::size_t a = seg[2 * k], b = seg[2 * k + 1];
    const double len = std::hypot(xy[2 * b] - xy[2 * a], xy[2 * b + 1] - xy[2 * a + 1]);
    longest = std::max(longest, len);
    total += len;
  }
  EXPECT_LT(longest, 0.005 * (1.0 + 1e-9));  // h/2 (1e-9: the corners' decimal round-off)
  EXPECT_NEAR(total, 2 * (0.2 + 0.06), 1e-12);
  // The weights are the arc lengths (half the chords beside each point): their sum the perimeter.
  double wsum = 0.0;
  for (double w : f.weights()) wsum += w;
  EXPECT_NEAR(wsum, 0.52, 1e-12);

  // A circle at h = 0.01: vertices about h/2 apart on r = 0.05, all of them on the circle.
  const CaseSpec cs = read_case(
      Config::parse(channel_text(0.01, "[[body]]\nshape = \"circle\"\ncenter = [0.2, 0.2]\n"
                                       "radius = 0.05\nforcing = \"sharp\"\ncoupling = \"velocity\"\n"),
                    "circle.toml"),
      true);
  CoupledFluid c(cs, ps);
  const int expect = static_cast<int>(std::ceil(2 * kPi * 0.05 / 0.005));
  EXPECT_NEAR(static_cast<double>(c.points()), expect, 1.0);
  for (std::size_t k = 0; k < c.points(); ++k) {
    const auto& p = c.reference_coordinates();
    EXPECT_NEAR(std::hypot(p[2 * k] - 0.2, p[2 * k + 1] - 0.2), 0.05, 1e-15);
  }
}

// The coupled block at rest against the same block with `coupling = "none"` stepped by the
// standalone Solver: the fixed body's outline has the 4 corners only, the coupled one 104
// points on the same edges, at zero vertex velocity.
TEST(FluidSharpCoupled, AtRestItsForceIsTheFixedSharpBodysForce) {
  const CaseSpec spec =
      read_case(Config::parse(channel_text(0.01, kBlock + "coupling = \"velocity\"\n"), "block.toml"), true);
  ParticipantSettings ps;
  ps.substeps = 3;
  CoupledFluid f(spec, ps);
  CaseSpec alone = spec;
  alone.participant = false;
  alone.bodies[0].coupling = BodyCoupling::none;
  auto s = make_solver(alone);
  ASSERT_EQ(s->sharp_bodies().size(), 1u);
  ASSERT_EQ(s->sharp_bodies()[0]->outline().size(), 4u);
  // The same block at the coupled body's 104 points, at rest: its stress traction.
  auto s2 = make_solver(alone);
  {
    std::vector<std::array<double, 2>> o;
    for (std::size_t k = 0; k < f.points(); ++k)
      o.push_back({f.reference_coordinates()[2 * k], f.reference_coordinates()[2 * k + 1]});
    s2->move_sharp_body(0, o, {});
  }
  const double W = 0.02, rho = spec.density;
  const std::vector<double> zero(2 * f.points(), 0.0);
  double worst = 0.0, worst_t = 0.0, scale = 0.0;
  for (int w = 0; w < 6; ++w) {
    f.solve_window(W, zero, {}, {});
    std::array<double, 2> m{0, 0}, t{0, 0};
    for (int j = 0; j < ps.substeps; ++j) {
      s->step(W / ps.substeps);
      s2->step(W / ps.substeps);
      const auto a = s->sharp_bodies()[0]->body_force(rho);
      const auto b = s2->sharp_traction(0, rho).total;
      for (int k = 0; k < 2; ++k) {
        m[k] += a[k] / ps.substeps;
        t[k] += b[k] / ps.substeps;
      }
    }
    const auto got = f.body_forces()[0];
    const auto traction = f.total_force();  // the sum of the per-vertex sharp_traction forces
    for (int k = 0; k < 2; ++k) {
      worst = std::max(worst, std::abs(got[k] - m[k]));
      worst_t = std::max(worst_t, std::abs(traction[k] - t[k]));
      scale = std::max(scale, std::abs(m[k]));
    }
  }
  std::cout << "sharp coupled at rest vs fixed: momentum balance " << worst << ", traction "
            << worst_t << " N/m of " << scale << " N/m\n";
  ASSERT_GT(scale, 1e-2);  // the flow has started: real forces
  // Round-off: the extra collinear vertices move the crossings B by bisection round-off only
  // (measured 1.4e-14 of 83 N/m, 2e-16 relative; bound 1e-10 relative). The traction from the
  // same 104 vertices: the same operations, summed in another order (measured 1.5e-13 N/m,
  // 2e-15 relative; bound 1e-12 relative).
  EXPECT_LT(worst, 1e-10 * scale);
  EXPECT_LT(worst_t, 1e-12 * scale);
}

// A flag-like block bending: d_y = A s^2 sin(omega t), s = (x - 0.303)/0.2, so the outline
// crosses grid faces and the forced set changes from substep to substep.
struct Bend {
  double a;  // m
  std::vector<double> d, u;
};
Bend bend(const CoupledFluid& f, int window, double W, double a) {
  const double omega = 2 * kPi / 0.2, t = (window + 1) * W;
  Bend b{a, {}, {}};
  const auto& xy = f.reference_coordinates();
  for (std::size_t k = 0; k < f.points(); ++k) {
    const double s = (xy[2 * k] - 0.303) / 0.2;
    b.d.insert(b.d.end(), {0.0, a * s * s * std::sin(omega * t)});
    b.u.insert(b.u.end(), {0.0, a * s * s * omega * std::cos(omega * t)});
  }
  return b;
}

int differing(const std::vector<double>& a, const std::vector<double>& b) {
  int n = a.size() == b.size() ? 0 : 1 << 20;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) n += a[i] != b[i];
  return n;
}
int differing(const Vec& a, const Vec& b) {
  return differing(std::vector<double>(a.begin(), a.end()), std::vector<double>(b.begin(), b.end()));
}

TEST(FluidSharpCoupled, ARestoredWindowRepeatsBitForBit) {
  // The block behind a fixed sharp cylinder, so the restore also meets a second sharp body.
  const CaseSpec spec = read_case(
      Config::parse(channel_text(0.01, "[[body]]\nshape = \"circle\"\ncenter = [0.15, 0.2]\n"
                                       "radius = 0.05\nforcing = \"sharp\"\n" +
                                           kBlock + "coupling = \"velocity\"\n"),
                    "bend.toml"),
      true);
  ParticipantSettings ps;
  ps.substeps = 3;
  CoupledFluid a(spec, ps), b(spec, ps);
  const double W = 0.01, A = 0.02;  // tip amplitude 2 h
  auto window = [&](CoupledFluid& f, int w, double amp) {
    const Bend m = bend(f, w, W, amp);
    f.solve_window(W, m.u, m.d, {});
  };
  for (int w = 0; w < 4; ++w) {
    window(a, w, A);
    window(b, w, A);
  }
  const long moves_before = b.solver().sharp_move_stats().moves;
  b.save_checkpoint();
  window(b, 4, 3 * A);  // a rejected iteration with other values
  b.restore_checkpoint();
  window(b, 4, A);
  window(a, 4, A);
  EXPECT_GT(b.solver().sharp_move_stats().refactorizations, 0);  // the forced set changed
  EXPECT_EQ(b.solver().sharp_move_stats().moves - moves_before, 2 * 3 + 1);  // + the move back
  EXPECT_EQ(differing(a.force(), b.force()), 0) << "force";
  EXPECT_EQ(differing(a.traction(), b.traction()), 0) << "traction";
  EXPECT_EQ(differing(a.solver().u(), b.solver().u()), 0) << "u";
  EXPECT_EQ(differing(a.solver().p(), b.solver().p()), 0) << "p";
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(a.body_forces()[k], b.body_forces()[k]) << "body " << k;
  // The next window: the history (AB2 terms, held momentum, window-start values) too.
  window(a, 5, A);
  window(b, 5, A);
  EXPECT_EQ(differing(a.traction(), b.traction()), 0) << "traction, next window";
  EXPECT_EQ(differing(a.solver().v(), b.solver().v()), 0) << "v, next window";
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(a.body_forces()[k], b.body_forces()[k]) << "body " << k;
  EXPECT_GT(std::abs(a.body_forces()[1][1]), 1e-3);  // a real force on the moving block
  // Both parts of Solver::State this needs were measured failing without them: the held
  // momentum (without it the repeated window's first step took the inertia from the rejected
  // pass's end: body 1 differed) and the fresh faces (the move back marks faces fresh that the
  // first pass's step did not restart: force, traction, u, p all differed).

  // A restart blob into a fresh fluid continues identically.
  const auto blob = a.save_state(6);
  CoupledFluid c(spec, ps);
  c.restore_state(blob, 6);
  window(a, 6, A);
  window(c, 6, A);
  EXPECT_EQ(differing(a.traction(), c.traction()), 0) << "traction after restore_state";
  EXPECT_EQ(differing(a.solver().u(), c.solver().u()), 0) << "u after restore_state";
  for (std::size_t k = 0; k < 2; ++k) EXPECT_EQ(a.body_forces()[k], c.body_forces()[k]) << "body " << k;
}

TEST(FluidSharpCoupled, KeysThatDoNotApplyToASharpBodyAreRefused) {
  auto expect_error = [](const std::string& extra, const std::string& key, const std::string& what) {
    try {
      read_case(Config::parse(channel_text(0.01, kBlock + extra), "keys.toml"), true);
      ADD_FAILURE() << "accepted: " << extra;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("coupling = \"force\"\n", "coupling", "does not apply to a sharp body");
  expect_error("coupling = \"velocity\"\ntraction = \"stress\"\n", "traction",
               "its traction is always the stress at its outline");
  expect_error("coupling = \"velocity\"\ntraction_probe = 2.0\n", "traction_probe",
               "does not apply to a sharp body");
  expect_error("coupling = \"velocity\"\nkernel = \"roma3\"\n", "kernel",
               "applies to `forcing = \"diffuse\"`");
  expect_error("coupling = \"velocity\"\npoint_spacing = 1.0\n", "point_spacing",
               "applies to `forcing = \"diffuse\"`");
  expect_error("coupling = \"velocity\"\nsolid_density = 2000.0\n", "solid_density",
               "does not apply to a sharp body");
  // Accepted in a coupled run.
  EXPECT_NO_THROW(
      read_case(Config::parse(channel_text(0.01, kBlock + "coupling = \"velocity\"\n"), "k.toml"), true));
}

}  // namespace
}  // namespace partita::ns2d
