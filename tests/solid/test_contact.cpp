// Frictionless contact (solid/fem/include/partita/fem/contact.hpp): the consistent tangent
// against central differences of the contact force, the block-on-plane patch (uniform pressure
// equal to the load, penetration p / eps), the penalty's 1/eps scaling and augmented Lagrange
// below its tolerance, two blocks pressed together through surface-to-surface contact, the
// load-step cutback, a dynamic rebound, and the [[contact]] case errors.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <iostream>
#include <random>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/contact.hpp"
#include "partita/fem/dynamic_solver.hpp"
#include "partita/fem/gmsh_reader.hpp"
#include "partita/fem/model.hpp"
#include "partita/fem/static_solver.hpp"

namespace partita::fem {
namespace {

// A W x H block [0, W] x [y0, y0 + H]: region `body`, edges `bottom`, `top`, `left`.
std::string block_geo(double W, double H, double y0, double h, const std::string& suffix = "",
                      int first = 1) {
  auto n = [&](int k) { return std::to_string(first + k); };
  std::ostringstream s;
  s << "Point(" << n(0) << ") = {0, " << y0 << ", 0, " << h << "};\n"
    << "Point(" << n(1) << ") = {" << W << ", " << y0 << ", 0, " << h << "};\n"
    << "Point(" << n(2) << ") = {" << W << ", " << y0 + H << ", 0, " << h << "};\n"
    << "Point(" << n(3) << ") = {0, " << y0 + H << ", 0, " << h << "};\n"
    << "Line(" << n(0) << ") = {" << n(0) << ", " << n(1) << "};\n"
    << "Line(" << n(1) << ") = {" << n(1) << ", " << n(2) << "};\n"
    << "Line(" << n(2) << ") = {" << n(2) << ", " << n(3) << "};\n"
    << "Line(" << n(3) << ") = {" << n(3) << ", " << n(0) << "};\n"
    << "Curve Loop(" << n(0) << ") = {" << n(0) << ", " << n(1) << ", " << n(2) << ", " << n(3)
    << "};\n"
    << "Plane Surface(" << n(0) << ") = {" << n(0) << "};\n"
    << "Physical Surface(\"body" << suffix << "\") = {" << n(0) << "};\n"
    << "Physical Curve(\"bottom" << suffix << "\") = {" << n(0) << "};\n"
    << "Physical Curve(\"top" << suffix << "\") = {" << n(2) << "};\n"
    << "Physical Curve(\"left" << suffix << "\") = {" << n(3) << "};\n";
  return s.str();
}

Mesh mesh_from(const std::string& name, const std::string& geo, int order, CellShape cells,
               double size = 0.0) {
  const auto dir = test::scratch_dir("contact_" + name);
  MeshSource src;
  src.file = test::write_file(dir, name + ".geo", geo);
  src.order = order;
  src.cells = cells;
  src.size = size;
  return read_mesh(src);
}

// Central differences of contact->add's force against its tangent over the free DOFs; returns
// max |K - K_fd| / max |K|.
double tangent_error(const Model& model, const Contact& contact, const Eigen::VectorXd& u,
                     int* active = nullptr) {
  SparseMatrix K;
  model.reset_to_pattern(K);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(u.size());
  contact.add(u, f, &K);
  if (active) *active = contact.summary(u).active_points;
  const Eigen::MatrixXd Kd(K);
  const double h = 1e-7;
  double err = 0.0;
  const auto& free = model.free_index();
  for (std::size_t j = 0; j < free.size(); ++j) {
    if (free[j] < 0) continue;
    Eigen::VectorXd up = u, um = u, fp = Eigen::VectorXd::Zero(u.size()), fm = fp;
    up(static_cast<Eigen::Index>(j)) += h;
    um(static_cast<Eigen::Index>(j)) -= h;
    contact.add(up, fp, nullptr);
    contact.add(um, fm, nullptr);
    const Eigen::VectorXd col = model.restrict_free((fp - fm) / (2.0 * h));
    err = std::max(err, (col - Kd.col(free[j])).cwiseAbs().maxCoeff());
  }
  return err / Kd.cwiseAbs().maxCoeff();
}

std::shared_ptr<const Material> elastic(double E, double nu) {
  return std::shared_ptr<const Material>(make_linear_elastic(lame_lambda(E, nu), lame_mu(E, nu)));
}

ContactOptions penalty(double eps, const std::string& name = "test contact") {
  ContactOptions o;
  o.penalty = eps;
  o.name = name;
  return o;
}

// A smooth, non-uniform displacement that pushes the bottom of a unit block below y = 0 on one
// side only (so some points press, some are apart) and rotates it a little.
Eigen::VectorXd pressing_field(const Model& model, double depth) {
  const int d = model.dim();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n) {
    const auto& X = model.mesh().nodes[n];
    const auto i = static_cast<Eigen::Index>(d * n);
    u(i) = 0.03 * X[1] + 0.01 * X[0] * X[0];
    u(i + 1) = -depth * (1.0 - 0.8 * X[0]) + 0.02 * X[0] * X[1];
    if (d == 3) u(i + 2) = 0.01 * X[0] - 0.02 * X[1] * X[2];
  }
  return u;
}

TEST(Contact, RigidTangentsMatchFiniteDifferences) {
  // Bound 1e-6: the central difference's truncation is O(h^2 |d3 f|) ~ 1e-14 relative with
  // h = 1e-7, its round-off eps |f| / h ~ 1e-9 relative; a missing term (the curvature term
  // -p H of the cylinder) is O(p / (eps R)) ~ 1e-2 here.
  const auto mat = elastic(1e3, 0.3);
  for (int order : {1, 2}) {
    Model model(mesh_from("fd_block" + std::to_string(order), block_geo(1, 1, 0, 0.4), order,
                          CellShape::quad));
    model.add_region("body", mat, 1.0);
    auto plane = make_rigid_contact(model, "bottom", make_rigid_plane({0, 0.01, 0}, {0.1, 1, 0}),
                                    penalty(1e4, "p"));
    // Outside a circle below the block (a roller), inside a large circle around it (a tube).
    auto roller = make_rigid_contact(model, "bottom",
                                     make_rigid_cylinder({0.5, -0.6, 0}, {0, 0, 1}, 0.62, true),
                                     penalty(1e4, "r"));
    auto tube = make_rigid_contact(model, "bottom",
                                   make_rigid_cylinder({0.5, 1.0, 0}, {0, 0, 1}, 1.1, false),
                                   penalty(1e4, "t"));
    model.add_contact(plane);
    model.add_contact(roller);
    model.add_contact(tube);
    model.finalize(Model::RigidModes::allowed);
    const Eigen::VectorXd u = pressing_field(model, 0.05);
    for (const auto* c : {plane.get(), roller.get(), tube.get()}) {
      int active = 0;
      const double err = tangent_error(model, *c, u, &active);
      EXPECT_LT(err, 1e-6) << c->options().name << " order " << order;
      EXPECT_GT(active, 0) << c->options().name;
      EXPECT_LT(active, c->summary(u).points) << c->options().name;  // some points apart
      std::cout << c->options().name << " order " << order << ": tangent error " << err << ", "
                << active << " of " << c->summary(u).points << " points active\n";
    }
  }
  // 3D: tet10 cube on a tilted plane and on a roller along x.
  const char* cube = R"(
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Physical Volume("body") = {1};
Physical Surface("bottom") = {3};
)";
  Model model(mesh_from("fd_cube", cube, 2, CellShape::simplex, 0.7));
  model.add_region("body", mat, 1.0);
  auto plane = make_rigid_contact(model, "bottom", make_rigid_plane({0, 0.01, 0}, {0.1, 1, 0.2}),
                                  penalty(1e4, "plane 3D"));
  auto roller = make_rigid_contact(model, "bottom",
                                   make_rigid_cylinder({0, -0.6, 0.5}, {1, 0, 0.1}, 0.62, true),
                                   penalty(1e4, "roller 3D"));
  model.add_contact(plane);
  model.add_contact(roller);
  model.finalize(Model::RigidModes::allowed);
  const Eigen::VectorXd u = pressing_field(model, 0.05);
  for (const auto* c : {plane.get(), roller.get()}) {
    int active = 0;
    const double err = tangent_error(model, *c, u, &active);
    EXPECT_LT(err, 1e-6) << c->options().name;
    EXPECT_GT(active, 0) << c->options().name;
    std::cout << c->options().name << ": tangent error " << err << ", " << active << " of "
              << c->summary(u).points << " points active\n";
  }
}

