// Hertz contact of an elastic cylinder on a rigid plane (plane strain) against the closed form
// (K. L. Johnson, Contact Mechanics, Cambridge 1985, sec. 4.2(b), eqs. 4.43-4.45 with a rigid
// plane): for a load P per unit length on a cylinder of radius R,
//   a = sqrt(4 P R / (pi E*)),   p(x) = p0 sqrt(1 - x^2 / a^2),   p0 = 2 P / (pi a),
//   E* = E / (1 - nu^2).
// The model is a quarter of the disc (symmetry x = 0, u_x = 0 there), linear elastic (the
// closed form's infinitesimal theory), pressed down by a prescribed displacement of the
// horizontal diameter; P is what the contact carries (twice the quarter's force). The contact
// width is measured from the pressure's second moment, a^2 = 4 int p x^2 dx / int p dx (exact for
// the elliptic profile), and from the last pressed Gauss point; the peak is the largest point
// pressure. Positions are the reference ones, X, as in the infinitesimal theory: measured at the
// current x = X + u, a comes out 0.24 a/R smaller (the surface moves toward the load by
// (1 - 2 nu)(1 + nu) P / (2 pi E)-like amounts, 1 % of a here), -1.8 % at a = 0.076 R. Refinement:
// the element size hc within 1.5 a of the contact point, growing to R/8.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <sstream>

#include "fem_test_util.hpp"
#include "partita/fem/contact.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/model.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {
namespace {

struct HertzResult {
  double P = 0;         // N/m, the full cylinder's load
  double a_moment = 0;  // m
  double a_edge = 0;    // m, midway between the last pressed and the first free point
  double p_max = 0;     // Pa
  double a_hertz = 0, p0_hertz = 0;
  double max_penetration = 0;
  int updates = 0, dofs = 0, newton = 0;
};

constexpr double kPi = 3.14159265358979323846;

HertzResult hertz_cylinder(double hc, double delta, ContactMethod method, int order = 2) {
  const double R = 1.0, E = 1.0e3, nu = 0.3;
  std::ostringstream geo;
  geo << "R = " << R << "; hc = " << hc << ";\n"
      << "Point(1) = {0, R, 0, R / 8}; Point(2) = {0, 0, 0, hc}; Point(3) = {R, R, 0, R / 8};\n"
         "Circle(1) = {2, 1, 3}; Line(2) = {3, 1}; Line(3) = {1, 2};\n"
         "Curve Loop(1) = {1, 2, 3}; Plane Surface(1) = {1};\n"
         "Field[1] = Distance; Field[1].PointsList = {2};\n"
         "Field[2] = Threshold; Field[2].InField = 1; Field[2].SizeMin = hc;\n"
         "Field[2].SizeMax = R / 8; Field[2].DistMin = 0.12 * R; Field[2].DistMax = 0.6 * R;\n"
         "Background Field = 2;\n"
         "Mesh.MeshSizeExtendFromBoundary = 0; Mesh.MeshSizeFromPoints = 0;\n"
         "Physical Surface(\"disc\") = {1}; Physical Curve(\"arc\") = {1};\n"
         "Physical Curve(\"top\") = {2}; Physical Curve(\"axis\") = {3};\n";
  const auto dir = test::scratch_dir("hertz_" + std::to_string(hc));
  MeshSource src;
  src.file = test::write_file(dir, "disc.geo", geo.str());
  src.order = order;
  Model model(read_mesh(src));
  model.add_region(
      "disc",
      std::shared_ptr<const Material>(make_linear_elastic(lame_lambda(E, nu), lame_mu(E, nu))),
      1.0);
  model.constrain("axis", {true, false, false}, {0, 0, 0});
  model.constrain("top", {false, true, false}, {0, -delta, 0});
  ContactOptions o;
  o.name = "cylinder on plane";
  o.penalty = 10.0 * E / hc;  // the case files' default scale (contact_setup.hpp)
  o.method = method;
  o.tolerance = 1e-4 * hc;  // the case files' default tolerance
  auto c = make_rigid_contact(model, "arc", make_rigid_plane({0, 0, 0}, {0, 1, 0}), o);
  model.add_contact(c);
  model.finalize();
  StaticOptions opt;
  opt.load_steps = 2;
  opt.max_cutbacks = 8;
  StaticLoads loads{Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()))};
  const StaticResult r = solve_static(model, loads, opt);
  HertzResult out;
  out.dofs = static_cast<int>(model.num_free());
  for (const auto& s : r.steps) {
    out.updates += s.multiplier_updates;
    out.newton += static_cast<int>(s.residuals.size()) - 1;
  }
  double F = 0, M2 = 0, last_on = 0, first_off = 1e300;
  for (const ContactPoint& cp : c->points(r.u)) {
    const double f = cp.pressure * cp.weight;
    F += f * cp.normal(1);
    M2 += f * cp.X(0) * cp.X(0);
    out.p_max = std::max(out.p_max, cp.pressure);
    if (cp.pressure > 0)
      last_on = std::max(last_on, cp.X(0));
    else
      first_off = std::min(first_off, cp.X(0));
  }
  out.max_penetration = c->summary(r.u).max_penetration;
  out.P = 2.0 * F;
  out.a_moment = 2.0 * std::sqrt(M2 / F);
  out.a_edge = 0.5 * (last_on + first_off);
  const double Es = E / (1 - nu * nu);
  out.a_hertz = std::sqrt(4.0 * out.P * R / (kPi * Es));
  out.p0_hertz = 2.0 * out.P / (kPi * out.a_hertz);
  return out;
}

