// Cost of a moving sharp body on a Turek-Hron-sized grid (docs/fluid_ns2d.md, "Moving sharp
// bodies"): the channel 2.5 m x 0.41 m at h = 0.41/ny (ny = 164: 1000 x 164 cells), nu = 1e-3,
// parabolic inflow of mean 1 m/s, the cylinder (D = 0.1 m) with its 0.35 m x 0.02 m flag, the
// flag bent as y = A (s/L)^2 sin(2 pi f t) (A = 0.08 m, f = 3 Hz: tip speed up to 1.5 m/s),
// dt = 1e-4 s, 10 steps of warm-up from t = 0.07 s. Per mode: the wall and CPU time per step of the
// solver and of the move (its classification, masks and factorizations), how many moves changed the
// forced set, and the mean force over the measured steps from the momentum balance and from the
// stress traction (the traction's cost is in neither time). Modes: masked + numeric
// refactorization, masked + full factorization, whole grid (Fadlun) with CHOLMOD and with the FFT
// pressure solver, and the fixed body as the baseline. Usage: bench_ns2d_moving_sharp [ny] [steps]
// (BENCHMARKS.md, "Moving sharp bodies")
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include "partita/ns2d/solver.hpp"
#include "timing.hpp"

using namespace partita::ns2d;
using namespace partita::bench;

