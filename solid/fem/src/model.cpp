#include "partita/fem/model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <sstream>
#include <unordered_map>

#include "partita/common/error.hpp"
#include "partita/fem/contact.hpp"
#include "partita/fem/element.hpp"
#include "partita/mesh/lumped.hpp"

namespace partita::fem {

Model::Model(Mesh mesh) : mesh_(std::move(mesh)) {
  fixed_.assign(num_dofs(), false);
  prescribed_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(num_dofs()));
}

void Model::add_region(const std::string& group, std::shared_ptr<const Material> material,
                       double density, double viscosity) {
  if (viscosity > 0.0) viscous_ = true;
  const PhysicalGroup& g = mesh_.group(group);
  if (g.dim != dim()) {
    throw Error("physical group `" + group + "` has dimension " + std::to_string(g.dim) +
                " but a material region must be a " + (dim() == 2 ? "surface" : "volume") +
                " group");
  }
  materials_.push_back(std::move(material));
  const Material* m = materials_.back().get();
  for (const auto& blk : g.blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      Element el{blk.type, blk.ids[e], {}, m, density, viscosity, {}};
      el.nodes.assign(blk.connectivity.begin() + static_cast<std::ptrdiff_t>(e * npe),
                      blk.connectivity.begin() + static_cast<std::ptrdiff_t>((e + 1) * npe));
      elements_.push_back(std::move(el));
    }
  }
}

void Model::add_contact(std::shared_ptr<Contact> contact) {
  if (finalized_) throw Error("internal: Model::add_contact after finalize");
  contacts_.push_back(std::move(contact));
}

void Model::constrain(const std::string& group, std::array<bool, 3> components,
                      std::array<double, 3> value) {
  constrain(group, components, [value](const std::array<double, 3>&) { return value; });
}

void Model::constrain(const std::string& group, std::array<bool, 3> components,
                      const Field& value) {
  const PhysicalGroup& g = mesh_.group(group);
  const auto d = static_cast<std::size_t>(dim());
  for (std::size_t n : g.nodes) {
    const std::array<double, 3> v = value(mesh_.nodes[n]);
    for (std::size_t c = 0; c < d; ++c) {
      if (!components[c]) continue;
      fixed_[d * n + c] = true;
      prescribed_(static_cast<Eigen::Index>(d * n + c)) = v[c];
    }
  }
}

std::vector<int> Model::element_dofs(const Element& e) const { return node_dofs(e.nodes); }

Eigen::MatrixXd Model::coordinates(const std::vector<std::size_t>& nodes) const {
  const int d = dim();
  Eigen::MatrixXd X(static_cast<Eigen::Index>(nodes.size()), d);
  for (std::size_t a = 0; a < nodes.size(); ++a)
    for (int k = 0; k < d; ++k) X(static_cast<Eigen::Index>(a), k) = mesh_.nodes[nodes[a]][k];
  return X;
}

// Rigid-body modes (2D: 2 translations + 1 rotation; 3D: 3 + 3) evaluated on the prescribed
// DOFs; a mode that vanishes on all of them is not restrained and K_ff is singular. Returns the
// index of the dominant component of such a mode (translations first), -1 when all are held.
int Model::free_rigid_mode(const std::vector<bool>& active) const {
  const int d = dim();
  const int nmodes = d == 2 ? 3 : 6;
  std::vector<std::size_t> fixed_dofs;
  for (std::size_t i = 0; i < num_dofs(); ++i)
    if (fixed_[i] && active[i]) fixed_dofs.push_back(i);
  if (fixed_dofs.empty()) return 0;  // a free body: every mode (no rows to decompose)
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& x : mesh_.nodes) c += Eigen::Vector3d(x[0], x[1], x[2]);
  c /= static_cast<double>(std::max<std::size_t>(1, mesh_.nodes.size()));
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(fixed_dofs.size()), nmodes);
  for (std::size_t r = 0; r < fixed_dofs.size(); ++r) {
    const std::size_t node = fixed_dofs[r] / static_cast<std::size_t>(d);
    const int comp = static_cast<int>(fixed_dofs[r] % static_cast<std::size_t>(d));
    const auto& x = mesh_.nodes[node];
    const Eigen::Vector3d X = Eigen::Vector3d(x[0], x[1], x[2]) - c;
    const auto row = static_cast<Eigen::Index>(r);
    R(row, comp) = 1.0;  // translations
    if (d == 2) {
      R(row, 2) = comp == 0 ? -X(1) : X(0);  // rotation about z: (-Y, X)
    } else {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d w = Eigen::Vector3d::Unit(k).cross(X);
        R(row, 3 + k) = w(comp);
      }
    }
  }
  const double scale = R.cwiseAbs().maxCoeff() + 1.0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(R.transpose() * R, Eigen::ComputeFullV);
  if (svd.singularValues()(nmodes - 1) >= 1e-12 * scale * scale) return -1;
  Eigen::Index k = 0;
  svd.matrixV().col(nmodes - 1).cwiseAbs().maxCoeff(&k);
  return static_cast<int>(k);
}

