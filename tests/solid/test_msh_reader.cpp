// The own .msh reader (mesh/src/msh_reader.cpp) against gmsh: the CSM1 flag written by
// `gmsh -2 -order 2 -setnumber Mesh.RecombineAll 1 -setnumber h 0.01 flag.geo -o FILE` (MSH 4.1
// ASCII, tests/solid/data/) gives the mesh and the solution partita-solid gets by meshing
// cases/turek_hron_csm1/flag.geo itself at the same size.
#include <gtest/gtest.h>

#include <filesystem>

#include "fem_test_util.hpp"
#include "partita/common/config.hpp"
#include "partita/fem/case_setup.hpp"

namespace partita::fem {
namespace {

const std::filesystem::path kSource(PARTITA_SOURCE_DIR);

SolidCase csm1(const std::string& mesh_file) {
  const auto dir = test::scratch_dir("msh_reader");
  std::string text = test::read_file(kSource / "cases" / "turek_hron_csm1" / "case.toml");
  const std::string from = "file = \"flag.geo\"";
  text.replace(text.find(from), from.size(), "file = \"" + mesh_file + "\"");
  const auto file = test::write_file(dir, "case.toml", text);
  return setup_solid_case(Config::load(file).table("solid"),
                          {.size = 0.01, .order = {}, .time_step = {}, .end_time = {}});
}

TEST(MshReader, Msh41FileGivesTheMeshAndSolutionOfTheGeo) {
  SolidCase geo = csm1((kSource / "cases" / "turek_hron_csm1" / "flag.geo").string());
  SolidCase msh =
      csm1((kSource / "tests" / "solid" / "data" / "turek_hron_flag_h0.01_quad9.msh").string());
  const Mesh& a = geo.model->mesh();
  const Mesh& b = msh.model->mesh();
  EXPECT_EQ(a.group_list(), b.group_list());
  for (const auto& [name, g] : a.groups) {
    const PhysicalGroup& h = b.group(name);
    ASSERT_EQ(g.blocks.size(), h.blocks.size()) << name;
    for (std::size_t k = 0; k < g.blocks.size(); ++k) {
      EXPECT_EQ(g.blocks[k].type, h.blocks[k].type) << name;
      EXPECT_EQ(g.blocks[k].ids, h.blocks[k].ids) << name;
    }
    EXPECT_EQ(g.nodes.size(), h.nodes.size()) << name;
  }
  EXPECT_EQ(geo.model->num_elements(), 72u);
  EXPECT_EQ(msh.model->num_elements(), 72u);
  EXPECT_EQ(geo.model->num_free(), msh.model->num_free());
  const StaticResult ra = solve_static(*geo.model, geo.loads, geo.statics);
  const StaticResult rb = solve_static(*msh.model, msh.loads, msh.statics);
  const auto pa = static_cast<Eigen::Index>(2 * geo.probes.at(0).node);
  const auto pb = static_cast<Eigen::Index>(2 * msh.probes.at(0).node);
  EXPECT_NEAR(rb.u(pb) / ra.u(pa), 1.0, 1e-10);
  EXPECT_NEAR(rb.u(pb + 1) / ra.u(pa + 1), 1.0, 1e-10);
  EXPECT_NEAR(ra.u(pa + 1) / -65.9061e-3, 1.0, 1e-5);  // the h = 0.01 row of BENCHMARKS.md
}

}  // namespace
}  // namespace partita::fem
