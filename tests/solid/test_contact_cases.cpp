// [[contact]] tables through setup_solid_case: a working case, the errors that name the key,
// and penalty contact in a generalized-alpha run (a block dropped on a rigid plane rebounds).
#include <gtest/gtest.h>

#include <iostream>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/case_setup.hpp"
#include "partita/fem/contact.hpp"
#include "partita/fem/dynamic_solver.hpp"

namespace partita::fem {
namespace {

const char* kBlock = R"(
Point(1) = {0, 0, 0, 0.25}; Point(2) = {1, 0, 0, 0.25}; Point(3) = {1, 0.5, 0, 0.25};
Point(4) = {0, 0.5, 0, 0.25};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Physical Surface("body") = {1}; Physical Curve("bottom") = {1}; Physical Curve("top") = {3};
Physical Curve("left") = {4};
)";

std::string base_case(const std::string& contact, const std::string& analysis = "static") {
  return R"(
[solid]
analysis = ")" +
         analysis + R"("
[solid.mesh]
file = "block.geo"
order = 2
[[solid.materials]]
group = "body"
model = "linear-elastic"
youngs_modulus = 1e4
poisson_ratio = 0.3
density = 1000.0
[[solid.dirichlet]]
group = "left"
components = ["x"]
[[solid.traction]]
group = "top"
value = [0.0, -100.0]
)" + contact;
}

SolidCase load_case(const std::string& name, const std::string& text) {
  const auto dir = test::scratch_dir("contact_case_" + name);
  test::write_file(dir, "block.geo", kBlock);
  const auto file = test::write_file(dir, "case.toml", text);
  return setup_solid_case(Config::load(file).table("solid"));
}

