#pragma once
// Monolithic reference for the 1D elastic tube: the fluid's discrete equations (fluid.hpp) with
// the tube law A_i = A(p_i) (wall.hpp) substituted, one Newton solve per time step on (v, p).
// The Jacobian is d_x R + d_A R diag(dA/dp), both parts assembled by TubeFluid itself, so the
// partitioned and the monolithic solutions solve exactly the same discrete system.
#include <vector>

#include "partita/tube/fluid.hpp"
#include "partita/tube/wall.hpp"

namespace partita::tube {

class MonolithicTube {
 public:
  MonolithicTube(const FluidOptions& fluid, const TubeLawOptions& wall);
  void step(double dt);  // advances and commits one step; NumericalError if Newton fails
  const TubeFluid::State& state() const { return fluid_.state(); }
  const std::vector<double>& newton_history() const { return history_; }
  const TubeFluid& fluid() const { return fluid_; }
  const TubeLaw& law() const { return law_; }

 private:
  TubeFluid fluid_;
  TubeLaw law_;
  std::vector<double> history_;
};

}  // namespace partita::tube
