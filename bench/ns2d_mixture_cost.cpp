// Cost of the mixture density (semi-implicit IFEM) in partita-fluid2d against the constant-
// density step: prints CPU ms per step (the machine is shared) for a lid-driven box with a heavy disk (volume points
// on a lattice at spacing h, rho_s/rho_f = 100), for
//   constant density | mixture, Dodd-Ferrante | mixture, variable-coefficient pressure,
// each with the density fixed and with set_solid called every `window` steps (the solid moved:
// numeric refactorization of both Helmholtz systems, and of D R^-1 G in the variable mode).
// Usage: bench_ns2d_mixture_cost N [steps] [window]   (N x N cells; BENCHMARKS.md)
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "partita/ns2d/solver.hpp"

using namespace partita::ns2d;

namespace {
LagrangianPoints disk(const Grid& g, double cx, double cy, double r) {
  LagrangianPoints p;
  for (int j = 0; j < g.ny(); ++j) {
    for (int i = 0; i < g.nx(); ++i) {
      if (std::hypot(g.xc(i) - cx, g.yc(j) - cy) >= r) continue;
      p.x.push_back(g.xc(i));
      p.y.push_back(g.yc(j));
      p.dv.push_back(g.dx() * g.dy());
    }
  }
  return p;
}

double run(int n, int steps, int mode, int window, double& factor_s, long& refactors,
           MixtureHelmholtz helm, int& iterations) {
  BoundaryConditions bc;
  bc.wall_speed = {0.0, 0.0, 0.0, 1.0};
  Solver s(MacLayout(Grid::uniform(n, n, 0.0, 0.0, 1.0, 1.0), bc), 1e-3);
  const Grid& g = s.layout().grid();
  if (mode > 0) {
    s.set_mixture_pressure(mode == 1 ? MixturePressure::constant_coefficient
                                     : MixturePressure::variable_coefficient);
    s.set_mixture_helmholtz(helm);
    s.set_solid(disk(g, 0.5, 0.5, 0.2), DeltaKernel::roma3, 1.0, 100.0);
  }
  const double dt = 0.5 / n;  // Courant number <= 0.5 with the lid speed 1
  s.step(dt);                 // factorizations
  const std::clock_t c0 = std::clock();
  for (int k = 1; k <= steps; ++k) {
    if (mode > 0 && window > 0 && k % window == 0) {
      s.set_solid(disk(g, 0.5 + 0.01 * std::sin(0.1 * k), 0.5, 0.2), DeltaKernel::roma3, 1.0,
                  100.0);
    }
    s.step(dt);
    iterations = std::max(iterations, std::max(s.helmholtz_iterations()[0], s.helmholtz_iterations()[1]));
  }
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  factor_s = s.times().factorize;
  refactors = s.times().refactorizations;
  return 1e3 * cpu / steps;
}
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 256;
  const int steps = argc > 2 ? std::atoi(argv[2]) : 40;
  const int window = argc > 3 ? std::atoi(argv[3]) : 1;
  const char* names[] = {"constant density", "mixture, Dodd-Ferrante", "mixture, variable-coeff."};
  std::printf("%d x %d cells, %d steps, nu dt/h^2 = %.3f; CPU ms/step with the density fixed | "
              "set_solid every %d step(s) (refactorizations, factorize s, max CG iterations)\n",
              n, n, steps, 1e-3 * 0.5 * n, window);
  for (int mode = 0; mode < 3; ++mode) {
    for (const auto helm : {MixtureHelmholtz::jacobi_cg, MixtureHelmholtz::refactorize}) {
      double f0 = 0.0, f1 = 0.0;
      long r0 = 0, r1 = 0;
      int it0 = 0, it1 = 0;
      const double fixed = run(n, steps, mode, 0, f0, r0, helm, it0);
      if (mode == 0) {
        std::printf("%-26s %8.2f ms\n", names[mode], fixed);
        break;
      }
      const double moving = run(n, steps, mode, window, f1, r1, helm, it1);
      std::printf("%-26s %-12s %8.2f ms | %8.2f ms (%ld, %.3f s, %d)\n", names[mode],
                  helm == MixtureHelmholtz::jacobi_cg ? "jacobi-cg" : "refactorize", fixed,
                  moving, r1, f1, it1);
    }
  }
  return 0;
}