// Two unit blocks, the upper one's bottom (slave) on the lower one's top (master), meshed apart.
std::string two_blocks_geo(double h_low, double h_up, double gap = 0.0) {
  return block_geo(1, 1, 0, h_low, "_low", 1) + block_geo(1, 1, 1 + gap, h_up, "_up", 11);
}

TEST(Contact, SurfaceToSurfaceTangentMatchesFiniteDifferences) {
  // Bound as above; the projection's variation (the d2g terms times p) is O(p / (eps l)), and
  // the multipliers (augmented-Lagrange pressures, set to 50 Pa) make it large here.
  const auto mat = elastic(1e3, 0.3);
  for (int order : {1, 2}) {
    Model model(mesh_from("fd_pair" + std::to_string(order), two_blocks_geo(0.45, 0.3), order,
                          CellShape::quad));
    model.add_region("body_low", mat, 1.0);
    model.add_region("body_up", mat, 1.0);
    ContactOptions o = penalty(1e4, "pair");
    o.search_distance = 0.5;
    auto pair = make_surface_contact(model, "bottom_up", "top_low", o);
    model.add_contact(pair);
    model.finalize(Model::RigidModes::allowed);
    // Upper block pushed down and sheared sideways, lower block bent.
    Eigen::VectorXd u = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
    for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n) {
      const auto& X = model.mesh().nodes[n];
      const auto i = static_cast<Eigen::Index>(2 * n);
      if (X[1] > 1.0 - 1e-12 && model.mesh().group("body_up").nodes.end() !=
                                    std::find(model.mesh().group("body_up").nodes.begin(),
                                              model.mesh().group("body_up").nodes.end(), n)) {
        u(i) = 0.07 + 0.02 * X[1];
        u(i + 1) = -0.02 * (1.0 - 0.9 * X[0]) + 0.005;
      } else {
        u(i) = 0.01 * X[0] * X[1];
        u(i + 1) = 0.01 * X[0] * X[0] * X[1];
      }
    }
    int active = 0;
    const double plain = tangent_error(model, *pair, u, &active);
    EXPECT_LT(plain, 1e-6) << "order " << order;
    EXPECT_GT(active, 0);
    pair->set_multipliers(std::vector<double>(pair->multipliers().size(), 50.0));
    const double with_lambda = tangent_error(model, *pair, u);
    EXPECT_LT(with_lambda, 1e-6) << "order " << order;
    std::cout << "surface pair order " << order << ": tangent error " << plain << " (penalty), "
              << with_lambda << " (with multipliers), " << active << " of "
              << pair->summary(u).points << " points active\n";
  }
}

