// Sharp-interface bodies (sharp.hpp): classification of the faces, the order of accuracy of the
// wall velocity, the force from the momentum balance, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"

using namespace partita::ns2d;

namespace {

using Outline = std::vector<std::array<double, 2>>;

Outline rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// Plane Poiseuille flow between two immersed slabs, periodic along x and driven by a uniform
// body force f: walls at y1 = 1/4 + theta h and y2 = 3/4 - theta h, so every grid sees them at
// the same fraction of a cell (the first x-face row sits a = (1/2 - theta) h off each wall) and
// the error shrinks with h alone. The slabs reach through the domain's walls and across the
// period (channel walls). Exact steady solution, H = y2 - y1:
//     u = 4 U s (1 - s), s = (y - y1)/H,  v = 0,  f = 8 nu U / H^2,
// and the fluid's force on the slabs is the driving force f H L (rho = 1): the wall shear.
struct PoiseuilleResult {
  double max_error;  // max |u - u_exact| over the x-faces between the slabs, m/s
  double discrete_force;  // f times the volume of the x-faces between the slabs, N/m
  double force_x;    // N/m on both slabs, rho = 1
  double force_y;
  double exact_force;
  double slip;
};

constexpr double kU = 1.0, kNu = 0.05, kTheta = 0.3;

PoiseuilleResult immersed_poiseuille(int n) {
  const double h = 1.0 / n;
  const double y1 = 0.25 + kTheta * h, y2 = 0.75 - kTheta * h, hh = y2 - y1;
  auto exact = [=](double y) {
    const double s = (y - y1) / hh;
    return (s > 0.0 && s < 1.0) ? 4.0 * kU * s * (1.0 - s) : 0.0;
  };
  const double f = 8.0 * kNu * kU / (hh * hh);
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::wall,
             BoundaryKind::wall};
  Solver s(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), bc), kNu);
  s.set_initial([&](double, double y) { return exact(y); }, [](double, double) { return 0.0; });
  // The driving force acts on the fluid only (the slabs' inside would push the slabs too).
  s.set_body_force([=](double, double y, double) { return (y > y1 && y < y2) ? f : 0.0; },
                   [](double, double, double) { return 0.0; });
  auto& lo = s.add_sharp_body(rectangle(-0.1, -0.1, 1.1, y1));
  auto& hi = s.add_sharp_body(rectangle(-0.1, y2, 1.1, 1.1));
  const double dt = s.stable_dt(0.5, kU);  // the explicit viscous limit of the sharp forcing
  const int steps = static_cast<int>(std::ceil(6.0 / dt));  // 6 s: e^-9 of the slowest mode
  for (int k = 0; k < steps; ++k) s.step(dt);
  const auto& m = s.layout();
  double err = 0.0, driven = 0.0;
  for (int j = 0; j < m.nuy(); ++j) {
    const double y = m.grid().yc(j);
    if (y < y1 || y > y2) continue;
    for (int i = 0; i < m.nux(); ++i) {
      driven += f * s.operators().vol_u[m.u_index(i, j)];
      err = std::max(err, std::abs(s.u()[m.u_index(i, j)] - exact(y)));
    }
  }
  const auto fl = lo.body_force(1.0), fh = hi.body_force(1.0);
  return {err, driven, fl[0] + fh[0], fl[1] + fh[1], f * hh * 1.0, std::max(lo.slip(), hi.slip())};
}

}  // namespace

TEST(Ns2dSharp, ClassifiesTheFacesOfACircle) {
  // Circle of radius 0.2 in the unit periodic box, h = 1/50: the solid faces of each kind fill
  // the disk (pi r^2 / h^2 = 314.16 faces each, to about one perimeter of faces, 2 pi r / h = 63),
  // and the interface faces are one layer around it (of the order of 2 x 63 per kind).
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic,
             BoundaryKind::periodic};
  const int n = 50;
  const double h = 1.0 / n;
  Solver s(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), bc), 1e-2);
  const double r = 0.2;
  auto& b = s.add_sharp_body(circle_outline(0.53, 0.47, r, 0.25 * h));
  const double area_faces = std::numbers::pi * r * r / (h * h);
  const double perimeter_faces = 2.0 * std::numbers::pi * r / h;
  EXPECT_NEAR(static_cast<double>(b.solid_faces()), 2.0 * area_faces, 2.0 * perimeter_faces);
  EXPECT_GT(b.interface_faces(), static_cast<std::size_t>(perimeter_faces));
  EXPECT_LT(b.interface_faces(), static_cast<std::size_t>(4.0 * perimeter_faces));
  // Every interface face lies outside within one spacing of the circle, with 0 <= w <= 1/2
  // (interpolation, never extrapolation), and its outer face further out.
  for (const auto* rows : {&b.interface_u(), &b.interface_v()}) {
    for (const auto& row : *rows) {
      EXPECT_GE(row.w, 0.0);
      EXPECT_LE(row.w, 0.5 + 1e-12);
    }
  }
  EXPECT_TRUE(b.inside(0.53, 0.47));
  EXPECT_FALSE(b.inside(0.53 + r + 0.01, 0.47));
  // The cells inside have all their faces forced: decoupled from the projection.
  EXPECT_GT(s.decoupled_cells(), static_cast<std::size_t>(area_faces - 2.0 * perimeter_faces));
  EXPECT_LT(s.decoupled_cells(), static_cast<std::size_t>(area_faces + perimeter_faces));
}

