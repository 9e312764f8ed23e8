#pragma once
// The discrete solid: mesh, materials per physical group, Dirichlet constraints, assembly.
//
// Call order:
//   Model m(std::move(mesh));
//   m.add_region("flag", material, density);        // every body group, materials per group
//   m.constrain("clamp", {true, true, false}, {0, 0, 0});
//   m.finalize();                                   // numbers free DOFs, builds the pattern
//   m.assemble(u, f_int, &K_ff);                    // as often as needed
//
// DOFs: dof = dim * node + component. Dirichlet conditions are imposed by elimination: the
// prescribed DOFs are not unknowns, the tangent is assembled only over free DOFs (K_ff), and
// the prescribed values enter through u. K_ff keeps one sparsity pattern for the whole run, so
// the sparse direct solver analyses it once.
//
// What depends on the reference configuration only is computed once in finalize() (the mesh
// does not change after construction): per element its DOFs, its slots in the pattern and its
// shape-function gradients and dV at the quadrature points; per boundary curve (2D) its facets'
// DOFs, slots and shape functions for follower tractions. A matrix handed to assemble() that
// already has the pattern (the previous iteration's) keeps its storage; only its values are
// refilled.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "partita/fem/kernel.hpp"
#include "partita/fem/material.hpp"
#include "partita/fem/mesh.hpp"

namespace partita::fem {

class Contact;  // contact.hpp

using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major, int indices

// Same size and the same stored entries (compressed, same row indices per column): matrices
// whose values can be combined entry by entry.
bool same_pattern(const SparseMatrix& a, const SparseMatrix& b);

class Model {
 public:
  explicit Model(Mesh mesh);

  // Elements of `group` (of the mesh's dimension) take this material; density in kg/m^3.
  // viscosity: Kelvin-Voigt eta (Pa s), 0 for none (see kernel.hpp).
  void add_region(const std::string& group, std::shared_ptr<const Material> material,
                  double density, double viscosity = 0.0);
  // Fixes the selected components of every node of `group` to `value` (m) times the load factor.
  void constrain(const std::string& group, std::array<bool, 3> components,
                 std::array<double, 3> value);
  // The same with a prescribed displacement field u_bar(X) (m) at the reference positions.
  using Field = std::function<std::array<double, 3>(const std::array<double, 3>& X)>;
  void constrain(const std::string& group, std::array<bool, 3> components, const Field& value);
  // Follower pressure p (Pa) on a boundary group (2D): traction -p n on the current boundary,
  // n the outward normal (the side away from the adjacent body element). Scaled by the load
  // factor. Makes the tangent unsymmetric (symmetric() = false: use LU).
  void add_follower_pressure(const std::string& group, double pressure);
  // A contact pair or rigid-surface contact (contact.hpp), before finalize: its couplings enter
  // the pattern, and assemble() adds its force and tangent. With a contact the rigid-body check
  // of finalize is left out (the contact may hold the body; a mode it does not hold is a
  // singular matrix at the first solve).
  void add_contact(std::shared_ptr<Contact> contact);
  const std::vector<std::shared_ptr<Contact>>& contacts() const { return contacts_; }
  // Symmetric tangent: no follower pressure and (with velocities) no viscosity.
  bool symmetric() const { return pressures_.empty() && !viscous_; }
  bool has_follower_pressure() const { return !pressures_.empty(); }
  bool viscous() const { return viscous_; }
  // Throws NumericalError when the constraints leave a rigid-body mode (a free body: no
  // constraint at all), unless `rigid_modes` allows them: a dynamic analysis, whose Newton
  // matrix c M + K is regular with a positive mass, and an immersed solid (IFEM), which moves
  // with the fluid's velocities and never solves with K_ff alone.
  enum class RigidModes { must_be_restrained, allowed };
  void finalize(RigidModes rigid_modes = RigidModes::must_be_restrained);
  // After finalize: some rigid-body mode is not held by the Dirichlet conditions.
  bool rigid_modes_free() const { return rigid_mode_ >= 0; }

