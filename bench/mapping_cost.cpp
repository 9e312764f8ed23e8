// Setup and apply cost of the data mappings (coupler/mapping) against the number of interface
// points: 2D curves (a circle sampled at N source and 1.3 N target points, the usual non-matching
// pair), one 3D surface, the Wendland C2 dense/sparse crossover behind kDenseRbfLimit, and the
// flag-sized case of Turek-Hron (solid 136, fluid 296 points) that a coupled run pays per
// iteration. Setup and apply are wall times, medians of repeated samples (apply: bench/timing.hpp)
// of mapping two components.
//
//   bench_mapping_cost [max_points]    (default 10000)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <string>

#include "coupler/mapping/mapping.hpp"
#include "partita/common/error.hpp"
#include "timing.hpp"

using namespace partita::coupler::mapping;

namespace {

PointCloud circle(std::size_t n, double phase) {
  PointCloud c;
  c.dim = 2;
  c.cell_vertices = 2;
  for (std::size_t i = 0; i < n; ++i) {
    const double t =
        phase + 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
    c.coords.insert(c.coords.end(), {0.3 + 0.05 * std::cos(t), 0.2 + 0.05 * std::sin(t)});
    c.cells.insert(c.cells.end(),
                   {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>((i + 1) % n)});
  }
  return c;
}

PointCloud flag(double h, bool segments) {
  const double corner[5][2] = {{0.25, 0.19}, {0.6, 0.19}, {0.6, 0.21}, {0.25, 0.21}, {0.25, 0.19}};
  PointCloud c;
  for (int s = 0; s < 4; ++s) {
    const double len = std::hypot(corner[s + 1][0] - corner[s][0], corner[s + 1][1] - corner[s][1]);
    const int parts = static_cast<int>(std::ceil(len / h - 1e-9));
    for (int k = 0; k < parts; ++k) {
      const double t = static_cast<double>(k) / parts;
      c.coords.push_back(corner[s][0] + t * (corner[s + 1][0] - corner[s][0]));
      c.coords.push_back(corner[s][1] + t * (corner[s + 1][1] - corner[s][1]));
    }
  }
  if (segments) {
    c.cell_vertices = 2;
    const auto n = static_cast<std::uint32_t>(c.points());
    for (std::uint32_t i = 0; i < n; ++i) c.cells.insert(c.cells.end(), {i, (i + 1) % n});
  }
  return c;
}

PointCloud surface(int n, double shift) {
  PointCloud c;
  c.dim = 3;
  c.cell_vertices = 3;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = (i + shift) / n, y = (j + shift) / n;
      c.coords.insert(c.coords.end(), {x, y, 0.2 * std::sin(2 * x) * std::cos(3 * y)});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * (n + 1) + i), b = a + 1,
                 d = a + static_cast<std::uint32_t>(n + 1), e = d + 1;
      c.cells.insert(c.cells.end(), {a, b, e, a, e, d});
    }
  return c;
}

void row(const std::string& what, const PointCloud& from, const PointCloud& to, Options o) {
  std::printf("%-34s %6zu %6zu  ", what.c_str(), from.points(), to.points());
  try {
    // Setup: the median of up to 5 constructions while they take less than 0.5 s in all (one
    // for the large dense cases), so that a busy machine's hiccup is not the number.
    std::vector<double> setups;
    auto m = std::make_unique<Mapping>(from, to, o);
    setups.push_back(m->setup_seconds());
    double total = setups.back();
    while (setups.size() < 5 && total < 0.5) {
      m = std::make_unique<Mapping>(from, to, o);
      setups.push_back(m->setup_seconds());
      total += setups.back();
    }
    std::sort(setups.begin(), setups.end());
    const std::vector<double> in(2 * from.points(), 1.0);
    std::vector<double> out;
    const auto t = partita::bench::time_solves([&] { m->apply(in, 2, out); }, 5);
    std::printf("%10.4f %10.4f %s\n", 1e3 * setups[setups.size() / 2], t.wall_ms,
                m->sparse_solver() ? "sparse" : "");
  } catch (const partita::Error& e) {
    std::printf("refused: %.70s...\n", e.what());
  }
  std::fflush(stdout);
}

Options opt(Method m, Constraint c = Constraint::consistent, RbfSolver s = RbfSolver::automatic) {
  Options o;
  o.method = m;
  o.constraint = c;
  o.solver = s;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t max_points = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 10000;
  std::printf("load average before: %s\n", partita::bench::loadavg().c_str());
  std::printf("%-34s %6s %6s  %10s %10s\n", "case", "from", "to", "setup_ms", "apply_ms");
  for (std::size_t n : {100, 300, 1000, 3000, 10000}) {
    if (n > max_points) break;
    const PointCloud from = circle(n, 0.0), to = circle(n * 13 / 10, 0.1);
    for (Method m : {Method::nearest_neighbor, Method::nearest_projection, Method::rbf_wendland_c2,
                     Method::rbf_thin_plate})
      row("2D " + to_string(m), from, to, opt(m));
  }
  std::printf("-- Wendland C2 dense vs sparse (2D circle, automatic radius)\n");
  for (std::size_t n : {100, 300, 500, 1000, 2000}) {
    const PointCloud from = circle(n, 0.0), to = circle(n * 13 / 10, 0.1);
    row("2D wendland dense", from, to,
        opt(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::dense));
    row("2D wendland sparse", from, to,
        opt(Method::rbf_wendland_c2, Constraint::consistent, RbfSolver::sparse));
  }
  std::printf("-- 3D surface, triangles\n");
  const PointCloud s_from = surface(44, 0.0), s_to = surface(50, 0.3);
  for (Method m : {Method::nearest_neighbor, Method::nearest_projection, Method::rbf_wendland_c2,
                   Method::rbf_thin_plate})
    row("3D " + to_string(m), s_from, s_to, opt(m));
  std::printf("-- flag: solid 0.35/64 m with segments, fluid 2.5e-3 m\n");
  const PointCloud solid = flag(0.35 / 64, true), fluid = flag(2.5e-3, false);
  for (Method m : {Method::nearest_neighbor, Method::nearest_projection, Method::rbf_wendland_c2,
                   Method::rbf_thin_plate}) {
    row("flag disp solid->fluid " + to_string(m), solid, fluid, opt(m));
    row("flag force fluid->solid " + to_string(m), fluid, solid, opt(m, Constraint::conservative));
  }
  std::printf("load average after: %s\n", partita::bench::loadavg().c_str());
}