void print(const char* label, double hc, const HertzResult& r) {
  std::cout << label << " hc = " << hc << " m (" << r.dofs << " DOFs, " << r.newton
            << " Newton iterations, " << r.updates << " updates): P = " << r.P
            << " N/m, a (moment) = " << r.a_moment << " m (" << 100 * (r.a_moment / r.a_hertz - 1)
            << " %), a (edge) = " << r.a_edge << " m (" << 100 * (r.a_edge / r.a_hertz - 1)
            << " %), Hertz a = " << r.a_hertz << " m; p_max = " << r.p_max << " Pa ("
            << 100 * (r.p_max / r.p0_hertz - 1) << " %), Hertz p0 = " << r.p0_hertz
            << " Pa; penetration " << r.max_penetration << " m\n";
}

// delta = 0.01 R gives a = 0.085 R (a << R, as the closed form assumes).
constexpr double kDelta = 0.01;

TEST(Hertz, CylinderOnRigidPlaneMatchesTheClosedForm) {
  // hc = a / 17; bound 2 % for a and p0 (the task's; measured in BENCHMARKS.md, "Hertz
  // contact", with the convergence over three meshes).
  const double hc = 0.005;
  const HertzResult r = hertz_cylinder(hc, kDelta, ContactMethod::augmented_lagrange);
  print("Hertz (augmented Lagrange)", hc, r);
  EXPECT_NEAR(r.a_moment / r.a_hertz, 1.0, 0.02);
  EXPECT_NEAR(r.p_max / r.p0_hertz, 1.0, 0.02);
  EXPECT_LT(r.max_penetration, 1e-4 * hc * 1.0000001);
}

// The convergence of a over three meshes and penalty against augmented Lagrange (BENCHMARKS.md,
// "Hertz contact"): build/bin/test_fem_contact --gtest_also_run_disabled_tests
// --gtest_filter='Hertz.DISABLED_*'
TEST(Hertz, DISABLED_ConvergenceOverThreeMeshes) {
  for (double hc : {0.01, 0.005, 0.0025}) {
    print("Hertz penalty", hc, hertz_cylinder(hc, kDelta, ContactMethod::penalty));
    print("Hertz augmented Lagrange", hc,
          hertz_cylinder(hc, kDelta, ContactMethod::augmented_lagrange));
  }
}

