#pragma once
// Helpers shared by the solid FE tests: a scratch folder (gmsh writes into HOME, so HOME points
// there) and writing a .geo file from text.
#include <filesystem>
#include <memory>
#include <string>

#include "partita/fem/material.hpp"
#include "partita/fem/mesh.hpp"

namespace partita::fem::test {

// A 1 m x 0.1 m strip meshed at 0.05 m: region `body`, boundaries `clamp` (x = 0) and `tip`
// (x = 1), the .geo several test files mesh.
inline constexpr const char* kStripGeo = R"(
Point(1) = {0, 0, 0, 0.05}; Point(2) = {1, 0, 0, 0.05}; Point(3) = {1, 0.1, 0, 0.05};
Point(4) = {0, 0.1, 0, 0.05};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Physical Surface("body") = {1};
Physical Curve("clamp") = {4};
Physical Curve("tip") = {2};
)";

// A fresh folder under the build tree; also sets HOME to it (gmsh may write ~/.fltk etc.).
std::filesystem::path scratch_dir(const std::string& name);
std::filesystem::path write_file(const std::filesystem::path& dir, const std::string& name,
                                 const std::string& text);
std::string read_file(const std::filesystem::path& file);

// One quad4 element, 1 m x 0.1 m: groups "body" (the element), "clamp" (the edge X = 0) and
// "all" (every node). Clamped in x on "clamp" and held in y on "all", its two free DOFs (u_x
// at X = 1, DOFs 2 and 4) move together as one mode with an exact solution (test_dynamics.cpp,
// test_ida.cpp).
Mesh bar_mesh();

// The materials by index (0 linear elastic, 1 St. Venant-Kirchhoff, 2 unsplit neo-Hookean,
// 3 unsplit Mooney-Rivlin with c1 = 0.3 mu, c2 = 0.2 mu, 4 split neo-Hookean, 5 split
// Mooney-Rivlin with C10 = 0.3 mu, C01 = 0.2 mu; the split ones with K = lambda + 2 mu / 3),
// from Young's modulus E [Pa] and nu = 0.4.
inline constexpr int kNumMaterials = 6;
std::unique_ptr<Material> material_by_index(int i, double young_modulus);

}  // namespace partita::fem::test