struct BlockRun {
  double pressure_min = 0, pressure_max = 0, max_penetration = 0, force_y = 0, top_uy = 0;
  int updates = 0;
};

// A 1 x 0.5 linear-elastic block (E, nu) on the rigid plane y = 0, uniform pressure p on its
// top, u_x = 0 on its left edge (frictionless: nothing else holds it sideways).
BlockRun block_on_plane(double p, double eps, ContactMethod method, double tolerance) {
  const double E = 1e4, nu = 0.3;
  Model model(mesh_from("patch", block_geo(1, 0.5, 0, 0.2), 2, CellShape::simplex));
  model.add_region("body", elastic(E, nu), 1.0);
  model.constrain("left", {true, false, false}, {0, 0, 0});
  ContactOptions o = penalty(eps, "block on plane");
  o.method = method;
  o.tolerance = tolerance;
  auto c = make_rigid_contact(model, "bottom", make_rigid_plane({0, 0, 0}, {0, 1, 0}), o);
  model.add_contact(c);
  model.finalize();
  StaticLoads loads{model.traction_load("top", Eigen::Vector3d(0, -p, 0))};
  StaticOptions opt;
  const StaticResult r = solve_static(model, loads, opt);
  BlockRun out;
  out.pressure_min = 1e300;
  for (const ContactPoint& cp : c->points(r.u)) {
    out.pressure_min = std::min(out.pressure_min, cp.pressure);
    out.pressure_max = std::max(out.pressure_max, cp.pressure);
  }
  const ContactSummary s = c->summary(r.u);
  out.max_penetration = s.max_penetration;
  out.force_y = s.force(1);
  for (const auto& st : r.steps) out.updates += st.multiplier_updates;
  const auto& top = model.mesh().group("top").nodes;
  out.top_uy = r.u(static_cast<Eigen::Index>(2 * top.front() + 1));
  return out;
}