// Three indentations (a / R = 0.17, 0.076, 0.034), hc = delta / 2 (BENCHMARKS.md, "Hertz
// contact"): the closed form's a << R.
TEST(Hertz, DISABLED_DifferenceAgainstContactWidth) {
  for (double delta : {0.04, 0.01, 0.0025}) {
    const double hc = 0.5 * delta;  // a grows like sqrt(delta) roughly: hc / a from 1/8 to 1/30
    print(("Hertz augmented Lagrange, delta " + std::to_string(delta)).c_str(), hc,
          hertz_cylinder(hc, delta, ContactMethod::augmented_lagrange));
  }
}

// 3D: an elastic sphere (radius R) on a rigid plane, a = (3 P R / (4 E*))^(1/3) (Johnson eq.
// 4.22 with a rigid plane), p0 = 3 P / (2 pi a^2). An eighth of the sphere (the lower
// hemisphere's quarter, symmetry planes x = 0 and z = 0), tet10, pressed by a prescribed
// displacement of its equator plane.
// a from the second moment of the pressure over the contact disc, a^2 = 5 int p r^2 dA /
// (2 int p dA) (exact for p0 sqrt(1 - r^2/a^2)), reference positions as in 2D.
// build/bin/test_fem_contact --gtest_also_run_disabled_tests
// --gtest_filter='Hertz.DISABLED_Sphere*'
struct SphereResult {
  double a = 0, a_hertz = 0, p_max = 0, p0 = 0;
};