std::string error_of(const std::string& name, const std::string& text) {
  try {
    load_case(name, text);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(ContactCase, RigidPlaneTableCarriesTheLoad) {
  // The block-on-plane patch through the case file, with the default penalty (10 E / h) and
  // augmented Lagrange at its default tolerance (1e-4 h): the contact force is the load (1e-8
  // relative, Newton's tolerance), the penetration below the tolerance.
  SolidCase sc = load_case("plane", base_case(R"(
[[solid.contact]]
kind = "rigid-plane"
group = "bottom"
point = [0.0, 0.0]
normal = [0.0, 1.0]
method = "augmented-lagrange"
)"));
  ASSERT_EQ(sc.model->contacts().size(), 1u);
  const Contact& c = *sc.model->contacts()[0];
  const double h = mean_facet_size(sc.model->mesh(), "bottom");
  EXPECT_NEAR(c.options().penalty, 10.0 * 1e4 / h, 1e-9 * c.options().penalty);
  EXPECT_NEAR(c.options().tolerance, 1e-4 * h, 1e-15);
  const StaticResult r = solve_static(*sc.model, sc.loads, sc.statics);
  const ContactSummary s = c.summary(r.u);
  EXPECT_NEAR(s.force(1), 100.0, 1e-8 * 100.0);
  EXPECT_LE(s.max_penetration, c.options().tolerance);
}

TEST(ContactCase, BadTablesNameTheKey) {
  const std::string plane =
      "[[solid.contact]]\nkind = \"rigid-plane\"\ngroup = \"bottom\"\n"
      "point = [0.0, 0.0]\nnormal = [0.0, 1.0]\n";
  struct Row {
    const char* name;
    std::string text;
    std::vector<std::string> expect;
  };
  const std::vector<Row> rows = {
      {"kind",
       "[[solid.contact]]\nkind = \"rigid-plain\"\ngroup = \"bottom\"\n",
       {"kind", "rigid-plane"}},
      {"group",
       "[[solid.contact]]\nkind = \"rigid-plane\"\ngroup = \"botom\"\npoint = [0.0, "
       "0.0]\nnormal = [0.0, 1.0]\n",
       {"group", "bottom"}},
      {"surface_group",
       "[[solid.contact]]\nkind = \"rigid-plane\"\ngroup = \"body\"\npoint = "
       "[0.0, 0.0]\nnormal = [0.0, 1.0]\n",
       {"group", "boundary"}},
      {"normal",
       "[[solid.contact]]\nkind = \"rigid-plane\"\ngroup = \"bottom\"\npoint = [0.0, "
       "0.0]\nnormal = [0.0, 0.0]\n",
       {"normal", "zero"}},
      {"components",
       "[[solid.contact]]\nkind = \"rigid-plane\"\ngroup = \"bottom\"\npoint = "
       "[0.0, 0.0, 0.0]\nnormal = [0.0, 1.0]\n",
       {"point", "2 components"}},
      {"both_penalties",
       plane + "penalty = 1e6\npenalty_scale = 10.0\n",
       {"penalty_scale", "not both"}},
      {"negative_penalty", plane + "penalty = -1.0\n", {"penalty"}},
      {"tolerance_without_al", plane + "tolerance = 1e-6\n", {"tolerance", "augmented-lagrange"}},
      {"unknown_key", plane + "radius = 1.0\n", {"radius"}},
      {"radius",
       "[[solid.contact]]\nkind = \"rigid-cylinder\"\ngroup = \"bottom\"\npoint = "
       "[0.5, -1.0]\nradius = 0.0\n",
       {"radius"}},
      {"axis_2d",
       "[[solid.contact]]\nkind = \"rigid-cylinder\"\ngroup = \"bottom\"\npoint = "
       "[0.5, -1.0]\nradius = 1.0\naxis = [0.0, 1.0]\n",
       {"axis", "2D"}},
      {"side",
       "[[solid.contact]]\nkind = \"rigid-cylinder\"\ngroup = \"bottom\"\npoint = "
       "[0.5, -1.0]\nradius = 1.0\nside = \"inner\"\n",
       {"side", "inside"}},
      {"master",
       "[[solid.contact]]\nkind = \"surface-to-surface\"\nslave = \"bottom\"\n",
       {"master"}},
  };
  for (const Row& row : rows) {
    const std::string msg = error_of(row.name, base_case(row.text));
    for (const auto& e : row.expect)
      EXPECT_NE(msg.find(e), std::string::npos) << row.name << ": " << msg;
  }
  // Augmented Lagrange is a static method.
  std::string dyn = base_case(plane + "method = \"augmented-lagrange\"\n", "dynamic") +
                    "[solid.dynamic]\ntime_step = 0.01\nend_time = 0.1\n";
  const std::string msg = error_of("al_dynamic", dyn);
  EXPECT_NE(msg.find("method"), std::string::npos) << msg;
  EXPECT_NE(msg.find("penalty"), std::string::npos) << msg;
}

TEST(ContactDynamics, BlockDroppedOnARigidPlaneRebounds) {
  // A 1 x 0.5 block (rho 1000 kg/m^3, E 1e6 Pa) falling at 1 m/s onto a rigid plane 1 mm below
  // it, no load; penalty contact with eps = 5e5 Pa/m, generalized-alpha with rho_inf = 1. The
  // contact spring k = eps W = 5e5 N/m^2 under the mass m = 500 kg/m makes a contact of half a
  // period pi sqrt(m/k) = 0.099 s, six times the block's wave transit 2 H / c = 0.032 s, so the
  // block bounces almost as a rigid body on a spring: out with the speed it came in at, after
  // a deepest penetration v sqrt(m/k) = 0.0316 m. Bounds: the rebound speed of the centre of
  // mass within 5 % of 1 m/s and the penetration within 10 % of 0.0316 m (the body's
  // flexibility and the time step; measured below).
  SolidCase sc = load_case("drop", R"(
[solid]
analysis = "dynamic"
[solid.mesh]
file = "block.geo"
order = 2
[[solid.materials]]
group = "body"
model = "linear-elastic"
youngs_modulus = 1e6
poisson_ratio = 0.3
density = 1000.0
[[solid.contact]]
kind = "rigid-plane"
group = "bottom"
point = [0.0, -0.001]
normal = [0.0, 1.0]
penalty = 5e5
[solid.dynamic]
time_step = 1e-3
end_time = 0.15
)");
  const Model& model = *sc.model;
  GeneralizedAlpha ga(model, sc.loads.force, sc.dynamics);
  Eigen::VectorXd u0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.num_dofs()));
  Eigen::VectorXd v0 = u0;
  for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n)
    v0(static_cast<Eigen::Index>(2 * n + 1)) = -1.0;
  ga.start(u0, v0);
  const Eigen::VectorXd mass_weights = model.nodal_volumes();
  auto mean_vy = [&]() {
    double s = 0, w = 0;
    for (std::size_t n = 0; n < model.mesh().nodes.size(); ++n) {
      s +=
          mass_weights(static_cast<Eigen::Index>(n)) * ga.v()(static_cast<Eigen::Index>(2 * n + 1));
      w += mass_weights(static_cast<Eigen::Index>(n));
    }
    return s / w;
  };
  double deepest = 0.0;
  const Contact& c = *model.contacts()[0];
  while (ga.time() < sc.end_time - 1e-12) {
    ga.step();
    deepest = std::max(deepest, c.summary(ga.u()).max_penetration);
  }
  const double rebound = mean_vy();
  EXPECT_NEAR(rebound, 1.0, 0.05);
  EXPECT_NEAR(deepest, 0.0316, 0.1 * 0.0316);
  EXPECT_EQ(c.summary(ga.u()).active_points, 0);  // it has left the plane
  std::cout << "drop: rebound speed " << rebound << " m/s (in: 1 m/s), deepest penetration "
            << deepest << " m\n";
}

}  // namespace
}  // namespace partita::fem
