// HDF5 + XDMF field output: the datasets read back hold the mesh and the fields written, and
// the XDMF file names them.
#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "fem_test_util.hpp"
#include "partita/fem/field_output.hpp"

namespace partita::fem {
namespace {

TEST(FieldOutput, WritesMeshAndFieldsThatReadBack) {
  const auto dir = test::scratch_dir("field_output");
  Mesh m;
  m.dim = 2;
  m.nodes = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.node_ids = {1, 2, 3, 4};
  m.groups["body"] =
      PhysicalGroup{"body", 2, {ElementBlock{ElementType::quad4, {7}, {0, 1, 2, 3}}}, {0, 1, 2, 3}};
  m.groups["clamp"] =
      PhysicalGroup{"clamp", 1, {ElementBlock{ElementType::line2, {8}, {3, 0}}}, {0, 3}};
  Model model(std::move(m));
  model.add_region("body", make_linear_elastic(1.0, 1.0), 1.0);
  model.constrain("clamp", {true, true, false}, {0, 0, 0});
  model.finalize();
  Eigen::VectorXd u(8);
  u << 0, 0, 0.1, 0.2, 0.3, 0.4, 0, 0;
  {
    FieldWriter w(model, dir / "fields");
    w.write(0.5, {{"displacement", &u}});
    w.write(1.0, {{"displacement", &u}});
  }
  H5::H5File f((dir / "fields.h5").string(), H5F_ACC_RDONLY);
  std::vector<int> topo(5);
  f.openDataSet("/mesh/topology").read(topo.data(), H5::PredType::NATIVE_INT);
  EXPECT_EQ(topo, (std::vector<int>{5, 0, 1, 2, 3}));  // XDMF Quadrilateral, then its nodes
  std::vector<double> d(12);
  f.openDataSet("/step_1/displacement").read(d.data(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_DOUBLE_EQ(d[3], 0.1);
  EXPECT_DOUBLE_EQ(d[4], 0.2);
  EXPECT_DOUBLE_EQ(d[5], 0.0);  // z of a 2D field
  EXPECT_DOUBLE_EQ(d[7], 0.4);
  std::ifstream x(dir / "fields.xmf");
  std::stringstream text;
  text << x.rdbuf();
  EXPECT_NE(text.str().find("fields.h5:/step_1/displacement"), std::string::npos);
  EXPECT_NE(text.str().find("<Time Value=\"1\"/>"), std::string::npos);
  EXPECT_NE(text.str().find("NumberOfElements=\"1\""), std::string::npos);
}

}  // namespace
}  // namespace partita::fem