  const Mesh& mesh() const { return mesh_; }
  const std::vector<std::shared_ptr<const Material>>& materials() const { return materials_; }
  int dim() const { return mesh_.dim; }
  std::size_t num_dofs() const { return mesh_.nodes.size() * static_cast<std::size_t>(dim()); }
  std::size_t num_free() const { return num_free_; }
  std::size_t num_elements() const { return elements_.size(); }
  // free_index()[dof] = index among free DOFs, or -1 when prescribed (or not in any element).
  const std::vector<int>& free_index() const { return free_; }
  // Prescribed final displacements on all DOFs (0 where free).
  const Eigen::VectorXd& prescribed() const { return prescribed_; }
  const std::vector<bool>& is_prescribed() const { return fixed_; }

  // The deformation-dependent forces f_int(u) - load_factor f_pressure(u) (all DOFs, N/m in
  // 2D) and, when K is given, their tangent over the free DOFs.
  // With `velocity` (all DOFs, m/s) the Kelvin-Voigt stresses are included; dv_du is the
  // integrator's d v / d u for the tangent (1/s).
  void assemble(const Eigen::VectorXd& u, Eigen::VectorXd& f_int, SparseMatrix* K,
                double load_factor = 1.0, const Eigen::VectorXd* velocity = nullptr,
                double dv_du = 0.0) const;
  // Dead body force (rho0 - density_offset) * g (g in m/s^2) on every region, all DOFs
  // (density_offset = rho_f gives IFEM's buoyancy-corrected body term).
  Eigen::VectorXd gravity_load(const Eigen::Vector3d& g, double density_offset = 0.0) const;
  // Consistent-mass action over all DOFs, sum_e (rho_e - density_offset) int N N dV a (N/m in
  // 2D), prescribed DOFs included: the inertia term of IFEM's interaction force.
  Eigen::VectorXd mass_action(const Eigen::VectorXd& a, double density_offset = 0.0) const;
  // int N_a dV per node (m^2 in 2D): the row sums of the consistent (unit-density) mass. Not a
  // volume for quadratic elements: 0 at tri6 corners, -A/12 at quad8 corners (use
  // lumped_volumes() for a positive weight).
  Eigen::VectorXd nodal_volumes() const;
  // HRZ lumping (Hinton, Rock & Zienkiewicz 1976) per node (m^2 in 2D): per element the
  // diagonal of the unit-density consistent mass scaled so that it sums to the element's volume,
  // summed over the elements. Positive at every node of every element type (tri6: corners
  // A/19, midsides 16 A/57), sums to the body's volume; equals int N_a dV for linear elements
  // and quad9. 0 for nodes in no element.
  Eigen::VectorXd lumped_volumes() const;
  // The nodes in some element's connectivity (the body's nodes), ascending.
  std::vector<std::size_t> element_nodes() const;
  // Dead traction t (Pa) on the facets of a boundary group, all DOFs.
  Eigen::VectorXd traction_load(const std::string& group, const Eigen::Vector3d& t) const;
  // Dead traction given per node (Pa; all DOFs, node-major, only the group's nodes are used),
  // interpolated by the facet shape functions and integrated consistently over the reference
  // facets: f_a = sum_b int N_a N_b dA t_b (exact quadrature, degree 2p). For a uniform t this
  // is traction_load(group, t).
  Eigen::VectorXd nodal_traction_load(const std::string& group, const Eigen::VectorXd& t) const;
  // Follower (Cauchy) traction given per node (Pa = N/m^2, force per CURRENT area; all DOFs,
  // node-major, only the group's nodes are used) on the current facets of a 2D boundary curve:
  //   f_a = int N_a t |dx/dxi| dxi,   x = X + u,   t = sum_b N_b t_b,
  // assigned to f (all DOFs, N/m). With dfdu: d f / d u over the free DOFs in the tangent's
  // pattern, int N_a t (x' / |x'|)^T dN_b/dxi dxi per node pair (unsymmetric). The traction
  // keeps its direction (a fluid gives it in the current configuration); only the length
  // element follows the deformation. Facets must lie on the body (boundary_nodes checks).
  void follower_traction_load(const std::string& group, const Eigen::VectorXd& u,
                              const Eigen::VectorXd& t, Eigen::VectorXd& f,
                              SparseMatrix* dfdu = nullptr) const;
  // The facets of a 2D boundary curve as segments of mesh nodes, oriented counterclockwise
  // about the body (the body on the left, the outward normal (tau_y, -tau_x)); a 3-node
  // (quadratic) facet gives two segments split at its midside node. In the group's facet order.
  std::vector<std::array<std::size_t, 2>> boundary_segments(const std::string& group) const;
  // The nodes of a boundary group (2D: a curve group) with their outward unit normals (away from
  // the adjacent body element) and weights w_a = int N_a dA (m in 2D) on the reference
  // boundary, so that sum_a w_a t_a approximates int t dA and the normals those of the area
  // vectors int N_a n dA. Throws an Error naming the group when a facet is not on a body.
  struct BoundaryNodes {
    std::vector<std::size_t> nodes;  // the group's nodes, sorted (PhysicalGroup::nodes)
    Eigen::MatrixXd normals;         // nodes x dim
    Eigen::VectorXd weights;         // m (2D), m^2 (3D)
  };
  BoundaryNodes boundary_nodes(const std::string& group) const;
  // Consistent mass over free DOFs (same pattern as K).
  SparseMatrix mass() const;
  // Gives A the tangent's pattern over the free DOFs with all values 0; an A that has it already
  // keeps its storage (no allocation). After finalize.
  void reset_to_pattern(SparseMatrix& A) const;