SphereResult hertz_sphere(double hc) {
  const double R = 1.0, E = 1.0e3, nu = 0.3, delta = 0.01;
  std::ostringstream geo;
  geo << "SetFactory(\"OpenCASCADE\");\nR = " << R << "; hc = " << hc << ";\n"
      << "Sphere(1) = {0, R, 0, R};\n"
      << "Box(2) = {0, 0, 0, R, R, R};\n"  // x, z >= 0, below the centre: an eighth
      << "v() = BooleanIntersection{ Volume{1}; Delete; }{ Volume{2}; Delete; };\n"
      << "eps = 1e-6;\n"  // the lowest vertex, where the sphere meets both planes
      << "pb() = Point In BoundingBox{-eps, -eps, -eps, eps, eps, eps};\n"
      << "Field[1] = Distance; Field[1].PointsList = {pb()};\n"
      << "Field[2] = Threshold; Field[2].InField = 1; Field[2].SizeMin = hc;\n"
      << "Field[2].SizeMax = R / 5; Field[2].DistMin = 0.15 * R; Field[2].DistMax = 0.6 * R;\n"
      << "Background Field = 2;\n"
      << "Mesh.MeshSizeExtendFromBoundary = 0; Mesh.MeshSizeFromPoints = 0;\n"
      << "Mesh.MeshSizeFromCurvature = 0;\n"
      << "Physical Volume(\"ball\") = v();\n"
      << "top() = Surface In BoundingBox{-eps, R - eps, -eps, R + eps, R + eps, R + eps};\n"
      << "x0() = Surface In BoundingBox{-eps, -eps, -eps, eps, R + eps, R + eps};\n"
      << "z0() = Surface In BoundingBox{-eps, -eps, -eps, R + eps, R + eps, eps};\n"
      << "Physical Surface(\"top\") = top(); Physical Surface(\"x0\") = x0();\n"
      << "Physical Surface(\"z0\") = z0();\n"
      // The contact surface is the spherical one (the symmetry planes' lower edges reach the
      // plane too, but they are no surface of the body).
      << "skin() = Abs(Boundary{ Volume{v()}; });\n"
      << "skin() -= {top(), x0(), z0()};\n"
      << "Physical Surface(\"skin\") = skin();\n";
  const auto dir = test::scratch_dir("hertz_sphere_" + std::to_string(hc));
  MeshSource src;
  src.file = test::write_file(dir, "ball.geo", geo.str());
  src.order = 2;
  Model model(read_mesh(src));
  model.add_region(
      "ball",
      std::shared_ptr<const Material>(make_linear_elastic(lame_lambda(E, nu), lame_mu(E, nu))),
      1.0);
  model.constrain("x0", {true, false, false}, {0, 0, 0});
  model.constrain("z0", {false, false, true}, {0, 0, 0});
  model.constrain("top", {false, true, false}, {0, -delta, 0});
  ContactOptions o;
  o.name = "sphere on plane";
  // A stiffer penalty than the default (100 E / h, tolerance 1e-3 h): the penalty solution
  // meets the tolerance with no Uzawa update (each would be a Newton solve with 3D
  // factorizations); measured: 0 updates on every mesh.
  o.penalty = 100.0 * E / hc;
  o.method = ContactMethod::augmented_lagrange;
  o.tolerance = 1e-3 * hc;
  auto c = make_rigid_contact(model, "skin", make_rigid_plane({0, 0, 0}, {0, 1, 0}), o);
  model.add_contact(c);
  model.finalize();
  std::cout << "Hertz sphere hc = " << hc << ": " << model.num_free() << " free DOFs\n"
            << std::flush;
  StaticOptions opt;
  opt.load_steps = 2;
  opt.max_cutbacks = 8;
  StaticLoads loads{Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()))};
  const StaticResult r =
      solve_static(model, loads, opt, [](const StepReport& s, const Eigen::VectorXd&) {
        std::cout << "  load factor " << s.load_factor << ": " << s.residuals.size() - 1
                  << " Newton iterations, " << s.multiplier_updates << " updates, " << s.cutbacks
                  << " cutbacks\n"
                  << std::flush;
      });
  double F = 0, M2 = 0, p_max = 0;
  for (const ContactPoint& cp : c->points(r.u)) {
    const double f = cp.pressure * cp.weight;
    F += f * cp.normal(1);
    M2 += f * (cp.X(0) * cp.X(0) + cp.X(2) * cp.X(2));
    p_max = std::max(p_max, cp.pressure);
  }
  const double P = 4.0 * F, Es = E / (1 - nu * nu);
  const double a = std::sqrt(2.5 * M2 / F), a_hertz = std::cbrt(3.0 * P * R / (4.0 * Es));
  const double p0 = 3.0 * P / (2.0 * kPi * a_hertz * a_hertz);
  int newton = 0, updates = 0;
  for (const auto& st : r.steps) {
    newton += static_cast<int>(st.residuals.size()) - 1;
    updates += st.multiplier_updates;
  }
  std::cout << "Hertz sphere hc = " << hc << " m (" << model.num_free() << " DOFs, " << newton
            << " Newton iterations, " << updates << " updates): P = " << P << " N, a = " << a
            << " m (" << 100 * (a / a_hertz - 1) << " %), Hertz a = " << a_hertz
            << " m; p_max = " << p_max << " Pa (" << 100 * (p_max / p0 - 1)
            << " %), Hertz p0 = " << p0 << " Pa\n";
  return {a, a_hertz, p_max, p0};
}

// hc = a / 3.4 (tet10): 6331 DOFs, about 6 s. Bound 2 % (the task's), measured in
// BENCHMARKS.md, "Hertz contact" (-0.12 % and -0.61 % on this mesh).
TEST(Hertz, SphereOnRigidPlaneMatchesTheClosedForm) {
  const SphereResult r = hertz_sphere(0.03);
  EXPECT_NEAR(r.a / r.a_hertz, 1.0, 0.02);
  EXPECT_NEAR(r.p_max / r.p0, 1.0, 0.02);
}

TEST(Hertz, DISABLED_SphereOnRigidPlane) {
  for (double hc : {0.03, 0.02, 0.015}) hertz_sphere(hc);
}

}  // namespace
}  // namespace partita::fem
