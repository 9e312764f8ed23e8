#include "fem_test_util.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace partita::fem::test {

std::filesystem::path scratch_dir(const std::string& name) {
  // One folder per test: ctest runs tests in parallel, and tests sharing a helper (and so a
  // name) would otherwise remove each other's files mid-run.
  std::filesystem::path dir = std::filesystem::path(PARTITA_BINARY_DIR) / "test_fem" / name;
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info())
    dir /= std::string(info->test_suite_name()) + "." + info->name();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  setenv("HOME", dir.c_str(), 1);
  return dir;
}

std::filesystem::path write_file(const std::filesystem::path& dir, const std::string& name,
                                 const std::string& text) {
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Mesh bar_mesh() {
  Mesh m;
  m.dim = 2;
  m.nodes = {{0, 0, 0}, {1, 0, 0}, {1, 0.1, 0}, {0, 0.1, 0}};
  m.node_ids = {1, 2, 3, 4};
  m.groups["body"] =
      PhysicalGroup{"body", 2, {ElementBlock{ElementType::quad4, {1}, {0, 1, 2, 3}}}, {0, 1, 2, 3}};
  m.groups["clamp"] =
      PhysicalGroup{"clamp", 1, {ElementBlock{ElementType::line2, {2}, {3, 0}}}, {0, 3}};
  m.groups["all"] = PhysicalGroup{"all", 2, {}, {0, 1, 2, 3}};
  return m;
}

std::unique_ptr<Material> material_by_index(int i, double young_modulus) {
  const double lambda = lame_lambda(young_modulus, 0.4), mu = lame_mu(young_modulus, 0.4);
  switch (i) {
    case 0:
      return make_linear_elastic(lambda, mu);
    case 1:
      return make_saint_venant_kirchhoff(lambda, mu);
    case 2:
      return make_neo_hookean(lambda, mu);
    case 3:
      return make_mooney_rivlin(0.3 * mu, 0.2 * mu, lambda);
    case 4:  // the same mu and K = lambda + 2 mu / 3: D1 = 2 / K
      return make_split_neo_hookean(0.5 * mu, 2.0 / (lambda + 2.0 * mu / 3.0));
    default:
      return make_split_mooney_rivlin(0.3 * mu, 0.2 * mu, 2.0 / (lambda + 2.0 * mu / 3.0));
  }
}

}  // namespace partita::fem::test
