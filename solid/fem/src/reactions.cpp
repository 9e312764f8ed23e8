#include "partita/fem/reactions.hpp"

#include <Eigen/Geometry>
#include <sstream>

#include "partita/common/error.hpp"

namespace partita::fem {

Reactions::Reactions(const Model& model, const std::vector<DirichletGroup>& groups,
                     const Eigen::Vector3d& point)
    : model_(model), point_(point) {
  const int d = model.dim();
  // The last group fixing a DOF owns it (its value is the one Model::constrain kept).
  std::vector<int> owner(model.num_dofs(), -1);
  for (std::size_t g = 0; g < groups.size(); ++g)
    for (std::size_t n : model.mesh().group(groups[g].group).nodes)
      for (int c = 0; c < d; ++c)
        if (groups[g].components[static_cast<std::size_t>(c)])
          owner[n * static_cast<std::size_t>(d) + static_cast<std::size_t>(c)] =
              static_cast<int>(g);
  groups_.resize(groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) groups_[g].group = groups[g].group;
  for (std::size_t i = 0; i < owner.size(); ++i)
    if (owner[i] >= 0)
      groups_[static_cast<std::size_t>(owner[i])].dofs.push_back(static_cast<int>(i));
}

std::vector<Reaction> Reactions::evaluate(const Eigen::VectorXd& r,
                                          const Eigen::VectorXd& u) const {
  const int d = model_.dim();
  if (r.size() != static_cast<Eigen::Index>(model_.num_dofs()) || u.size() != r.size())
    throw Error("internal: Reactions::evaluate needs all " + std::to_string(model_.num_dofs()) +
                " DOFs");
  std::vector<Reaction> out;
  for (const Owned& g : groups_) {
    Reaction rc;
    rc.group = g.group;
    for (int dof : g.dofs) {
      const std::size_t node = static_cast<std::size_t>(dof / d);
      const int c = dof % d;
      Eigen::Vector3d x = Eigen::Vector3d::Zero(), f = Eigen::Vector3d::Zero();
      for (int k = 0; k < d; ++k)
        x(k) = model_.mesh().nodes[node][static_cast<std::size_t>(k)] +
               u(static_cast<Eigen::Index>(node) * d + k);
      f(c) = r(dof);
      rc.force += f;
      const Eigen::Vector3d arm = x - point_;
      rc.moment += arm.cross(f);
    }
    out.push_back(rc);
  }
  return out;
}

Eigen::VectorXd Reactions::static_residual(const Model& model, const Eigen::VectorXd& u,
                                           const Eigen::VectorXd& f_ext, double load_factor) {
  Eigen::VectorXd f_int;
  model.assemble(u, f_int, nullptr, load_factor);
  return f_int - load_factor * f_ext;
}

Eigen::VectorXd Reactions::dynamic_residual(const Model& model, const Eigen::VectorXd& u,
                                            const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                                            const Eigen::VectorXd& f_ext) {
  Eigen::VectorXd f_int;
  model.assemble(u, f_int, nullptr, 1.0, model.viscous() ? &v : nullptr);
  return f_int + model.mass_action(a) - f_ext;
}

std::string Reactions::csv_header() const {
  std::ostringstream os;
  const bool three = model_.dim() == 3;
  for (const Owned& g : groups_) {
    os << "," << g.group << "_Fx," << g.group << "_Fy";
    if (three) os << "," << g.group << "_Fz," << g.group << "_Mx," << g.group << "_My";
    os << "," << g.group << "_Mz";
  }
  return os.str();
}

std::string Reactions::csv_row(const std::vector<Reaction>& values) const {
  std::ostringstream os;
  os.precision(12);
  const bool three = model_.dim() == 3;
  for (const Reaction& r : values) {
    os << "," << r.force(0) << "," << r.force(1);
    if (three) os << "," << r.force(2) << "," << r.moment(0) << "," << r.moment(1);
    os << "," << r.moment(2);
  }
  return os.str();
}

}  // namespace partita::fem
