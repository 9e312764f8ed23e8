#pragma once
// Helpers shared by the solid FE tests: a scratch folder (gmsh writes into HOME, so HOME points
// there) and writing a .geo file from text.
#include <filesystem>
#include <string>

namespace partita::fem::test {

// A fresh folder under the build tree; also sets HOME to it (gmsh may write ~/.fltk etc.).
std::filesystem::path scratch_dir(const std::string& name);
std::filesystem::path write_file(const std::filesystem::path& dir, const std::string& name,
                                 const std::string& text);

}  // namespace partita::fem::test
