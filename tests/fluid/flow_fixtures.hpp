#pragma once
// Flows with closed forms shared by the ns2d tests: the periodic box, the Taylor-Green vortex,
// and the observed order of three solutions on one grid with steps dt, dt/2, dt/4.
#include <cmath>
#include <vector>

#include "partita/ns2d/solver.hpp"

namespace partita::test {

inline ns2d::BoundaryConditions periodic_box() {
  ns2d::BoundaryConditions bc;
  bc.kind = {ns2d::BoundaryKind::periodic, ns2d::BoundaryKind::periodic,
             ns2d::BoundaryKind::periodic, ns2d::BoundaryKind::periodic};
  return bc;
}

// Taylor-Green vortex on [0, 2 pi]^2, decay F(t) = exp(-2 nu t):
//   u = sin x cos y F, v = -cos x sin y F, p = (cos 2x + cos 2y) F^2 / 4.
struct TaylorGreen {
  double nu;
  double f(double t) const { return std::exp(-2.0 * nu * t); }
  double u(double x, double y, double t) const { return std::sin(x) * std::cos(y) * f(t); }
  double v(double x, double y, double t) const { return -std::cos(x) * std::sin(y) * f(t); }
  double p(double x, double y, double t) const {
    return 0.25 * (std::cos(2 * x) + std::cos(2 * y)) * f(t) * f(t);
  }
};

// Self-convergence (the spatial error cancels in the differences of solutions on one grid):
// d1 = |u_dt - u_dt/2|, d2 = |u_dt/2 - u_dt/4| (max norms), order log2(d1/d2).
struct SelfConvergence {
  double d1, d2, order;
};
inline SelfConvergence self_convergence(const std::vector<ns2d::Vec>& sol) {
  const double d1 = (sol[0] - sol[1]).cwiseAbs().maxCoeff();
  const double d2 = (sol[1] - sol[2]).cwiseAbs().maxCoeff();
  return {d1, d2, std::log2(d1 / d2)};
}

}  // namespace partita::test
