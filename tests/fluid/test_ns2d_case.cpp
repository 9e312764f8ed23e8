// Case-file errors of partita-fluid2d name the file, the key, the value and the fix.
#include <gtest/gtest.h>

#include "partita/common/error.hpp"
#include "partita/ns2d/case.hpp"
#include "channel_case.hpp"

using namespace partita::ns2d;

namespace {

using partita::test::Channel;
using partita::test::channel_case;

std::string case_text(const std::string& east) {
  return channel_case(Channel{.cells = "[50, 10]", .east = east}) + "[time]\nend = 1.0\n";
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
  EXPECT_GT(g.max_hy(), 0.0145);  // 0.1 m beside the y block: the growth ends near 0.0148 m
  EXPECT_LT(spec.nx, 250);  // fewer than the uniform 250 cells of spacing 0.01
  EXPECT_DOUBLE_EQ(body_spacing(spec), 0.01);
  override_spacing(spec, "0.005");
  EXPECT_DOUBLE_EQ(body_spacing(spec), 0.005);
  EXPECT_GT(make_grid(spec).nx(), g.nx());
  override_cells(spec, "100x20");  // a uniform grid replaces the stretched one
  EXPECT_FALSE(spec.stretch_x.has_value());
  EXPECT_THROW(override_spacing(spec, "0.01"), partita::ConfigError);
}

TEST(Ns2dCase, MaxSpacingMayDifferBetweenTheDirections) {
  // [x, y]: the wake's long cells downstream, the walls' fine ones across.
  auto spec = read_case(partita::Config::parse(
      stretched_text("spacing = 0.01\nblock_x = [0.1, 0.7]\nblock_y = [0.1, 0.3]\n"
                     "growth = 1.05\nmax_spacing = [0.04, 0.012]"),
      "case.toml"));
  const auto g = make_grid(spec);
  EXPECT_NEAR(g.max_hx(), 0.04, 1e-9);
  // Beside the y block (0.1 m each side) a single cap of 0.04 lets y grow to 0.0148 m
  // (StretchedGridKeysBuildAUniformBlock); the y cap holds it at 0.012.
  EXPECT_LE(g.max_hy(), 0.012 * (1 + 1e-12));
  EXPECT_GT(g.max_hy(), 0.011);
  EXPECT_NEAR(g.min_hy(), 0.01, 1e-12);
  const std::string msg = error_of(stretched_text(
      "spacing = 0.01\nblock_x = [0.1, 0.7]\nblock_y = [0.1, 0.3]\nmax_spacing = [0.04, 0.005]"));
  EXPECT_NE(msg.find("`grid.max_spacing`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("at least `spacing`"), std::string::npos) << msg;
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

namespace {
std::string body_case(const std::string& body) {
  return channel_case(Channel{.size = "[1.0, 0.4]", .cells = "[100, 40]",
                              .inflow_extra = "ramp_time = 0.0\n"}) +
         "[time]\nend = 1.0\n[[body]]\nforcing_iterations = 0\n" + body;
}

// Points of a regular n-gon inscribed in the circle (0.3, 0.2), r = 0.05, as `vertices`.
std::string ngon(int n, bool clockwise) {
  std::string v = "shape = \"polygon\"\nvertices = [";
  for (int k = 0; k < n; ++k) {
    const double a = (clockwise ? -1.0 : 1.0) * 2.0 * 3.14159265358979323846 * k / n;
    v += std::to_string(0.3 + 0.05 * std::cos(a)) + ", " + std::to_string(0.2 + 0.05 * std::sin(a));
    v += k + 1 < n ? ", " : "]\n";
  }
  return v;
}

double drag_after(const std::string& text, int steps) {
  auto spec = read_case(partita::Config::parse(text, "case.toml"));
  auto s = make_solver(spec);
  for (int k = 0; k < steps; ++k) s->step(0.005);
  EXPECT_LT(s->bodies().at(0)->slip(), 1e-3);  // m/s after the projection, peak inflow 0.3
  return s->bodies().at(0)->body_force(spec.density)[0];
}
}  // namespace

TEST(Ns2dCase, PolygonBodyIsOrientedAndClosedAsGiven) {
  const auto spec = read_case(partita::Config::parse(
      body_case("shape = \"polygon\"\nvertices = [0.2, 0.1, 0.2, 0.3, 0.4, 0.3, 0.4, 0.1, 0.2, "
                "0.1]\n"),
      "case.toml"));
  ASSERT_EQ(spec.bodies.size(), 1u);
  const auto& v = spec.bodies[0].vertices;
  ASSERT_EQ(v.size(), 4u);  // the closing repeat dropped
  double a = 0.0;           // signed area: counter-clockwise after reading a clockwise input
  for (std::size_t k = 0; k < 4; ++k) a += v[k][0] * v[(k + 1) % 4][1] - v[(k + 1) % 4][0] * v[k][1];
  EXPECT_NEAR(0.5 * a, 0.04, 1e-12);
}

TEST(Ns2dCase, BadPolygonsNameTheKeyAndTheProblem) {
  std::string msg = error_of(
      body_case("shape = \"polygon\"\nvertices = [0.2, 0.1, 0.4, 0.3, 0.4, 0.1, 0.2, 0.3]\n"));
  EXPECT_NE(msg.find("vertices"), std::string::npos) << msg;
  EXPECT_NE(msg.find("simple polygon"), std::string::npos) << msg;
  EXPECT_NE(msg.find("edges 1 and 3"), std::string::npos) << msg;
  msg = error_of(body_case("shape = \"polygon\"\nvertices = [0.2, 0.1, 0.4, 0.3, 0.4]\n"));
  EXPECT_NE(msg.find("x, y pairs"), std::string::npos) << msg;
  msg = error_of(body_case("shape = \"polygon\"\nvertices = [0.2, 0.1, 0.4, 0.3]\n"));
  EXPECT_NE(msg.find("at least 3"), std::string::npos) << msg;
  msg = error_of(body_case("shape = \"polygon\"\nradius = 0.1\nvertices = [0, 0, 1, 0, 1, 1]\n"));
  EXPECT_NE(msg.find("radius"), std::string::npos) << msg;
}

TEST(Ns2dCase, PolygonOfManySidesDragsLikeTheCircle) {
  // A 96-gon inscribed in the circle (area 0.07 % smaller) against the analytic circle, 200
  // steps of flow past it at h = r/5: the point sets differ (outline resampling), so the
  // forces agree to the diffuse interface's sensitivity, about a percent; either orientation
  // (reversed, the resampled points differ too: measured 0.27 % apart).
  const double circle =
      drag_after(body_case("shape = \"circle\"\ncenter = [0.3, 0.2]\nradius = 0.05\n"), 200);
  const double ccw = drag_after(body_case(ngon(96, false)), 200);
  const double cw = drag_after(body_case(ngon(96, true)), 200);
  std::printf("drag: circle %.5f, 96-gon %.5f (ccw), %.5f (cw) N/m\n", circle, ccw, cw);
  EXPECT_GT(circle, 0.0);
  EXPECT_NEAR(ccw, circle, 0.01 * circle);
  EXPECT_NEAR(cw, circle, 0.01 * circle);
}

namespace {
// body_case() without its delta-function key, for `forcing = "sharp"` bodies.
std::string sharp_case(const std::string& body) {
  std::string s = body_case(body);
  s.erase(s.find("forcing_iterations = 0\n"), 23);
  return s;
}

double sharp_drag_after(const std::string& text, int steps) {
  auto spec = read_case(partita::Config::parse(text, "case.toml"));
  auto s = make_solver(spec);
  EXPECT_TRUE(s->bodies().empty());
  for (int k = 0; k < steps; ++k) s->step(0.005);
  EXPECT_LT(s->sharp_bodies().at(0)->slip(), 1e-3);  // m/s at the end of the step
  return s->sharp_bodies().at(0)->body_force(spec.density)[0];
}
}  // namespace

TEST(Ns2dCase, SharpBodiesFromTheCaseFile) {
  // The analytic circle (outline to h/4) and the inscribed 96-gon (0.07 % less area) are
  // classified against nearly the same curve, so the same faces are forced and the forces agree
  // far closer than the delta-function points do (1 % above): 0.2 % allowed.
  const double circle = sharp_drag_after(
      sharp_case("shape = \"circle\"\ncenter = [0.3, 0.2]\nradius = 0.05\nforcing = \"sharp\"\n"),
      200);
  const double gon = sharp_drag_after(sharp_case(ngon(96, false) + "forcing = \"sharp\"\n"), 200);
  std::printf("sharp drag: circle %.5f, 96-gon %.5f N/m\n", circle, gon);
  EXPECT_GT(circle, 0.0);
  EXPECT_NEAR(gon, circle, 0.002 * circle);
}

TEST(Ns2dCase, SharpBodyKeysThatDoNotApplyAreErrors) {
  const std::string circle = "shape = \"circle\"\ncenter = [0.3, 0.2]\nradius = 0.05\n";
  std::string msg = error_of(body_case(circle + "forcing = \"sharp\"\n"));
  EXPECT_NE(msg.find("forcing_iterations"), std::string::npos) << msg;
  EXPECT_NE(msg.find("diffuse"), std::string::npos) << msg;
  msg = error_of(sharp_case(circle + "forcing = \"sharp\"\nkernel = \"roma3\"\n"));
  EXPECT_NE(msg.find("kernel"), std::string::npos) << msg;
  msg = error_of(sharp_case(circle + "forcing = \"sharpe\"\n"));
  EXPECT_NE(msg.find("forcing"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sharp"), std::string::npos) << msg;
  msg = error_of(sharp_case(circle + "forcing = \"sharp\"\ncoupling = \"velocity\"\n"));
  EXPECT_NE(msg.find("coupling"), std::string::npos) << msg;
  // `continuity` belongs to sharp bodies and takes "cut" or "faces".
  msg = error_of(body_case(circle + "continuity = \"cut\"\n"));
  EXPECT_NE(msg.find("continuity"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sharp"), std::string::npos) << msg;
  msg = error_of(sharp_case(circle + "forcing = \"sharp\"\ncontinuity = \"cells\"\n"));
  EXPECT_NE(msg.find("continuity"), std::string::npos) << msg;
  EXPECT_NE(msg.find("faces"), std::string::npos) << msg;
  // `interpolation` too, with "linear" or "quadratic".
  msg = error_of(body_case(circle + "interpolation = \"quadratic\"\n"));
  EXPECT_NE(msg.find("interpolation"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sharp"), std::string::npos) << msg;
  msg = error_of(sharp_case(circle + "forcing = \"sharp\"\ninterpolation = \"cubic\"\n"));
  EXPECT_NE(msg.find("interpolation"), std::string::npos) << msg;
  EXPECT_NE(msg.find("quadratic"), std::string::npos) << msg;
}

TEST(Ns2dCase, SharpContinuityKeyReachesTheBody) {
  const std::string circle = "shape = \"circle\"\ncenter = [0.3, 0.2]\nradius = 0.05\n";
  for (const char* how : {"", "continuity = \"cut\"\n", "continuity = \"faces\"\n"}) {
    auto spec = read_case(partita::Config::parse(
        sharp_case(circle + "forcing = \"sharp\"\n" + how), "case.toml"));
    auto s = make_solver(spec);
    const auto& b = *s->sharp_bodies().at(0);
    const bool cut = std::string(how).find("faces") == std::string::npos;
    EXPECT_EQ(b.cut_continuity(), cut) << how;
    // A circle off the grid lines crosses some faces' sides; "faces" corrects none.
    EXPECT_EQ(b.cut_faces() > 0, cut) << how;
  }
}

TEST(Ns2dCase, SharpInterpolationKeyReachesTheBody) {
  // Absent: the quadratic reconstruction (the default, sharp.hpp).
  const std::string circle = "shape = \"circle\"\ncenter = [0.3, 0.2]\nradius = 0.05\n";
  for (const char* how :
       {"", "interpolation = \"quadratic\"\n", "interpolation = \"linear\"\n"}) {
    auto spec = read_case(partita::Config::parse(
        sharp_case(circle + "forcing = \"sharp\"\n" + how), "case.toml"));
    auto s = make_solver(spec);
    const auto& b = *s->sharp_bodies().at(0);
    EXPECT_EQ(b.quadratic(), std::string(how).find("linear") == std::string::npos) << how;
  }
}

TEST(Ns2dCase, PerturbationIsAnImpulseInItsDiskAndWindowOnly) {
  // Doubly periodic box: the total momentum changes only by the applied impulse, a |disk|_h
  // (t_end - t_start), |disk|_h the volume of the y-faces inside the disk.
  const std::string text = R"(
[fluid]
density = 1.0
kinematic_viscosity = 1.0e-3
[grid]
origin = [0.0, 0.0]
size = [1.0, 1.0]
cells = [32, 32]
[boundary]
west = "periodic"
east = "periodic"
south = "periodic"
north = "periodic"
[time]
end = 1.0
dt = 0.01
[perturbation]
acceleration = [0.0, 2.0]
center = [0.5, 0.5]
radius = 0.2
start = 0.05
duration = 0.1
)";
  auto spec = read_case(partita::Config::parse(text, "case.toml"));
  ASSERT_TRUE(spec.perturbation.has_value());
  auto s = make_solver(spec);
  const auto& m = s->layout();
  double disk = 0.0;
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) {
      if (std::hypot(m.grid().xc(i) - 0.5, m.grid().yf(j) - 0.5) < 0.2) {
        disk += s->operators().vol_v[m.v_index(i, j)];
      }
    }
  }
  auto momentum = [&] { return s->operators().vol_v.dot(s->v()); };
  for (int k = 0; k < 4; ++k) s->step(0.01);  // t^{n+1/2} = 0.005 ... 0.035: before the window
  EXPECT_EQ(momentum(), 0.0);
  for (int k = 0; k < 16; ++k) s->step(0.01);  // through the window, t = 0.05 to 0.15 (10 steps)
  EXPECT_NEAR(momentum(), 2.0 * disk * 0.1, 1e-12);
  EXPECT_NEAR(s->operators().vol_u.dot(s->u()), 0.0, 1e-12);
  // Bad input names the key.
  std::string bad = text;
  bad.replace(bad.find("radius = 0.2"), 12, "radius = -1.0");
  EXPECT_NE(error_of(bad).find("perturbation.radius"), std::string::npos) << error_of(bad);
}

// A delta-function flag clamped on a sharp cylinder, the Turek-Hron FSI scene: the flag's
// points at its root lie on and inside the cylinder, within the kernel's reach of faces the
// cylinder holds. Both bodies forced from the bare predictor left the flag's spread force on the
// held faces (the projection keeps them), and the flow blew up within 20 steps (the FSI1 case
// at D/20: drag -409 N/m at t = 0.045 s, then CFL 12). The cylinder now forces last, from the
// predictor with the flag's forcing in it, so its faces keep their targets: inside it the
// velocity is held at 0 to round-off, and the flow stays bounded by its inflow.
TEST(Ns2dCase, ADeltaFunctionFlagClampedOnASharpCylinderStaysStable) {
  std::string text = sharp_case(
      "shape = \"circle\"\ncenter = [0.3, 0.2]\nradius = 0.05\nforcing = \"sharp\"\n");
  text += "[[body]]\nshape = \"polygon\"\n"
          "vertices = [0.34899, 0.19, 0.7, 0.19, 0.7, 0.21, 0.34899, 0.21]\n";
  auto spec = read_case(partita::Config::parse(text, "case.toml"));
  auto s = make_solver(spec);
  ASSERT_EQ(s->bodies().size(), 1u);
  ASSERT_EQ(s->sharp_bodies().size(), 1u);
  for (int k = 0; k < 200; ++k) s->step(0.005);
  const auto& g = s->layout().grid();
  const auto& m = s->layout();
  double inside = 0.0, peak = 0.0;
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      const double u = s->u()[m.u_index(i, j)];
      peak = std::max(peak, std::abs(u));
      const double dx = g.xf(i) - 0.3, dy = g.yc(j) - 0.2;
      if (dx * dx + dy * dy < 0.045 * 0.045) inside = std::max(inside, std::abs(u));
    }
  }
  std::printf("flag on sharp cylinder: max |u| inside the cylinder %.3e m/s, in the flow %.4f m/s\n",
              inside, peak);
  // Held faces: the Crank-Nicolson solve couples them to their neighbours, so the cylinder alone
  // leaves 1.5e-7 m/s inside it (measured); with the flag 5.2e-7. Bound: 1e-5 of the inflow.
  EXPECT_LT(inside, 3e-6);
  EXPECT_LT(peak, 3.0 * 0.3);  // the inflow's peak is 0.3 m/s; a blow-up passes it in 20 steps
  EXPECT_TRUE(std::isfinite(s->sharp_bodies().at(0)->body_force(spec.density)[0]));
}

TEST(Ns2dCase, ConvectionSchemeKeyAndItsCourantBounds) {
  const std::string base = case_text("outflow");
  const auto ab2 = read_case(partita::Config::parse(base, "case.toml"));
  EXPECT_EQ(ab2.convection, ConvectionScheme::ab2);
  EXPECT_DOUBLE_EQ(ab2.max_cfl, 0.8);
  const auto semi = read_case(
      partita::Config::parse(base + "convection = \"semi-implicit\"\ncfl = 2.5\n", "case.toml"));
  EXPECT_EQ(semi.convection, ConvectionScheme::semi_implicit);
  EXPECT_DOUBLE_EQ(semi.cfl, 2.5);
  EXPECT_DOUBLE_EQ(semi.max_cfl, 4.0);
  // AB2's limit is 1: a Courant number above it is refused, naming the key.
  std::string msg = error_of(base + "cfl = 2.5\nmax_cfl = 3.0\n");
  EXPECT_NE(msg.find("`time.max_cfl`"), std::string::npos) << msg;
  msg = error_of(base + "convection = \"implicit\"\n");
  EXPECT_NE(msg.find("`time.convection`"), std::string::npos) << msg;
  EXPECT_NE(msg.find("semi-implicit"), std::string::npos) << msg;
}