TEST(Contact, BlockOnRigidPlaneCarriesTheLoadAsUniformPressure) {
  // Closed form: sigma_yy = -p everywhere (sigma_xx = 0: the block is free to expand), so the
  // contact pressure is p at every point for any penalty, the penetration p / eps, and the top
  // moves by -p / eps - p H (1 - nu^2) / E (plane strain). tri6 represents the linear u exactly,
  // so the bounds are round-off and Newton's tolerance (1e-10): 1e-8 relative.
  const double p = 100.0, eps = 1e6, H = 0.5, E = 1e4, nu = 0.3;
  const BlockRun r = block_on_plane(p, eps, ContactMethod::penalty, 0.0);
  EXPECT_NEAR(r.pressure_min, p, 1e-8 * p);
  EXPECT_NEAR(r.pressure_max, p, 1e-8 * p);
  EXPECT_NEAR(r.force_y, p * 1.0, 1e-8 * p);
  EXPECT_NEAR(r.max_penetration, p / eps, 1e-8 * p / eps);
  const double top = -p / eps - p * H * (1 - nu * nu) / E;
  EXPECT_NEAR(r.top_uy, top, 1e-8 * std::abs(top));
  std::cout << "block on plane: pressure " << r.pressure_min << " .. " << r.pressure_max
            << " Pa (load " << p << "), penetration " << r.max_penetration << " m (p/eps "
            << p / eps << ")\n";
}

TEST(Contact, CubeOnRigidPlaneCarriesTheLoadAsUniformPressure) {
  // The 3D patch: a tet10 unit cube under uniform pressure p on its top, on the rigid plane
  // y = 0, held only on the symmetry planes x = 0 (u_x) and z = 0 (u_z). Closed form as in 2D
  // (uniaxial stress): pressure p at every point of the triangle rule, force p A, penetration
  // p / eps. Bounds 1e-8 relative (Newton's tolerance).
  const char* cube = R"(
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
eps = 1e-6;
Physical Volume("body") = {1};
Physical Surface("bottom") = Surface In BoundingBox{-eps, -eps, -eps, 1 + eps, eps, 1 + eps};
Physical Surface("top") = Surface In BoundingBox{-eps, 1 - eps, -eps, 1 + eps, 1 + eps, 1 + eps};
Physical Surface("x0") = Surface In BoundingBox{-eps, -eps, -eps, eps, 1 + eps, 1 + eps};
Physical Surface("z0") = Surface In BoundingBox{-eps, -eps, -eps, 1 + eps, 1 + eps, eps};
)";
  const double p = 100.0, eps = 1e6;
  Model model(mesh_from("patch_cube", cube, 2, CellShape::simplex, 0.4));
  model.add_region("body", elastic(1e4, 0.3), 1.0);
  model.constrain("x0", {true, false, false}, {0, 0, 0});
  model.constrain("z0", {false, false, true}, {0, 0, 0});
  auto c = make_rigid_contact(model, "bottom", make_rigid_plane({0, 0, 0}, {0, 1, 0}),
                              penalty(eps, "cube on plane"));
  model.add_contact(c);
  model.finalize();
  StaticLoads loads{model.traction_load("top", Eigen::Vector3d(0, -p, 0))};
  const StaticResult r = solve_static(model, loads, StaticOptions{});
  double lo = 1e300, hi = 0.0, area = 0.0;
  for (const ContactPoint& cp : c->points(r.u)) {
    lo = std::min(lo, cp.pressure);
    hi = std::max(hi, cp.pressure);
    area += cp.weight;
  }
  EXPECT_NEAR(area, 1.0, 1e-12);
  EXPECT_NEAR(lo, p, 1e-8 * p);
  EXPECT_NEAR(hi, p, 1e-8 * p);
  const ContactSummary s = c->summary(r.u);
  EXPECT_NEAR(s.force(1), p, 1e-8 * p);
  EXPECT_NEAR(s.max_penetration, p / eps, 1e-8 * p / eps);
  std::cout << "cube on plane: pressure " << lo << " .. " << hi << " Pa, area " << area
            << " m^2, force " << s.force(1) << " N\n";
}