void Model::finalize(RigidModes rigid_modes) {
  if (elements_.empty()) throw Error("the solid has no elements: name at least one body group");
  const int d = dim();
  std::vector<bool> active(num_dofs(), false);
  for (const auto& e : elements_)
    for (int dof : element_dofs(e)) active[static_cast<std::size_t>(dof)] = true;
  free_.assign(num_dofs(), -1);
  num_free_ = 0;
  for (std::size_t i = 0; i < num_dofs(); ++i) {
    if (active[i] && !fixed_[i]) free_[i] = static_cast<int>(num_free_++);
  }

  rigid_mode_ = free_rigid_mode(active);
  if (rigid_mode_ >= 0 && rigid_modes == RigidModes::must_be_restrained && contacts_.empty()) {
    static const char* names2[3] = {"translation x", "translation y", "rotation"};
    static const char* names3[6] = {"translation x", "translation y", "translation z",
                                    "rotation x",    "rotation y",    "rotation z"};
    const char* mode = d == 2 ? names2[rigid_mode_] : names3[rigid_mode_];
    std::ostringstream msg;
    bool any_fixed = false;
    for (std::size_t i = 0; i < num_dofs(); ++i) any_fixed = any_fixed || (fixed_[i] && active[i]);
    if (!any_fixed) {
      msg << "singular stiffness: the body has no Dirichlet condition, so its " << (d == 2 ? 3 : 6)
          << " rigid-body modes (" << (d == 2 ? "translations x and y, rotation" : "3 translations, "
                                                "3 rotations")
          << ") are free and a static equilibrium is not unique; add a [[dirichlet]] table "
             "(e.g. group = \"clamp\", all components) on a group that holds them, or use "
             "analysis = \"dynamic\" (the mass restrains a free body)";
    } else {
      msg << "singular stiffness: the Dirichlet conditions leave a rigid-body mode free ("
          << mode << " dominates it); constrain more components or more points of a clamp group";
    }
    throw NumericalError(msg.str());
  }

  std::vector<Eigen::Triplet<double>> trip;
  for (const auto& e : elements_) {
    const auto dofs = element_dofs(e);
    for (int p : dofs)
      for (int q : dofs) {
        const int fp = free_[static_cast<std::size_t>(p)], fq = free_[static_cast<std::size_t>(q)];
        if (fp >= 0 && fq >= 0) trip.emplace_back(fp, fq, 0.0);
      }
  }
  for (const auto& c : contacts_)
    for (const auto& dofs : c->couplings(*this))
      for (int p : dofs)
        for (int q : dofs) {
          const int fp = free_[static_cast<std::size_t>(p)];
          const int fq = free_[static_cast<std::size_t>(q)];
          if (fp >= 0 && fq >= 0) trip.emplace_back(fp, fq, 0.0);
        }
  const auto nf = static_cast<Eigen::Index>(num_free_);
  pattern_.resize(nf, nf);
  pattern_.setFromTriplets(trip.begin(), trip.end());
  pattern_.makeCompressed();
  for (auto& e : elements_) {
    e.dofs = element_dofs(e);
    e.slots = slots_for(e.dofs);
    e.geometry = reference_geometry(e.type, coordinates(e.nodes), e.id);
  }
  for (auto& f : pressures_) f.slots = slots_for(node_dofs(f.nodes));
  build_traction_curves();
  for (auto& c : contacts_) c->bind(*this);
  finalized_ = true;
}

