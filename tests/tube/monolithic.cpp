#include "monolithic.hpp"

#include <cmath>

#include "partita/common/error.hpp"
#include "partita/tube/banded_lu.hpp"

namespace partita::tube {

MonolithicTube::MonolithicTube(const FluidOptions& fluid, const TubeLawOptions& wall)
    : fluid_(fluid), law_(wall, fluid.cells) {}

void MonolithicTube::step(double dt) {
  const int n = fluid_.cells();
  const TubeFluid::State& old = fluid_.state();
  Eigen::VectorXd x = fluid_.pack(old.velocity, old.pressure);
  Eigen::VectorXd area(n), r;
  SparseMatrix jx, ja;
  BandedLU lu;
  const std::vector<int> order = fluid_.band_ordering();
  history_.clear();
  for (int it = 0;; ++it) {
    // A_i = A(p_i); chain rule dR/dp_i += dR/dA_i dA/dp_i.
    std::vector<Eigen::Triplet<double>> chain;
    for (int i = 0; i < n; ++i) {
      const double p = x[fluid_.pressure_index(i)];
      area[i] = law_.area_of(p, i);
      chain.emplace_back(i, fluid_.pressure_index(i), law_.slope_of(p, i));
    }
    fluid_.assemble(area, x, dt, r, &jx, &ja);
    const double norm = fluid_.residual_norm(r, area, x, dt);
    history_.push_back(norm);
    if (!std::isfinite(norm)) throw NumericalError("monolithic tube: non-finite residual");
    if (norm <= fluid_.options().newton_tolerance) break;
    if (it == fluid_.options().newton_max_iterations) {
      throw NumericalError("monolithic tube: Newton did not converge in " + std::to_string(it) +
                           " iterations");
    }
    SparseMatrix s(n, 2 * n + 1);
    s.setFromTriplets(chain.begin(), chain.end());
    const SparseMatrix jac = jx + ja * s;
    if (!lu.factorize(jac, order)) throw NumericalError("monolithic tube: singular Jacobian");
    x -= lu.solve(r);
  }
  TubeFluid::State next;
  next.time = old.time + dt;
  next.area = area;
  next.velocity = x.head(n + 1);
  next.pressure = x.tail(n);
  next.outlet_pressure = fluid_.outlet_pressure(x[n]);
  fluid_.restore(next);
}

}  // namespace partita::tube
