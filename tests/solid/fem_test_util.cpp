#include "fem_test_util.hpp"

#include <cstdlib>
#include <fstream>

namespace partita::fem::test {

std::filesystem::path scratch_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(PARTITA_BINARY_DIR) / "test_fem" / name;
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

}  // namespace partita::fem::test
