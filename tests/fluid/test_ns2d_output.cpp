// HDF5/XDMF field output: the file holds what the solver has, and the derived vorticity is the
// Taylor-Green vorticity 2 sin x sin y F(t) to second order.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "partita/ns2d/output.hpp"

using namespace partita::ns2d;

TEST(Ns2dOutput, WritesHdf5AndXdmfWithVorticity) {
  const double L = 2 * std::numbers::pi;
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic,
             BoundaryKind::periodic};
  Solver s(MacLayout(Grid::uniform(32, 32, 0.0, 0.0, L, L), bc), 0.1);
  s.set_initial([](double x, double y) { return std::sin(x) * std::cos(y); },
                [](double x, double y) { return -std::cos(x) * std::sin(y); });
  const auto dir = std::filesystem::path(PARTITA_BINARY_DIR) / "test-output" / "ns2d_output";
  std::filesystem::remove_all(dir);
  FieldWriter w(dir, 1000.0);
  w.write(s);

  std::vector<double> vort(32 * 32);
  const hid_t f = H5Fopen((dir / "fields_000000.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "vorticity", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vort.data()), 0);
  H5Dclose(d);
  H5Fclose(f);
  const auto& g = s.layout().grid();
  double e = 0.0;
  for (int j = 0; j < 32; ++j) {
    for (int i = 0; i < 32; ++i) {
      const double exact = 2.0 * std::sin(g.xc(i)) * std::sin(g.yc(j));
      e = std::max(e, std::abs(vort[static_cast<std::size_t>(i + 32 * j)] - exact));
    }
  }
  // Face averaging and central differences, each O(h^2) with h = 0.196: about 0.4 h^2.
  EXPECT_LT(e, 0.03);

  std::ifstream x(dir / "fields.xmf");
  std::stringstream text;
  text << x.rdbuf();
  EXPECT_NE(text.str().find("fields_000000.h5:/vorticity"), std::string::npos);
  EXPECT_NE(text.str().find("2DCoRectMesh"), std::string::npos);
}

TEST(Ns2dOutput, StretchedGridWritesFaceCoordinatesAndARectMesh) {
  // Faces x_i = xi_i + 0.3 sin(xi_i) on [0, 2 pi]: vorticity from centre distances stays
  // second order; the XDMF mesh is a 2DRectMesh with the node coordinates.
  const double L = 2 * std::numbers::pi;
  const int n = 32;
  std::vector<double> f;
  for (int i = 0; i <= n; ++i) f.push_back(L * i / n + 0.3 * std::sin(L * i / n));
  f.back() = L;
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::periodic, BoundaryKind::periodic, BoundaryKind::periodic,
             BoundaryKind::periodic};
  Solver s(MacLayout(Grid::from_faces(f, f), bc), 0.1);
  s.set_initial([](double x, double y) { return std::sin(x) * std::cos(y); },
                [](double x, double y) { return -std::cos(x) * std::sin(y); });
  const auto dir = std::filesystem::path(PARTITA_BINARY_DIR) / "test-output" / "ns2d_output_s";
  std::filesystem::remove_all(dir);
  FieldWriter w(dir, 1000.0);
  w.write(s);
  std::vector<double> vort(n * n), xf(n + 1);
  const hid_t h = H5Fopen((dir / "fields_000000.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(h, 0);
  for (auto [name, buf] : {std::pair{"vorticity", vort.data()}, std::pair{"x_faces", xf.data()}}) {
    const hid_t d = H5Dopen2(h, name, H5P_DEFAULT);
    ASSERT_GE(d, 0) << name;
    ASSERT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf), 0);
    H5Dclose(d);
  }
  H5Fclose(h);
  for (int i = 0; i <= n; ++i) EXPECT_DOUBLE_EQ(xf[static_cast<std::size_t>(i)], f[static_cast<std::size_t>(i)]);
  const auto& g = s.layout().grid();
  double e = 0.0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double exact = 2.0 * std::sin(g.xc(i)) * std::sin(g.yc(j));
      e = std::max(e, std::abs(vort[static_cast<std::size_t>(i + n * j)] - exact));
    }
  }
  EXPECT_LT(e, 0.06);  // largest spacing 1.3 x 0.196 m: about 0.4 h^2 as above, doubled
  std::ifstream x(dir / "fields.xmf");
  std::stringstream text;
  text << x.rdbuf();
  EXPECT_NE(text.str().find("2DRectMesh"), std::string::npos);
  EXPECT_NE(text.str().find("VXVY"), std::string::npos);
}