TEST(Contact, PenaltyPenetrationScalesAsOneOverThePenalty) {
  // Measured on the patch above: eps * penetration = p at every eps (the closed form g = -p/eps)
  // to 1e-8 relative, so the penetration falls 10x per 10x penalty.
  const double p = 100.0;
  double last = 0.0;
  for (double eps : {1e4, 1e5, 1e6, 1e7}) {
    const BlockRun r = block_on_plane(p, eps, ContactMethod::penalty, 0.0);
    EXPECT_NEAR(r.max_penetration * eps, p, 1e-8 * p) << eps;
    if (last > 0.0) {
      EXPECT_NEAR(last / r.max_penetration, 10.0, 1e-7);
    }
    last = r.max_penetration;
    std::cout << "eps " << eps << " Pa/m: penetration " << r.max_penetration << " m\n";
  }
}

TEST(Contact, AugmentedLagrangeDrivesThePenetrationBelowItsTolerance) {
  // A soft penalty (p / eps = 1e-2 m, 2 % of the block's height) with a 1e-9 m tolerance: the
  // Uzawa update lambda <- lambda - eps g; on this uniform state one update gives lambda = p
  // exactly, and the answer is the exact-contact one (top u_y = -p H (1 - nu^2) / E) to 2e-9 m.
  const double p = 100.0, eps = 1e4, tol = 1e-9, H = 0.5, E = 1e4, nu = 0.3;
  const BlockRun r = block_on_plane(p, eps, ContactMethod::augmented_lagrange, tol);
  EXPECT_LE(r.max_penetration, tol);
  EXPECT_GT(r.updates, 0);
  EXPECT_NEAR(r.pressure_min, p, 1e-6 * p);
  EXPECT_NEAR(r.top_uy, -p * H * (1 - nu * nu) / E, 2e-9);
  std::cout << "augmented Lagrange: penetration " << r.max_penetration << " m after " << r.updates
            << " updates (penalty alone: " << p / eps << " m)\n";
  // A tolerance the penalty solution meets already: no update, and the pressures reported are
  // the ones the state carries (the first version updated the multipliers once more after the
  // last check, and reported 2 p).
  const BlockRun loose = block_on_plane(p, eps, ContactMethod::augmented_lagrange, 1.0);
  EXPECT_EQ(loose.updates, 0);
  EXPECT_NEAR(loose.pressure_max, p, 1e-8 * p);
  EXPECT_NEAR(loose.force_y, p, 1e-8 * p);
}

