#pragma once
// Reaction force and moment per Dirichlet group: what the supports exert on the body.
//
// At the prescribed DOFs the discrete balance is not imposed, so its residual there is the
// support force: R = f_int(u, v) + M a - f_ext (static: a = 0; f_int includes the follower
// pressure, f_ext the dead loads at the load factor). Per group
//   F = sum_p R_p,   M = sum_p (x_p - x_0) x R_p,   x_p = X_p + u_p (current positions),
// over the group's nodes, x_0 the moment point (m). In 2D F = (F_x, F_y) per unit depth (N/m)
// and M = M_z (N m/m). A DOF fixed by several groups counts for the last of them (the one whose
// value holds, Model::constrain), so the groups' forces add up to the total support force once.
// In a static equilibrium sum_groups F = -sum(f_ext) (global equilibrium; tested).
//
// Usage: Reactions r(model, {{"clamp", {true, true, true}}}, {0, 0, 0});
//        auto values = r.evaluate(f_int - f_ext (+ M a), u);
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "partita/fem/model.hpp"

namespace partita::fem {

struct DirichletGroup {
  std::string group;
  std::array<bool, 3> components{true, true, true};
};

struct Reaction {
  std::string group;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N (2D: N/m, z = 0)
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // N m about the point (2D: only z)
};

class Reactions {
 public:
  Reactions(const Model& model, const std::vector<DirichletGroup>& groups,
            const Eigen::Vector3d& point);
  // residual: f_int + M a - f_ext on all DOFs; u: displacements on all DOFs (m).
  std::vector<Reaction> evaluate(const Eigen::VectorXd& residual, const Eigen::VectorXd& u) const;
  // The static residual f_int(u) - load_factor f_ext at the load factor.
  static Eigen::VectorXd static_residual(const Model& model, const Eigen::VectorXd& u,
                                         const Eigen::VectorXd& f_ext, double load_factor);
  // The dynamic residual f_int(u, v) + M a - f_ext.
  static Eigen::VectorXd dynamic_residual(const Model& model, const Eigen::VectorXd& u,
                                          const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                                          const Eigen::VectorXd& f_ext);
  // CSV header and row: group_Fx,group_Fy[,group_Fz],group_Mz (2D) or group_Mx,My,Mz (3D).
  std::string csv_header() const;
  std::string csv_row(const std::vector<Reaction>& values) const;
  bool empty() const { return groups_.empty(); }

 private:
  struct Owned {
    std::string group;
    std::vector<int> dofs;  // prescribed DOFs this group owns
  };
  const Model& model_;
  std::vector<Owned> groups_;
  Eigen::Vector3d point_;
};

}  // namespace partita::fem
