// The coupler's use of mappings (coupler/scheme/mapped_link.hpp, docs/mapping.md): which
// exchanges get one, the errors that name the exchange and the participants, and a coupled
// linear problem between non-matching point sets whose fixed point is known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "coupler/scheme/mapped_link.hpp"
#include "coupler/scheme/scheme.hpp"
#include "partita/common/config.hpp"
#include "partita/common/error.hpp"

using namespace partita;
using namespace partita::coupler;

namespace {

// fluid writes p (read by the solid), solid writes a (read by the fluid).
std::string case_text(const std::string& a_keys, const std::string& p_keys,
                      const std::string& scheme = "serial-implicit") {
  return "[run]\nname = \"mapped\"\nwindow_size = 0.1\nend_time = 0.3\n"
         "[participants.fluid]\nprogram = \"x\"\nmesh = \"m\"\n"
         "[participants.solid]\nprogram = \"x\"\nmesh = \"m\"\n"
         "[coupling]\nscheme = \"" + scheme + "\"\nfirst = \"fluid\"\nsecond = \"solid\"\n" +
         "max_iterations = 200\npredictor = \"constant\"\n"
         "[[coupling.exchange]]\nfield = \"p\"\nfrom = \"fluid\"\nto = \"solid\"\n" + p_keys +
         "\n[[coupling.exchange]]\nfield = \"a\"\nfrom = \"solid\"\nto = \"fluid\"\n" + a_keys +
         "\n[[coupling.convergence]]\nfield = \"a\"\nlimit = 1e-13\n";
}

CaseSpec spec_of(const std::string& text) { return parse_case(Config::parse(text, "case.toml")); }

// n points on the curve y = 0.1 sin(x), x in [0, 1], with its segments when `cells`.
InterfaceMesh curve(int n, double shift, bool cells) {
  InterfaceMesh m;
  m.dim = 2;
  for (int i = 0; i < n; ++i) {
    const double x = std::min(1.0, std::max(0.0, (i + shift) / (n - 1)));
    m.coords.push_back(x);
    m.coords.push_back(0.1 * std::sin(x));
  }
  if (cells) {
    m.cell_vertices = 2;
    for (int i = 0; i + 1 < n; ++i) {
      m.cells.push_back(static_cast<std::uint32_t>(i));
      m.cells.push_back(static_cast<std::uint32_t>(i + 1));
    }
  }
  return m;
}

std::string error_of(const CaseSpec& spec, const std::map<std::string, InterfaceMesh>& meshes) {
  try {
    plan_mappings(spec, meshes);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// The matrix of a mapping, column by column from unit vectors.
Eigen::MatrixXd matrix_of(const mapping::Mapping& m) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(m.to_points()),
                    static_cast<Eigen::Index>(m.from_points()));
  std::vector<double> e(m.from_points(), 0.0), out;
  for (std::size_t j = 0; j < m.from_points(); ++j) {
    e[j] = 1.0;
    m.apply(e, 1, out);
    for (std::size_t i = 0; i < out.size(); ++i) M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = out[i];
    e[j] = 0.0;
  }
  return M;
}

}  // namespace

TEST(MappingPlan, IdenticalPointsNeedNoMappingAndGetNone) {
  const auto spec = spec_of(case_text("", ""));
  const auto plan = plan_mappings(spec, {{"fluid", curve(5, 0, false)}, {"solid", curve(5, 0, false)}});
  EXPECT_TRUE(plan.empty());
}

TEST(MappingPlan, DifferentPointsWithoutAMappingAreRefusedNamingTheExchangeAndTheFix) {
  const auto spec = spec_of(case_text("", "mapping = \"nearest-neighbor\"\n"));
  const std::string e = error_of(spec, {{"fluid", curve(5, 0, false)}, {"solid", curve(9, 0, false)}});
  EXPECT_NE(e.find("field = \"a\" (from `solid` to `fluid`)"), std::string::npos) << e;
  EXPECT_NE(e.find("`solid` declares 9 points in 2D, `fluid` 5 in 2D"), std::string::npos) << e;
  EXPECT_NE(e.find("add `mapping = ` one of `nearest-neighbor`"), std::string::npos) << e;
  EXPECT_NE(e.find("constraint = \"conservative\"` for forces"), std::string::npos) << e;
}