TEST(Contact, TwoBlocksPressedTogetherTransmitTheLoad) {
  // The upper block's bottom (slave) on the lower block's top (master), non-matching meshes (h
  // 0.25 below, 0.15 above), quad4 and quad9, frictionless, each held sideways on its left
  // edge only. Closed form: sigma_yy = -p in both blocks (sigma_xx = 0), so the contact carries
  // p at every point, the force p W, and the lower block's top moves by -p H (1 - nu^2) / E.
  // Bounds 1e-8 relative (Newton's tolerance 1e-10 and round-off): the master's own shape
  // functions (line3 on quad9) represent the uniform state exactly. Master facets taken as
  // chords between nodes instead (the first version) gave the quad9 midside nodes the wrong
  // share of the load and 32 % pointwise pressure error.
  const double p = 100.0, E = 1e4, nu = 0.3;
  for (int order : {1, 2}) {
    Model model(mesh_from("two_blocks" + std::to_string(order), two_blocks_geo(0.25, 0.15), order,
                          CellShape::quad));
    model.add_region("body_low", elastic(E, nu), 1.0);
    model.add_region("body_up", elastic(E, nu), 1.0);
    model.constrain("bottom_low", {false, true, false}, {0, 0, 0});
    model.constrain("left_low", {true, false, false}, {0, 0, 0});
    model.constrain("left_up", {true, false, false}, {0, 0, 0});
    ContactOptions o = penalty(10 * E / 0.15, "two blocks");
    o.search_distance = 0.5;
    auto c = make_surface_contact(model, "bottom_up", "top_low", o);
    model.add_contact(c);
    model.finalize();
    StaticLoads loads{model.traction_load("top_up", Eigen::Vector3d(0, -p, 0))};
    const StaticResult r = solve_static(model, loads, StaticOptions{});
    const ContactSummary s = c->summary(r.u);
    EXPECT_NEAR(s.force(1), p, 1e-8 * p) << order;
    EXPECT_EQ(s.active_points, s.points) << order;
    double dev = 0.0;
    for (const ContactPoint& cp : c->points(r.u))
      dev = std::max(dev, std::abs(cp.pressure - p) / p);
    EXPECT_LT(dev, 1e-8) << order;
    const auto& top_low = model.mesh().group("top_low").nodes;
    const double uy = r.u(static_cast<Eigen::Index>(2 * top_low.back() + 1));
    const double exact = -p * 1.0 * (1 - nu * nu) / E;
    EXPECT_NEAR(uy, exact, 1e-8 * std::abs(exact)) << order;
    std::cout << "two blocks, order " << order << ": force " << s.force(1) << " N/m (load " << p
              << "), largest pressure deviation " << dev << " of p, lower top u_y " << uy
              << " m (closed form " << exact << ")\n";
  }
}

TEST(Contact, CutbackRescuesALoadStepThatFails) {
  // A cylinder-like bump: the block pressed down by a prescribed top displacement onto a rigid
  // roller in one load step with at most 3 Newton iterations fails; with cutbacks the step is
  // halved until Newton converges, then regrown, and the answer is that of 16 small steps.
  auto run = [](int steps, int cutbacks, int max_iterations) {
    Model model(mesh_from("cutback", block_geo(1, 0.5, 0, 0.1), 2, CellShape::quad));
    model.add_region("body", elastic(1e4, 0.3), 1.0);
    model.constrain("top", {true, true, false}, {0, -0.05, 0});
    model.add_contact(make_rigid_contact(model, "bottom",
                                         make_rigid_cylinder({0.5, -1.0, 0}, {0, 0, 1}, 1.0, true),
                                         penalty(1e6, "roller")));
    model.finalize();
    StaticOptions opt;
    opt.load_steps = steps;
    opt.max_cutbacks = cutbacks;
    opt.max_iterations = max_iterations;
    StaticLoads loads{Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()))};
    return solve_static(model, loads, opt);
  };
  EXPECT_THROW(run(1, 0, 3), NumericalError);
  const StaticResult r = run(1, 8, 3);
  const StaticResult ref = run(16, 0, 30);
  int cuts = 0;
  for (const auto& s : r.steps) cuts += s.cutbacks;
  EXPECT_GT(cuts, 0);
  EXPECT_DOUBLE_EQ(r.steps.back().load_factor, 1.0);
  EXPECT_LT((r.u - ref.u).norm(), 1e-8 * ref.u.norm());
  std::cout << "cutback: " << r.steps.size() << " load steps, " << cuts << " cutbacks\n";
}

