#pragma once
// In-process block Gauss-Seidel (Dirichlet-Neumann) on one time window of the 1D tube, calling
// the fluid and wall libraries directly (no coupler):
//   a~_0 = guess;  k = 0,1,...:  p_k = F(a~_k),  a_k = S(p_k),  r_k = a_k - a~_k,
//   a~_{k+1} = a~_k + omega r_k
// F = fluid (area -> pressure), S = wall (pressure -> area). Nothing is committed.
#include <Eigen/Dense>
#include <vector>

#include "partita/tube/fluid.hpp"
#include "partita/tube/wall.hpp"

namespace partita::tube {

struct GaussSeidelOptions {
  double omega = 1.0;
  double tolerance = 1e-10;  // on ||r_k||_2 / ||a_k||_2; 0 runs max_iterations
  int max_iterations = 100;
};

struct WindowResult {
  bool converged = false;
  bool failed = false;            // a participant threw NumericalError (the iteration blew up)
  std::vector<double> residuals;  // ||r_k||_2 / ||a_k||_2
  Eigen::VectorXd area;           // last a~ handed to the fluid
  Eigen::VectorXd pressure;       // its pressure
  int iterations() const { return static_cast<int>(residuals.size()); }
  // Mean contraction ratio (r_last / r_first)^(1/(last-first)) over residuals[first..last].
  double ratio(int first, int last) const;
};

WindowResult gauss_seidel_window(TubeFluid& fluid, WallModel& wall, const Eigen::VectorXd& guess,
                                 double dt, const GaussSeidelOptions& options);

}  // namespace partita::tube