namespace {

struct Flag {
  std::vector<std::array<double, 2>> base;
  double root = 0.2 + 0.05 * std::cos(std::asin(0.01 / 0.05)), length = 0.0;
  // Outline and vertex velocities at time t.
  void at(double t, std::vector<std::array<double, 2>>& o,
          std::vector<std::array<double, 2>>& v) const {
    const double a = 0.08, w = 2.0 * std::numbers::pi * 3.0;
    o = base;
    v.assign(base.size(), {0.0, 0.0});
    for (std::size_t k = 0; k < base.size(); ++k) {
      const double s = std::max(0.0, base[k][0] - root) / length;
      o[k][1] += a * s * s * std::sin(w * t);
      v[k][1] = a * s * s * w * std::cos(w * t);
    }
  }
};

void run(const char* name, int ny, int steps, bool moving, SharpProjection proj,
         SharpRefactorization refac, PressureMethod pm) {
  const double h = 0.41 / ny;
  const int nx = static_cast<int>(std::lround(2.5 / h));
  BoundaryConditions bc;
  bc.kind = {BoundaryKind::inflow, BoundaryKind::outflow, BoundaryKind::wall, BoundaryKind::wall};
  bc.inflow = parabolic_inflow(1.0, 0.0, 0.41, 0.0);
  Solver s(MacLayout(Grid::uniform(nx, ny, 0.0, 0.0, 2.5, 0.41), bc), 1e-3, pm);
  s.set_initial([](double, double y) { return 6.0 * y * (0.41 - y) / (0.41 * 0.41); },
                [](double, double) { return 0.0; });
  Flag flag;
  // The flag's long edges subdivided every h/4, so that it bends.
  for (const auto& p : [&] {
         auto o = cylinder_flag_outline(0.2, 0.2, 0.05, 0.35, 0.02, 0.25 * h);
         std::vector<std::array<double, 2>> fine;
         for (std::size_t k = 0; k < o.size(); ++k) {
           const auto& a = o[k];
           const auto& b = o[(k + 1) % o.size()];
           const int m = std::max(
               1, static_cast<int>(std::ceil(std::hypot(b[0] - a[0], b[1] - a[1]) / (0.25 * h))));
           for (int i = 0; i < m; ++i) {
             fine.push_back({a[0] + (b[0] - a[0]) * i / m, a[1] + (b[1] - a[1]) * i / m});
           }
         }
         return fine;
       }()) {
    flag.base.push_back(p);
  }
  flag.length = 0.6 - flag.root;
  s.set_sharp_projection(proj);
  s.set_sharp_refactorization(refac);
  // Added where it is at the start (t0 = 0.07 s), so the first move is one step's motion.
  std::vector<std::array<double, 2>> o, v;
  const double t0 = 0.07;
  flag.at(t0, o, v);
  const auto t_add = std::chrono::steady_clock::now();
  s.add_sharp_body(moving ? o : flag.base, true);
  const double add_s = seconds_since(t_add);
  const double dt = 1e-4;
  double move_wall = 0.0, move_cpu = 0.0, step_wall = 0.0, step_cpu = 0.0;
  const int warm = 10;
  double balance[2] = {0.0, 0.0}, traction[2] = {0.0, 0.0};  // N/m, rho = 1000, means
  double cpu_with = 0.0, cpu_without = 0.0;  // CPU of moves with and without a factorization
  int n_with = 0, n_without = 0;
  for (int k = 1; k <= warm + steps; ++k) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    // From mid-swing (the flag is at its fastest at t = 1/12 s).
    const long f0 = s.sharp_move_stats().analyses + s.sharp_move_stats().refactorizations;
    if (moving) {
      flag.at(t0 + k * dt, o, v);
      s.move_sharp_body(0, o, v);
    }
    const double w1 = seconds_since(w0), c1 = cpu_now();
    const bool factorized =
        s.sharp_move_stats().analyses + s.sharp_move_stats().refactorizations > f0;
    if (k > warm && moving) {
      (factorized ? cpu_with : cpu_without) += c1 - c0;
      (factorized ? n_with : n_without) += 1;
    }
    s.step(dt);
    if (k > warm) {
      move_wall += w1;
      move_cpu += c1 - c0;
      step_wall += seconds_since(w0) - w1;
      step_cpu += cpu_now() - c1;
      const auto f = s.body_force(1000.0);
      const auto tr = s.sharp_traction(0, 1000.0).total;
      for (int d = 0; d < 2; ++d) {
        balance[d] += f[static_cast<std::size_t>(d)] / steps;
        traction[d] += tr[static_cast<std::size_t>(d)] / steps;
      }
    }
  }
  const auto& st = s.sharp_move_stats();
  std::printf(
      "%-34s %4d x %3d: add %.2f s | per step: solver %.1f ms wall %.1f cpu, move %.1f ms "
      "wall %.1f cpu | moves %ld: %ld analyses + %ld refactorizations, %.1f ms each | "
      "classify %.1f, masks %.1f ms per move | fresh faces %.1f per move | slip %.3e\n",
      name, nx, ny, add_s, 1e3 * step_wall / steps, 1e3 * step_cpu / steps, 1e3 * move_wall / steps,
      1e3 * move_cpu / steps, st.moves, st.analyses, st.refactorizations,
      1e3 * st.factorize_seconds / std::max(1L, st.analyses + st.refactorizations),
      1e3 * st.classify_seconds / std::max(1L, st.moves),
      1e3 * st.mask_seconds / std::max(1L, st.moves),
      static_cast<double>(st.fresh_faces) / std::max(1L, st.moves), s.max_slip());
  std::printf(
      "    mean force (rho = 1000 kg/m^3): momentum balance (%.2f, %.2f) N/m, stress "
      "traction (%.2f, %.2f) N/m\n",
      balance[0], balance[1], traction[0], traction[1]);
  if (moving) {
    std::printf("    CPU per move: %.1f ms with a factorization (%d moves), %.1f ms without (%d)\n",
                1e3 * cpu_with / std::max(1, n_with), n_with,
                1e3 * cpu_without / std::max(1, n_without), n_without);
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const int ny = argc > 1 ? std::atoi(argv[1]) : 164;
  const int steps = argc > 2 ? std::atoi(argv[2]) : 10;
  std::printf("load average: %s\n", loadavg().c_str());
  run("fixed body (masked)", ny, steps, false, SharpProjection::masked,
      SharpRefactorization::numeric, PressureMethod::cholmod);
  run("moving, masked, numeric refactor", ny, steps, true, SharpProjection::masked,
      SharpRefactorization::numeric, PressureMethod::cholmod);
  run("moving, masked, full factorization", ny, steps, true, SharpProjection::masked,
      SharpRefactorization::full, PressureMethod::cholmod);
  run("moving, whole grid, CHOLMOD", ny, steps, true, SharpProjection::whole_grid,
      SharpRefactorization::numeric, PressureMethod::cholmod);
  run("moving, whole grid, FFT", ny, steps, true, SharpProjection::whole_grid,
      SharpRefactorization::numeric, PressureMethod::fft);
  return 0;
}
