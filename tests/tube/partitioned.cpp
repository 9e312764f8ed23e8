#include "partitioned.hpp"

#include <cmath>

#include "partita/common/error.hpp"

namespace partita::tube {

double WindowResult::ratio(int first, int last) const {
  return std::pow(
      residuals.at(static_cast<std::size_t>(last)) / residuals.at(static_cast<std::size_t>(first)),
      1.0 / (last - first));
}

WindowResult gauss_seidel_window(TubeFluid& fluid, WallModel& wall, const Eigen::VectorXd& guess,
                                 double dt, const GaussSeidelOptions& o) {
  WindowResult out;
  Eigen::VectorXd a_tilde = guess;
  for (int k = 0; k < o.max_iterations; ++k) {
    try {
      const Eigen::VectorXd p = fluid.solve_window(a_tilde, dt);
      const Eigen::VectorXd a = wall.solve_window(p, dt);
      const Eigen::VectorXd r = a - a_tilde;
      out.area = a_tilde;
      out.pressure = p;
      out.residuals.push_back(r.norm() / a.norm());
      if (out.residuals.back() < o.tolerance) {
        out.converged = true;
        return out;
      }
      a_tilde += o.omega * r;
    } catch (const NumericalError&) {
      out.failed = true;
      return out;
    }
  }
  return out;
}

}  // namespace partita::tube