bool same_pattern(const SparseMatrix& a, const SparseMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || !a.isCompressed() || !b.isCompressed() ||
      a.nonZeros() != b.nonZeros())
    return false;
  const auto outer = static_cast<std::size_t>(a.outerSize() + 1);
  const auto nnz = static_cast<std::size_t>(a.nonZeros());
  return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + outer, b.outerIndexPtr()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + nnz, b.innerIndexPtr());
}

void Model::reset_to_pattern(SparseMatrix& A) const {
  if (!finalized_) throw Error("internal: Model::reset_to_pattern before finalize");
  if (!same_pattern(A, pattern_)) A = pattern_;
  std::fill(A.valuePtr(), A.valuePtr() + A.nonZeros(), 0.0);
}

std::vector<int> Model::slots_for(const std::vector<int>& dofs) const {
  const int* outer = pattern_.outerIndexPtr();
  const int* inner = pattern_.innerIndexPtr();
  std::vector<int> slots(dofs.size() * dofs.size(), -1);
  for (std::size_t j = 0; j < dofs.size(); ++j) {
    const int fq = free_[static_cast<std::size_t>(dofs[j])];
    if (fq < 0) continue;
    for (std::size_t i = 0; i < dofs.size(); ++i) {
      const int fp = free_[static_cast<std::size_t>(dofs[i])];
      if (fp < 0) continue;
      const int* pos = std::lower_bound(inner + outer[fq], inner + outer[fq + 1], fp);
      slots[j * dofs.size() + i] = static_cast<int>(pos - inner);
    }
  }
  return slots;
}

std::vector<int> Model::node_dofs(const std::vector<std::size_t>& nodes) const {
  const int d = dim();
  std::vector<int> dofs;
  for (std::size_t n : nodes)
    for (int c = 0; c < d; ++c) dofs.push_back(static_cast<int>(n) * d + c);
  return dofs;
}

void Model::assemble(const Eigen::VectorXd& u, Eigen::VectorXd& f_int, SparseMatrix* K,
                     double load_factor, const Eigen::VectorXd* velocity, double dv_du) const {
  if (!finalized_) throw Error("internal: Model::assemble before finalize");
  f_int.setZero(static_cast<Eigen::Index>(num_dofs()));
  if (K) reset_to_pattern(*K);
  Eigen::VectorXd ue, ve, fe;  // resized only when the element type changes
  Eigen::MatrixXd Ke;
  for (const auto& e : elements_) {
    const std::vector<int>& dofs = e.dofs;
    ue.resize(static_cast<Eigen::Index>(dofs.size()));
    for (std::size_t i = 0; i < dofs.size(); ++i) ue(static_cast<Eigen::Index>(i)) = u(dofs[i]);
    Viscosity visc;
    if (velocity && e.viscosity > 0.0) {
      ve.resize(ue.size());
      for (std::size_t i = 0; i < dofs.size(); ++i)
        ve(static_cast<Eigen::Index>(i)) = (*velocity)(dofs[i]);
      visc = Viscosity{&ve, e.viscosity, dv_du};
    }
    internal_force(e.geometry, ue, *e.material, e.id, fe, Ke, K ? Tangent::compute : Tangent::skip,
                   &visc);
    for (std::size_t i = 0; i < dofs.size(); ++i)
      f_int(dofs[i]) += fe(static_cast<Eigen::Index>(i));
    if (!K) continue;
    double* values = K->valuePtr();
    const Eigen::Index n = static_cast<Eigen::Index>(dofs.size());
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const int s = e.slots[static_cast<std::size_t>(j * n + i)];
        if (s >= 0) values[s] += Ke(i, j);
      }
  }
  if (!pressures_.empty()) assemble_pressure(u, f_int, K, load_factor);
  for (const auto& c : contacts_) c->add(u, f_int, K);
}