  Eigen::VectorXd restrict_free(const Eigen::VectorXd& full) const;
  void add_free(const Eigen::VectorXd& free, double alpha, Eigen::VectorXd& full) const;

 private:
  struct Element {
    ElementType type;
    std::size_t id;
    std::vector<std::size_t> nodes;
    const Material* material;
    double density;
    double viscosity;            // Pa s
    std::vector<int> slots;      // index into K.valuePtr() per (row, col) of Ke, -1 if prescribed
    std::vector<int> dofs;       // dim * node + component per element DOF (finalize)
    ReferenceGeometry geometry;  // dN/dX and dV at the stiffness points (finalize)
  };
  // A boundary curve's facets for follower tractions (2D), built in finalize for every curve
  // group: their DOFs, slots, and per facet type the shape functions at the points.
  struct FacetShapes {
    ElementType type;
    std::vector<double> weights;  // reference measure per point
    std::vector<double> N, dN;    // per point, nodes values each
  };
  struct TractionFacet {
    std::size_t id;      // gmsh element tag
    std::size_t shapes;  // index into TractionCurve::shapes
    std::vector<std::size_t> nodes;
    std::vector<int> dofs;
    std::vector<int> slots;
  };
  struct TractionCurve {
    std::vector<FacetShapes> shapes;
    std::vector<TractionFacet> facets;
  };
  void build_traction_curves();
  struct PressureFacet {
    ElementType type;
    std::vector<std::size_t> nodes;
    double pressure;      // Pa
    double outward_sign;  // +1 or -1, see follower_pressure_2d
    std::vector<int> slots;
  };
  Eigen::MatrixXd coordinates(const std::vector<std::size_t>& nodes) const;
  std::vector<int> node_dofs(const std::vector<std::size_t>& nodes) const;
  std::vector<int> slots_for(const std::vector<int>& dofs) const;
  void assemble_pressure(const Eigen::VectorXd& u, Eigen::VectorXd& f, SparseMatrix* K,
                         double load_factor) const;
  std::vector<int> element_dofs(const Element& e) const;
  int free_rigid_mode(const std::vector<bool>& active) const;

  Mesh mesh_;
  std::vector<std::shared_ptr<const Material>> materials_;
  std::vector<Element> elements_;
  std::vector<PressureFacet> pressures_;
  std::vector<bool> fixed_;
  std::vector<int> free_;
  Eigen::VectorXd prescribed_;
  std::size_t num_free_ = 0;
  SparseMatrix pattern_;
  std::map<std::string, TractionCurve> traction_curves_;  // by group name (finalize)
  bool finalized_ = false;
  int rigid_mode_ = -1;  // a free rigid-body mode (finalize), -1 if none
  bool viscous_ = false;
  std::vector<std::shared_ptr<Contact>> contacts_;
};

}  // namespace partita::fem
