#pragma once
// Convergence measures of one coupling iteration, per exchanged field.
//   relative:  |x_new - x_old|_2 / |x_new|_2 <= limit   (|x_new| = 0: falls back to absolute)
//   absolute:  |x_new - x_old|_2 <= limit
// For the iterated field x_old is the input x~ of the fixed-point map and x_new = H(x~); for the
// other fields x_old is the previous iteration's value. A field with no previous value (first
// iteration of a window, non-iterated field) cannot have converged.
#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "coupler/config/case_spec.hpp"

namespace partita::coupler {

struct FieldResidual {
  std::string field;
  double absolute = 0;  // |x_new - x_old|
  double relative = 0;  // |x_new - x_old| / |x_new|
  bool converged = false;
};

class ConvergenceMonitor {
 public:
  explicit ConvergenceMonitor(std::vector<ConvergenceSpec> measures);
  // Evaluates every measure; a field missing from `old_values` counts as not converged.
  std::vector<FieldResidual> measure(const std::map<std::string, Eigen::VectorXd>& new_values,
                                     const std::map<std::string, Eigen::VectorXd>& old_values) const;
  static bool all_converged(const std::vector<FieldResidual>& r);
  const std::vector<ConvergenceSpec>& measures() const { return measures_; }

 private:
  std::vector<ConvergenceSpec> measures_;
};

}  // namespace partita::coupler