Eigen::VectorXd Model::gravity_load(const Eigen::Vector3d& g, double density_offset) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(num_dofs()));
  Eigen::VectorXd fe;
  for (const auto& e : elements_) {
    volume_load(e.type, coordinates(e.nodes), (e.density - density_offset) * g, fe);
    const auto dofs = element_dofs(e);
    for (std::size_t i = 0; i < dofs.size(); ++i) f(dofs[i]) += fe(static_cast<Eigen::Index>(i));
  }
  return f;
}

Eigen::VectorXd Model::traction_load(const std::string& group, const Eigen::Vector3d& t) const {
  const PhysicalGroup& g = mesh_.group(group);
  if (g.dim != dim() - 1) {
    throw Error("traction group `" + group + "` must be a boundary (" +
                (dim() == 2 ? "curve" : "surface") + ") group, it has dimension " +
                std::to_string(g.dim));
  }
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(num_dofs()));
  Eigen::VectorXd fe;
  const int d = dim();
  for (const auto& blk : g.blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      std::vector<std::size_t> nodes(
          blk.connectivity.begin() + static_cast<std::ptrdiff_t>(e * npe),
          blk.connectivity.begin() + static_cast<std::ptrdiff_t>((e + 1) * npe));
      facet_load(blk.type, coordinates(nodes), t, fe);
      for (std::size_t a = 0; a < nodes.size(); ++a)
        for (int c = 0; c < d; ++c)
          f(static_cast<Eigen::Index>(nodes[a]) * d + c) +=
              fe(static_cast<Eigen::Index>(a) * d + c);
    }
  }
  return f;
}

namespace {

// The facets of a boundary group: type and node lists, in the group's block order.
struct Facet {
  ElementType type;
  std::size_t id;
  std::vector<std::size_t> nodes;
};

std::vector<Facet> facets_of(const PhysicalGroup& g) {
  std::vector<Facet> out;
  for (const auto& blk : g.blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      Facet f{blk.type, blk.ids[e], {}};
      f.nodes.assign(blk.connectivity.begin() + static_cast<std::ptrdiff_t>(e * npe),
                     blk.connectivity.begin() + static_cast<std::ptrdiff_t>((e + 1) * npe));
      out.push_back(std::move(f));
    }
  }
  return out;
}

// Area vector per unit reference measure at a quadrature point (length = dA/dxi): 2D
// (t_y, -t_x), 3D t_1 x t_2, from the tangents T = X^T dN (d x rd).
Eigen::Vector3d area_vector(const Eigen::MatrixXd& T) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  if (T.rows() == 2) {
    a << T(1, 0), -T(0, 0), 0.0;
  } else {
    a = Eigen::Vector3d(T.col(0)).cross(Eigen::Vector3d(T.col(1)));
  }
  return a;
}

}  // namespace

Eigen::VectorXd Model::nodal_traction_load(const std::string& group,
                                           const Eigen::VectorXd& t) const {
  const PhysicalGroup& g = mesh_.group(group);
  const int d = dim();
  if (g.dim != d - 1)
    throw Error("traction group `" + group + "` must be a boundary (" +
                (d == 2 ? "curve" : "surface") + ") group, it has dimension " +
                std::to_string(g.dim));
  if (t.size() != static_cast<Eigen::Index>(num_dofs()))
    throw Error("internal: nodal_traction_load needs " + std::to_string(num_dofs()) +
                " values (all DOFs), got " + std::to_string(t.size()));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(num_dofs()));
  for (const Facet& fa : facets_of(g)) {
    const int n = static_cast<int>(fa.nodes.size());
    const int rd = reference_dim(fa.type);
    const Eigen::MatrixXd X = coordinates(fa.nodes);
    Eigen::VectorXd N(n);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dN(n, rd);
    for (const auto& qp : quadrature(fa.type, quadrature_degree(fa.type, Integrand::mass))) {
      shape_functions(fa.type, qp.xi, N.data(), dN.data());
      const Eigen::MatrixXd T = X.transpose() * dN;
      const double dA = (rd == 1 ? T.col(0).norm() : area_vector(T).norm()) * qp.weight;
      for (int c = 0; c < d; ++c) {
        double tq = 0.0;  // traction component c at the quadrature point
        for (int b = 0; b < n; ++b)
          tq += N(b) * t(static_cast<Eigen::Index>(fa.nodes[static_cast<std::size_t>(b)]) * d + c);
        for (int a = 0; a < n; ++a)
          f(static_cast<Eigen::Index>(fa.nodes[static_cast<std::size_t>(a)]) * d + c) +=
              N(a) * tq * dA;
      }
    }
  }
  return f;
}