TEST(Contact, PenetrationBeyondTheSearchDistanceIsAnError) {
  // Blocks 0.05 m apart with search_distance = 0.01 m: no master facet is a candidate, so the
  // pattern has no pair for them; pushing the upper block 0.1 m down must stop with an error
  // that names the key, not let the bodies pass through each other.
  Model model(mesh_from("search", two_blocks_geo(0.25, 0.25, 0.05), 1, CellShape::quad));
  model.add_region("body_low", elastic(1e4, 0.3), 1.0);
  model.add_region("body_up", elastic(1e4, 0.3), 1.0);
  model.constrain("bottom_low", {true, true, false}, {0, 0, 0});
  model.constrain("top_up", {true, true, false}, {0, -0.1, 0});
  ContactOptions o = penalty(1e6, "tight search");
  o.search_distance = 0.01;
  model.add_contact(make_surface_contact(model, "bottom_up", "top_low", o));
  model.finalize();
  StaticLoads loads{Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()))};
  try {
    solve_static(model, loads, StaticOptions{});
    FAIL() << "expected an error naming search_distance";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("search_distance"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tight search"), std::string::npos) << e.what();
  }
}

TEST(Contact, TwoBlocksCollideAndReboundInDynamics) {
  // Two unit blocks (rho 1000 kg/m^3, E 1e6 Pa, quad4) 0.01 m apart, moving toward each other
  // at 0.1 m/s, surface-to-surface penalty contact eps = 3e4 Pa/m, generalized-alpha with
  // rho_inf = 1 and no load: the contact spring k = eps W on the reduced mass m/2 = 500 kg/m
  // gives a contact of half a period pi sqrt(m / (2 k)) = 0.40 s, six times a block's wave
  // transit 2 H / c = 0.063 s, so the blocks part again with nearly their speeds. The pair's
  // contact forces cancel (slave and master shares of each point's force sum to zero), so the
  // total momentum stays 0. Bounds: momentum 1e-10 of one block's (round-off and Newton's
  // tolerance); each block's speed after parting within 5 % of 0.1 m/s, reversed (measured).
  const double v = 0.1;
  Model model(mesh_from("collide", two_blocks_geo(0.25, 0.25, 0.01), 1, CellShape::quad));
  model.add_region("body_low", elastic(1e6, 0.3), 1000.0);
  model.add_region("body_up", elastic(1e6, 0.3), 1000.0);
  ContactOptions o = penalty(3e4, "collision");
  o.search_distance = 0.3;
  auto c = make_surface_contact(model, "bottom_up", "top_low", o);
  model.add_contact(c);
  model.finalize(Model::RigidModes::allowed);
  DynamicOptions dyn;
  dyn.time_step = 2.5e-3;
  GeneralizedAlpha ga(model, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs())),
                      dyn);
  const auto& up = model.mesh().group("body_up").nodes;
  const auto& low = model.mesh().group("body_low").nodes;
  Eigen::VectorXd u0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs())), v0 = u0;
  for (std::size_t n : up) v0(static_cast<Eigen::Index>(2 * n + 1)) = -v;
  for (std::size_t n : low) v0(static_cast<Eigen::Index>(2 * n + 1)) = v;
  ga.start(u0, v0);
  const Eigen::VectorXd w = model.nodal_volumes();
  auto momentum = [&](const std::vector<std::size_t>& nodes) {
    double s = 0.0;
    for (std::size_t n : nodes)
      s += 1000.0 * w(static_cast<Eigen::Index>(n)) * ga.v()(static_cast<Eigen::Index>(2 * n + 1));
    return s;
  };
  bool touched = false;
  double worst = 0.0;
  while (ga.time() < 0.6 - 1e-12) {
    ga.step();
    touched = touched || c->summary(ga.u()).active_points > 0;
    worst = std::max(worst, std::abs(momentum(up) + momentum(low)));
  }
  EXPECT_TRUE(touched);
  EXPECT_EQ(c->summary(ga.u()).active_points, 0);
  EXPECT_LT(worst, 1e-10 * 1000.0 * v);
  const double v_up = momentum(up) / 1000.0, v_low = momentum(low) / 1000.0;
  EXPECT_NEAR(v_up, v, 0.05 * v);
  EXPECT_NEAR(v_low, -v, 0.05 * v);
  std::cout << "collision: speeds after parting " << v_up << ", " << v_low << " m/s (in: -+" << v
            << "), largest total momentum " << worst << " kg m/s per m\n";
}

}  // namespace
}  // namespace partita::fem