// Same count, one point moved by 1e-9 m, ten times the tolerance (1e-10 of the largest
// coordinate, 1 here): refused, saying which point, by how much and what is allowed; moved by
// 5e-11 m, half the tolerance, the points are the same and need no mapping.
TEST(MappingPlan, PointsOfOneCountThatDifferSayWhichPointAndByHowMuch) {
  const auto spec = spec_of(case_text("", "mapping = \"nearest-neighbor\"\n"));
  InterfaceMesh moved = curve(5, 0, false);
  moved.coords[4] += 1e-9;  // point 2, x = 0.5
  const std::string e = error_of(spec, {{"fluid", moved}, {"solid", curve(5, 0, false)}});
  EXPECT_NE(e.find("`solid` and `fluid` both declare 5 points in 2D, but point 2 differs by "
                   "1e-09 m, (0.5, 0.0479425538604) against (0.500000001, 0.0479425538604)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("points are the same within 1e-10 m"), std::string::npos) << e;
  EXPECT_EQ(e.find("0.000000"), std::string::npos) << e;
  moved.coords[4] = 0.5 + 5e-11;
  EXPECT_EQ(error_of(spec, {{"fluid", moved}, {"solid", curve(5, 0, false)}}), "");
}

TEST(MappingPlan, AProjectionOntoAMeshWithoutCellsNamesWhoseMeshItIs) {
  // Consistent projection of a (solid -> fluid) projects onto the solid's cells.
  const auto spec = spec_of(case_text("mapping = \"nearest-projection\"\n", "mapping = \"nearest-neighbor\"\n"));
  const std::string e = error_of(spec, {{"fluid", curve(5, 0, true)}, {"solid", curve(9, 0, false)}});
  EXPECT_NE(e.find("mapping \"nearest-projection\" (consistent), from the points of `solid` to "
                   "those of `fluid`"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("mapped from"), std::string::npos) << e;
  // With the solid's cells it is accepted.
  EXPECT_EQ(error_of(spec, {{"fluid", curve(5, 0, false)}, {"solid", curve(9, 0, true)}}), "");
}

TEST(MappingPlan, MeshesOfTwoDimensionsAreRefused) {
  const auto spec = spec_of(case_text("mapping = \"nearest-neighbor\"\n", "mapping = \"nearest-neighbor\"\n"));
  InterfaceMesh m3;
  m3.dim = 3;
  m3.coords = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::string e = error_of(spec, {{"fluid", curve(3, 0, false)}, {"solid", m3}});
  EXPECT_NE(e.find("`fluid` declares its interface in 2D and `solid` in 3D; a mapping joins"),
            std::string::npos)
      << e;
}

TEST(MappingPlan, MappingKeysAreValidatedInTheCaseFile) {
  auto fails = [](const std::string& p_keys) {
    try {
      spec_of(case_text("", p_keys));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(fails("mapping = \"rbf\"\n").find("nearest-neighbor"), std::string::npos);
  EXPECT_NE(fails("constraint = \"conservative\"\n").find("applies to a mapping only"),
            std::string::npos);
  EXPECT_NE(fails("mapping = \"rbf-thin-plate\"\nsupport_radius = 0.1\n")
                .find("applies to mapping = \"rbf-wendland-c2\" only"),
            std::string::npos);
  EXPECT_NE(fails("mapping = \"nearest-neighbor\"\npolynomial = false\n")
                .find("applies to the RBF mappings only"),
            std::string::npos);
  EXPECT_NE(fails("mapping = \"rbf-thin-plate\"\nconstraint = \"sum\"\n").find("conservative"),
            std::string::npos);
  EXPECT_EQ(fails("mapping = \"rbf-wendland-c2\"\nsupport_radius = 0.3\nconstraint = "
                  "\"conservative\"\npolynomial = false\n"),
            "");
}

// Two linear participants on non-matching points: the fluid (5 points) answers
// p = K a_f + f, the solid (9 points) a = M p_s + g, with a_f = S a (solid -> fluid) and
// p_s = F p (fluid -> solid) the mappings. The coupled fixed point is
// a* = (I - M F K S)^-1 (M F f + g), computed from the mappings' own matrices; the scheme must
// reach it in every window (so each field arrives at its reader mapped, and on the reader's
// points), with the iteration counted on the solid's 9 values.
TEST(MappedLink, ACoupledLinearProblemOnNonMatchingPointsReachesItsClosedFormFixedPoint) {
  const auto spec = spec_of(case_text("mapping = \"rbf-thin-plate\"\n",
                                      "mapping = \"nearest-projection\"\n"));
  const std::map<std::string, InterfaceMesh> meshes{{"fluid", curve(5, 0.3, true)},
                                                    {"solid", curve(9, 0, true)}};
  const MappingPlan plan = plan_mappings(spec, meshes);
  ASSERT_EQ(plan.at("fluid").count("a"), 1u);
  ASSERT_EQ(plan.at("solid").count("p"), 1u);
  const Eigen::MatrixXd S = matrix_of(*plan.at("fluid").at("a"));  // 5 x 9
  const Eigen::MatrixXd F = matrix_of(*plan.at("solid").at("p"));  // 9 x 5
  ASSERT_EQ(S.rows(), 5);
  ASSERT_EQ(F.rows(), 9);
  const double K = 0.6, M = -0.5;
  const Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(5, 1.0, 2.0);
  const Eigen::VectorXd g = Eigen::VectorXd::LinSpaced(9, 0.5, -0.5);
  int fluid_calls = 0, solid_calls = 0;
  FunctionLink fluid([&](const wire::Step& s) {
    const auto& in = s.fields.at(0);
    EXPECT_EQ(in.name, "a");
    EXPECT_EQ(in.values.size(), 5u);  // the fluid's own points
    Eigen::Map<const Eigen::VectorXd> a(in.values.data(), 5);
    const Eigen::VectorXd p = K * a + f;
    ++fluid_calls;
    wire::Advance adv;
    adv.dt = 0.1;
    adv.fields.push_back({"p", 1, std::vector<double>(p.data(), p.data() + 5)});
    return adv;
  });
  FunctionLink solid([&](const wire::Step& s) {
    const auto& in = s.fields.at(0);
    EXPECT_EQ(in.values.size(), 9u);
    Eigen::Map<const Eigen::VectorXd> p(in.values.data(), 9);
    const Eigen::VectorXd a = M * p + g;
    ++solid_calls;
    wire::Advance adv;
    adv.dt = 0.1;
    adv.fields.push_back({"a", 1, std::vector<double>(a.data(), a.data() + 9)});
    return adv;
  });
  MappedLink mf(fluid, plan.at("fluid")), ms(solid, plan.at("solid"));
  struct Last : SchemeObserver {
    void on_window(const WindowRecord&, const FieldMap& fm) override { a = fm.at("a"); }
    void log(const std::string&) override {}
    Eigen::VectorXd a;
  } last;
  CouplingScheme scheme(spec, {{"fluid", &mf}, {"solid", &ms}}, {{"a", 9}, {"p", 5}}, nullptr, last);
  scheme.run({{"a", Eigen::VectorXd::Zero(9)}, {"p", Eigen::VectorXd::Zero(5)}});
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(9, 9) - M * K * F * S;
  const Eigen::VectorXd exact = A.partialPivLu().solve(M * F * f + g);
  // Plain Gauss-Seidel contracts by |M K| ||F S|| ~ 0.3 per pass, to the limit 1e-13.
  EXPECT_LT((last.a - exact).norm(), 1e-11 * exact.norm()) << last.a.transpose() << "\n"
                                                          << exact.transpose();
  EXPECT_EQ(mf.applications(), static_cast<std::uint64_t>(fluid_calls));
  EXPECT_EQ(ms.applications(), static_cast<std::uint64_t>(solid_calls));
  EXPECT_GE(mf.apply_seconds(), 0.0);
}

TEST(MappedLink, FieldsWithoutAMappingPassUnchanged) {
  std::vector<double> seen;
  FunctionLink inner([&](const wire::Step& s) {
    seen = s.fields.at(0).values;
    return wire::Advance{};
  });
  MappedLink link(inner, {});
  wire::Step s;
  s.fields.push_back({"x", 2, {1.0, 2.0, 3.0, 4.0}});
  link.post(s);
  link.collect();
  EXPECT_EQ(seen, (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
  EXPECT_EQ(link.applications(), 0u);
}