Model::BoundaryNodes Model::boundary_nodes(const std::string& group) const {
  const PhysicalGroup& g = mesh_.group(group);
  const int d = dim();
  if (g.dim != d - 1)
    throw Error("group `" + group + "` must be a boundary (" + (d == 2 ? "curve" : "surface") +
                ") group, it has dimension " + std::to_string(g.dim) + "; the mesh has " +
                mesh_.group_list());
  BoundaryNodes out;
  out.nodes = g.nodes;
  std::unordered_map<std::size_t, Eigen::Index> row;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) row[g.nodes[i]] = static_cast<Eigen::Index>(i);
  const auto nn = static_cast<Eigen::Index>(g.nodes.size());
  Eigen::MatrixXd area = Eigen::MatrixXd::Zero(nn, d);
  out.weights = Eigen::VectorXd::Zero(nn);
  std::unordered_map<std::size_t, std::vector<std::size_t>> elements_of;  // node -> elements
  for (std::size_t e = 0; e < elements_.size(); ++e)
    for (std::size_t n : elements_[e].nodes) elements_of[n].push_back(e);
  for (const Facet& fa : facets_of(g)) {
    // The body element holding the facet's corner nodes (2 in 2D, 3 in 3D).
    const Element* owner = nullptr;
    for (std::size_t e : elements_of[fa.nodes[0]]) {
      const auto& en = elements_[e].nodes;
      bool all = true;
      for (int k = 1; k < d; ++k)
        all = all &&
              std::find(en.begin(), en.end(), fa.nodes[static_cast<std::size_t>(k)]) != en.end();
      if (all) owner = &elements_[e];
    }
    if (!owner)
      throw Error("group `" + group + "`: facet " + std::to_string(fa.id) +
                  " is not on the boundary of any material region");
    const int n = static_cast<int>(fa.nodes.size());
    const int rd = reference_dim(fa.type);
    const Eigen::MatrixXd X = coordinates(fa.nodes);
    Eigen::VectorXd N(n);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dN(n, rd);
    Eigen::MatrixXd fe = Eigen::MatrixXd::Zero(n, d);
    Eigen::VectorXd we = Eigen::VectorXd::Zero(n);
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    for (const auto& qp : quadrature(fa.type, quadrature_degree(fa.type, Integrand::mass))) {
      shape_functions(fa.type, qp.xi, N.data(), dN.data());
      const Eigen::Vector3d a = area_vector(X.transpose() * dN) * qp.weight;
      total += a;
      for (int k = 0; k < n; ++k) {
        fe.row(k) += N(k) * a.head(d).transpose();
        we(k) += N(k) * a.norm();
      }
    }
    // Outward: the area vector points away from the owner's centroid.
    Eigen::Vector3d out_dir = Eigen::Vector3d::Zero();
    out_dir.head(d) =
        X.colwise().mean().transpose() - coordinates(owner->nodes).colwise().mean().transpose();
    const double sign = total.dot(out_dir) >= 0.0 ? 1.0 : -1.0;
    for (int k = 0; k < n; ++k) {
      const Eigen::Index r = row.at(fa.nodes[static_cast<std::size_t>(k)]);
      area.row(r) += sign * fe.row(k);
      out.weights(r) += we(k);
    }
  }
  out.normals = area;
  for (Eigen::Index r = 0; r < nn; ++r) {
    const double len = area.row(r).norm();
    if (len > 0.0) out.normals.row(r) /= len;
  }
  return out;
}

