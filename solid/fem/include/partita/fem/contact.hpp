#pragma once
// Frictionless contact: a body against a rigid surface (plane, cylinder / circle), and two
// boundary groups against each other (2D: a slave curve's quadrature points projected on a
// master curve's segments). Penalty, or augmented Lagrange with Uzawa updates.
//
// Call order (case_setup.cpp does this for the `[[contact]]` tables):
//   auto c = make_rigid_contact(model, "bottom", make_rigid_plane(X0, n), options);
//   model.add_contact(c);          // before finalize: the pair's couplings enter the pattern
//   model.finalize();              // calls c->bind(model)
//   model.assemble(u, f, &K);      // adds every contact's force and tangent
//   c->update_multipliers(u);      // augmented Lagrange: after a converged Newton solve whose
//                                  // penetration (summary) is above the tolerance, then solve
//                                  again
//
// Gauss-point-to-surface (Wriggers, Computational Contact Mechanics, 2nd ed., sec. 9.1 and
// 9.5): the contact is integrated over the reference facets of the contacting group with a
// Gauss rule, not lumped at the nodes. At each point the normal gap g(x) (m; > 0 apart, < 0
// penetrating) of its current position x = X + u gives the contact pressure (Pa, per reference
// area)
//   p = max(0, lambda - eps g)                        (penalty: lambda = 0),
// the potential  Pi_c = sum_q w_q dA_q <lambda - eps g>^2 / (2 eps),  its gradient (into f, as a
// resisting force like f_int)  -sum_q w_q dA_q p dg/du,  and its Hessian (into K)
//   sum_q w_q dA_q [eps dg/du dg/du^T - p d2g/du2]   where p > 0 (also at p = 0 with g = 0, so
//                                                   that bodies just touching have stiffness).
// The tangent is symmetric (the Hessian of Pi_c). The pressure acts on the reference area: the
// contact is a potential then, and the difference to the current area is of the order of the
// tangential strain of the surface.
// Augmented Lagrange (Uzawa; Simo & Laursen, Comput. Struct. 42 (1992) 97,
// doi:10.1016/0045-7949(92)90540-G): after Newton converges, lambda <- p at every point; repeated
// until the largest penetration is below `tolerance`. lambda then approaches the true contact
// pressure and the answer no longer depends on eps (only the number of updates does).
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "partita/fem/model.hpp"

namespace partita::fem {

enum class ContactMethod { penalty, augmented_lagrange };

struct ContactOptions {
  double penalty = 0.0;  // eps, Pa/m (pressure per penetration)
  ContactMethod method = ContactMethod::penalty;
  double tolerance = 0.0;  // m: augmented Lagrange stops when every penetration is below it
  int max_updates = 50;    // Uzawa updates per load step
  // surface pair: slave facets and master segments closer than this in the reference
  // configuration may touch (their DOF pairs enter the tangent's pattern), m.
  double search_distance = 0.0;
  std::string name;  // for messages: "[[contact]] 2 (rigid-plane on `bottom`)"
};

// The signed distance of a rigid surface, positive on the body's side:
//   g(x), n = dg/dx (unit), H = d2g/dx2 (3x3; 2D uses the upper 2x2).
class RigidSurface {
 public:
  virtual ~RigidSurface() = default;
  virtual void gap(const Eigen::Vector3d& x, double& g, Eigen::Vector3d& n,
                   Eigen::Matrix3d& H) const = 0;
};
// The plane through `point` with unit normal `normal` pointing to the body (normalized here).
std::unique_ptr<RigidSurface> make_rigid_plane(const Eigen::Vector3d& point,
                                               const Eigen::Vector3d& normal);
// A cylinder of `radius` (m) about the line through `point` along `axis` (3D; in 2D the axis is
// z: a circle about `point`). outside = true: the body is outside the cylinder (a roller);
// false: inside (a tube around the body).
std::unique_ptr<RigidSurface> make_rigid_cylinder(const Eigen::Vector3d& point,
                                                  const Eigen::Vector3d& axis, double radius,
                                                  bool outside);

// One contact point's state (reference position, current position, gap, pressure).
struct ContactPoint {
  Eigen::Vector3d X, x;
  double gap = 0.0;       // m
  double pressure = 0.0;  // Pa, per reference area
  double weight = 0.0;    // reference area of the point, m (2D, per unit depth) or m^2
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // direction of the pressure on the slave
};

struct ContactSummary {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // on the (slave) body, N (N/m in 2D)
  double max_penetration = 0.0;                     // m, >= 0
  int active_points = 0;
  int points = 0;
};

class Contact {
 public:
  explicit Contact(ContactOptions options);
  virtual ~Contact() = default;
  const ContactOptions& options() const { return options_; }
  // Before Model::finalize: DOF lists whose every pair must be in the tangent's pattern.
  virtual std::vector<std::vector<int>> couplings(const Model& model) const = 0;
  // In Model::finalize, after the pattern is built: free indices, slots.
  virtual void bind(const Model& model) = 0;
  // Adds the contact force (resisting, like f_int; all DOFs) to f and its tangent to K (the
  // model's pattern over the free DOFs).
  virtual void add(const Eigen::VectorXd& u, Eigen::VectorXd& f, SparseMatrix* K) const = 0;
  // The points at state u.
  virtual std::vector<ContactPoint> points(const Eigen::VectorXd& u) const = 0;
  ContactSummary summary(const Eigen::VectorXd& u) const;
  // Augmented Lagrange: lambda <- max(0, lambda - eps g) at every point; returns the largest
  // penetration (m) at u, measured before the update.
  double update_multipliers(const Eigen::VectorXd& u);
  // The multipliers (Pa), to restore them when a load step is cut back.
  const std::vector<double>& multipliers() const { return lambda_; }
  void set_multipliers(std::vector<double> lambda) { lambda_ = std::move(lambda); }

 protected:
  ContactOptions options_;
  std::vector<double> lambda_;  // per contact point (Pa), 0 for the penalty method
};

// The facets of boundary group `group` (a curve in 2D, a surface in 3D) against `surface`.
std::shared_ptr<Contact> make_rigid_contact(const Model& model, const std::string& group,
                                            std::shared_ptr<const RigidSurface> surface,
                                            ContactOptions options);
// 2D: the slave curve's quadrature points against the master curve's segments (node-to-segment
// with the slave integrated, Wriggers sec. 9.5). The groups may lie on one body or two.
std::shared_ptr<Contact> make_surface_contact(const Model& model, const std::string& slave,
                                              const std::string& master, ContactOptions options);

// Default penalty: scale * E / h, E the largest small-strain Young's modulus of the regions, h
// the mean facet size of the groups (m; 2D facet length, 3D sqrt of the facet area).
double mean_facet_size(const Mesh& mesh, const std::string& group);

}  // namespace partita::fem