TEST(Ns2dSharp, ImmersedPoiseuilleIsSecondOrderAndTheForceIsTheDrivingForce) {
  // Second order: the linear reconstruction u_F = w u_E misses a parabola by |u''| a (a + h)/2
  // at the first row, so the error ratio between grids tends to 4 (a/h fixed). A delta-function
  // wall is first order here (docs/fluid_ns2d.md).
  double prev = 0.0;
  for (int n : {16, 32, 64}) {
    const auto r = immersed_poiseuille(n);
    const double ferr = std::abs(r.force_x - r.exact_force) / r.exact_force;
    std::printf("n = %d: max |u - u_exact| = %.3e m/s, force %.6f N/m (exact %.6f, rel err "
                "%.2e), lift %.2e, slip %.2e\n",
                n, r.max_error, r.force_x, r.exact_force, ferr, r.force_y, r.slip);
    // Momentum balance: at steady state the forcing holds exactly the driving force the grid
    // applies (f on the x-faces between the walls, to the residual of the steady state); that
    // samples the fluid area H with an O(h) error, |n/2 h - H| = 0.6 h here.
    EXPECT_LT(std::abs(r.force_x - r.discrete_force), 1e-6 * r.discrete_force);
    EXPECT_LT(ferr, 1.3 * (1.0 / n) / 0.5);
    EXPECT_LT(std::abs(r.force_y), 1e-9 * r.exact_force);  // the slabs are mirror images
    if (prev > 0.0) {
      const double order = std::log2(prev / r.max_error);
      std::printf("  observed order %.2f\n", order);
      EXPECT_GT(order, 1.8);
    }
    prev = r.max_error;
  }
}

TEST(Ns2dSharp, RefusesBodiesTheGridCannotResolve) {
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic,
             BoundaryKind::periodic};
  Solver s(MacLayout(Grid::uniform(20, 20, 0.0, 0.0, 1.0, 1.0), bc), 1e-2);
  // A slot 0.03 m wide (h = 0.05 m) in a C-shaped body: the face in the slot has body on
  // both sides, so no fluid face to interpolate from.
  try {
    s.add_sharp_body({{0.2, 0.2}, {0.8, 0.2}, {0.8, 0.49}, {0.3, 0.49}, {0.3, 0.52}, {0.8, 0.52},
                      {0.8, 0.8}, {0.2, 0.8}});
    FAIL() << "a slot narrower than two cells was accepted";
  } catch (const partita::Error& e) {
    EXPECT_NE(std::string(e.what()).find("narrower than about two cells"), std::string::npos)
        << e.what();
  }
  // Two bodies closer than two cells: the same test across bodies.
  try {
    Solver s2(MacLayout(Grid::uniform(20, 20, 0.0, 0.0, 1.0, 1.0), bc), 1e-2);
    s2.add_sharp_body(rectangle(0.3, 0.2, 0.7, 0.49));
    s2.add_sharp_body(rectangle(0.3, 0.52, 0.7, 0.8));
    FAIL() << "two bodies 0.03 m apart were accepted on a 0.05 m grid";
  } catch (const partita::Error& e) {
    EXPECT_NE(std::string(e.what()).find("two cells"), std::string::npos) << e.what();
  }
  // Too small to touch any face.
  try {
    s.add_sharp_body(rectangle(0.411, 0.411, 0.412, 0.412));
    FAIL() << "a body between the faces was accepted";
  } catch (const partita::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no face"), std::string::npos) << e.what();
  }
}
