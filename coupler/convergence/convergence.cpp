#include "coupler/convergence/convergence.hpp"

#include <limits>

namespace partita::coupler {

ConvergenceMonitor::ConvergenceMonitor(std::vector<ConvergenceSpec> measures)
    : measures_(std::move(measures)) {}

std::vector<FieldResidual> ConvergenceMonitor::measure(
    const std::map<std::string, Eigen::VectorXd>& new_values,
    const std::map<std::string, Eigen::VectorXd>& old_values) const {
  std::vector<FieldResidual> out;
  for (const auto& m : measures_) {
    FieldResidual r{.field = m.field};
    const auto n = new_values.find(m.field);
    const auto o = old_values.find(m.field);
    if (n == new_values.end() || o == old_values.end()) {
      r.absolute = r.relative = std::numeric_limits<double>::infinity();
      out.push_back(r);
      continue;
    }
    r.absolute = (n->second - o->second).norm();
    const double scale = n->second.norm();
    r.relative = scale > 0 ? r.absolute / scale : r.absolute;
    r.converged = (m.kind == ConvergenceKind::Relative ? r.relative : r.absolute) <= m.limit;
    out.push_back(r);
  }
  return out;
}

bool ConvergenceMonitor::all_converged(const std::vector<FieldResidual>& r) {
  for (const auto& f : r) {
    if (!f.converged) return false;
  }
  return true;
}

}  // namespace partita::coupler