SparseMatrix Model::mass() const {
  SparseMatrix M = pattern_;
  std::fill(M.valuePtr(), M.valuePtr() + M.nonZeros(), 0.0);
  Eigen::MatrixXd Me;
  for (const auto& e : elements_) {
    consistent_mass(e.type, coordinates(e.nodes), e.density, Me);
    const Eigen::Index n = Me.rows();
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index i = 0; i < n; ++i) {
        const int s = e.slots[static_cast<std::size_t>(j * n + i)];
        if (s >= 0) M.valuePtr()[s] += Me(i, j);
      }
  }
  return M;
}

Eigen::VectorXd Model::mass_action(const Eigen::VectorXd& a, double density_offset) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(num_dofs()));
  Eigen::MatrixXd Me;
  Eigen::VectorXd ae;
  for (const auto& e : elements_) {
    consistent_mass(e.type, coordinates(e.nodes), e.density - density_offset, Me);
    const auto dofs = element_dofs(e);
    ae.resize(static_cast<Eigen::Index>(dofs.size()));
    for (std::size_t i = 0; i < dofs.size(); ++i) ae(static_cast<Eigen::Index>(i)) = a(dofs[i]);
    const Eigen::VectorXd fe = Me * ae;
    for (std::size_t i = 0; i < dofs.size(); ++i) f(dofs[i]) += fe(static_cast<Eigen::Index>(i));
  }
  return f;
}

Eigen::VectorXd Model::nodal_volumes() const {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh_.nodes.size()));
  Eigen::VectorXd fe;
  const int d = dim();
  for (const auto& e : elements_) {
    volume_load(e.type, coordinates(e.nodes), Eigen::Vector3d::UnitX(), fe);
    for (std::size_t a = 0; a < e.nodes.size(); ++a)
      w(static_cast<Eigen::Index>(e.nodes[a])) += fe(static_cast<Eigen::Index>(a) * d);
  }
  return w;
}

Eigen::VectorXd Model::lumped_volumes() const {
  // partita_mesh's HRZ lumping (mesh/lumped.hpp), the same code the fluid's volume points of a
  // gmsh surface group use: the IFEM coupling needs both sides' weights identical.
  Eigen::VectorXd w = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh_.nodes.size()));
  const auto d = static_cast<std::size_t>(dim());
  std::vector<double> X, we;
  for (const auto& e : elements_) {
    X.resize(e.nodes.size() * d);
    we.resize(e.nodes.size());
    for (std::size_t a = 0; a < e.nodes.size(); ++a)
      for (std::size_t k = 0; k < d; ++k) X[a * d + k] = mesh_.nodes[e.nodes[a]][k];
    mesh::element_lumped_volumes(e.type, X.data(), dim(), e.id, we.data());
    for (std::size_t a = 0; a < e.nodes.size(); ++a)
      w(static_cast<Eigen::Index>(e.nodes[a])) += we[a];
  }
  return w;
}

std::vector<std::size_t> Model::element_nodes() const {
  std::vector<bool> in(mesh_.nodes.size(), false);
  for (const auto& e : elements_)
    for (std::size_t n : e.nodes) in[n] = true;
  std::vector<std::size_t> out;
  for (std::size_t n = 0; n < in.size(); ++n)
    if (in[n]) out.push_back(n);
  return out;
}

Eigen::VectorXd Model::restrict_free(const Eigen::VectorXd& full) const {
  Eigen::VectorXd r(static_cast<Eigen::Index>(num_free_));
  for (std::size_t i = 0; i < num_dofs(); ++i)
    if (free_[i] >= 0) r(free_[i]) = full(static_cast<Eigen::Index>(i));
  return r;
}

void Model::add_free(const Eigen::VectorXd& free, double alpha, Eigen::VectorXd& full) const {
  for (std::size_t i = 0; i < num_dofs(); ++i)
    if (free_[i] >= 0) full(static_cast<Eigen::Index>(i)) += alpha * free(free_[i]);
}

}  // namespace partita::fem
