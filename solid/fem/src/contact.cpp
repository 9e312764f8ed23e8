// Contact against rigid surfaces (contact.hpp): the plane and the cylinder as signed distances
// with their derivatives, the facets' quadrature points, and the penalty / augmented-Lagrange
// force and tangent at each point.
#include "partita/fem/contact.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "contact_facets.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/element.hpp"

namespace partita::fem {

namespace detail {

namespace {

Eigen::Vector3d area_vector(const Eigen::MatrixXd& T) {  // T = X^T dN, d x rd
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  if (T.rows() == 2) {
    a << T(1, 0), -T(0, 0), 0.0;
  } else {
    a = Eigen::Vector3d(T.col(0)).cross(Eigen::Vector3d(T.col(1)));
  }
  return a;
}

}  // namespace

std::vector<ContactFacet> contact_facets(const Model& model, const std::string& group,
                                         const std::string& what) {
  const Mesh& mesh = model.mesh();
  const PhysicalGroup& g = mesh.group(group);
  const int d = model.dim();
  if (g.dim != d - 1)
    throw Error(what + ": group `" + group + "` must be a boundary (" +
                (d == 2 ? "curve" : "surface") + ") group, it has dimension " +
                std::to_string(g.dim) + "; the mesh has " + mesh.group_list());
  std::vector<ContactFacet> out;
  for (const auto& blk : g.blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    const int rd = reference_dim(blk.type);
    const auto& rule = quadrature(blk.type, 2 * polynomial_order(blk.type) + 2);
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      ContactFacet f;
      f.id = blk.ids[e];
      f.nodes.assign(blk.connectivity.begin() + static_cast<std::ptrdiff_t>(e * npe),
                     blk.connectivity.begin() + static_cast<std::ptrdiff_t>((e + 1) * npe));
      for (std::size_t n : f.nodes)
        for (int c = 0; c < d; ++c) f.dofs.push_back(static_cast<int>(n) * d + c);
      Eigen::MatrixXd X(static_cast<Eigen::Index>(npe), d);
      for (std::size_t a = 0; a < npe; ++a)
        for (int c = 0; c < d; ++c) X(static_cast<Eigen::Index>(a), c) = mesh.nodes[f.nodes[a]][c];
      std::vector<double> N(npe), dN(npe * static_cast<std::size_t>(rd));
      for (const auto& qp : rule) {
        shape_functions(blk.type, qp.xi, N.data(), dN.data());
        const Eigen::Map<
            const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
            dNm(dN.data(), static_cast<Eigen::Index>(npe), rd);
        const Eigen::MatrixXd T = X.transpose() * dNm;
        const double dA = rd == 1 ? T.col(0).norm() : area_vector(T).norm();
        Eigen::Vector3d Xq = Eigen::Vector3d::Zero();
        for (std::size_t a = 0; a < npe; ++a)
          Xq.head(d) += N[a] * X.row(static_cast<Eigen::Index>(a)).transpose();
        f.N.insert(f.N.end(), N.begin(), N.end());
        f.weight.push_back(qp.weight * dA);
        f.X.push_back(Xq);
      }
      out.push_back(std::move(f));
    }
  }
  return out;
}

void bind_facets(const Model& model, std::vector<ContactFacet>& facets) {
  for (auto& f : facets) {
    f.free.clear();
    for (int dof : f.dofs) f.free.push_back(model.free_index()[static_cast<std::size_t>(dof)]);
  }
}

Eigen::Vector3d current_point(const Model& model, const ContactFacet& f, std::size_t q,
                              const Eigen::VectorXd& u) {
  const int d = model.dim();
  const std::size_t n = f.nodes.size();
  Eigen::Vector3d x = f.X[q];
  for (std::size_t a = 0; a < n; ++a)
    for (int c = 0; c < d; ++c)
      x(c) +=
          f.N[q * n + a] * u(f.dofs[a * static_cast<std::size_t>(d) + static_cast<std::size_t>(c)]);
  return x;
}

void add_entry(SparseMatrix& K, int row, int col, double v, const std::string& what) {
  const int* outer = K.outerIndexPtr();
  const int* inner = K.innerIndexPtr();
  const int* begin = inner + outer[col];
  const int* end = inner + outer[col + 1];
  const int* pos = std::lower_bound(begin, end, row);
  if (pos == end || *pos != row)
    throw NumericalError(what +
                         ": a contact point reached a master facet outside its search "
                         "region (the tangent's pattern has no entry for the pair); "
                         "raise `search_distance` of that [[contact]] table");
  K.valuePtr()[pos - inner] += v;
}

void scatter(SparseMatrix& K, const std::vector<int>& free, const Eigen::MatrixXd& Ke,
             const std::string& what) {
  for (std::size_t j = 0; j < free.size(); ++j) {
    if (free[j] < 0) continue;
    for (std::size_t i = 0; i < free.size(); ++i) {
      if (free[i] < 0) continue;
      const double v = Ke(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      if (v != 0.0) add_entry(K, free[i], free[j], v, what);
    }
  }
}

}  // namespace detail

namespace {

class RigidPlane final : public RigidSurface {
 public:
  RigidPlane(const Eigen::Vector3d& p, const Eigen::Vector3d& n) : p_(p), n_(n.normalized()) {}
  void gap(const Eigen::Vector3d& x, double& g, Eigen::Vector3d& n,
           Eigen::Matrix3d& H) const override {
    g = (x - p_).dot(n_);
    n = n_;
    H.setZero();
  }

 private:
  Eigen::Vector3d p_, n_;
};

// g = +-(r - R), r = |P (x - c)|, P = I - a a^T; dg/dx = +-m, m = P (x - c) / r;
// d2g/dx2 = +-(P - m m^T) / r.
class RigidCylinder final : public RigidSurface {
 public:
  RigidCylinder(const Eigen::Vector3d& c, const Eigen::Vector3d& a, double R, bool outside)
      : c_(c),
        P_(Eigen::Matrix3d::Identity() - a.normalized() * a.normalized().transpose()),
        R_(R),
        sign_(outside ? 1.0 : -1.0) {}
  void gap(const Eigen::Vector3d& x, double& g, Eigen::Vector3d& n,
           Eigen::Matrix3d& H) const override {
    const Eigen::Vector3d v = P_ * (x - c_);
    const double r = v.norm();
    if (!(r > 1e-12 * R_))
      throw NumericalError("rigid-cylinder contact: a contact point reached the cylinder's axis");
    const Eigen::Vector3d m = v / r;
    g = sign_ * (r - R_);
    n = sign_ * m;
    H = sign_ * (P_ - m * m.transpose()) / r;
  }

 private:
  Eigen::Vector3d c_;
  Eigen::Matrix3d P_;
  double R_, sign_;
};

class RigidContact final : public Contact {
 public:
  RigidContact(const Model& model, const std::string& group,
               std::shared_ptr<const RigidSurface> surface, ContactOptions options)
      : Contact(std::move(options)),
        model_(model),
        surface_(std::move(surface)),
        facets_(detail::contact_facets(model, group, options_.name)) {
    std::size_t n = 0;
    for (const auto& f : facets_) n += f.weight.size();
    lambda_.assign(n, 0.0);
  }
  // A rigid surface couples the DOFs of one facet only: the element pattern has them.
  std::vector<std::vector<int>> couplings(const Model&) const override { return {}; }
  void bind(const Model& model) override { detail::bind_facets(model, facets_); }

  void add(const Eigen::VectorXd& u, Eigen::VectorXd& f, SparseMatrix* K) const override {
    const int d = model_.dim();
    std::size_t k = 0;
    Eigen::MatrixXd Ke;
    for (const auto& fa : facets_) {
      const std::size_t n = fa.nodes.size();
      const auto nd = static_cast<Eigen::Index>(n * static_cast<std::size_t>(d));
      bool any = false;
      if (K) Ke.setZero(nd, nd);
      for (std::size_t q = 0; q < fa.weight.size(); ++q, ++k) {
        double g = 0.0;
        Eigen::Vector3d nrm;
        Eigen::Matrix3d H;
        surface_->gap(detail::current_point(model_, fa, q, u), g, nrm, H);
        const double p = lambda_[k] - options_.penalty * g;
        if (p < 0.0) continue;
        any = true;
        const double w = fa.weight[q];
        const double* N = fa.N.data() + q * n;
        for (std::size_t a = 0; a < n; ++a)
          for (int c = 0; c < d; ++c)
            f(fa.dofs[a * static_cast<std::size_t>(d) + static_cast<std::size_t>(c)]) -=
                w * p * N[a] * nrm(c);
        if (!K) continue;
        for (std::size_t a = 0; a < n; ++a)
          for (std::size_t b = 0; b < n; ++b)
            for (int c = 0; c < d; ++c)
              for (int e = 0; e < d; ++e)
                Ke(static_cast<Eigen::Index>(a) * d + c, static_cast<Eigen::Index>(b) * d + e) +=
                    w * N[a] * N[b] * (options_.penalty * nrm(c) * nrm(e) - p * H(c, e));
      }
      if (K && any) detail::scatter(*K, fa.free, Ke, options_.name);
    }
  }

  std::vector<ContactPoint> points(const Eigen::VectorXd& u) const override {
    std::vector<ContactPoint> out;
    std::size_t k = 0;
    for (const auto& fa : facets_) {
      for (std::size_t q = 0; q < fa.weight.size(); ++q, ++k) {
        ContactPoint cp;
        cp.X = fa.X[q];
        cp.x = detail::current_point(model_, fa, q, u);
        Eigen::Matrix3d H;
        surface_->gap(cp.x, cp.gap, cp.normal, H);
        cp.pressure = std::max(0.0, lambda_[k] - options_.penalty * cp.gap);
        cp.weight = fa.weight[q];
        out.push_back(cp);
      }
    }
    return out;
  }

 private:
  const Model& model_;
  std::shared_ptr<const RigidSurface> surface_;
  std::vector<detail::ContactFacet> facets_;
};

}  // namespace

std::unique_ptr<RigidSurface> make_rigid_plane(const Eigen::Vector3d& point,
                                               const Eigen::Vector3d& normal) {
  if (!(normal.norm() > 0.0)) throw Error("rigid-plane contact: the normal is zero");
  return std::make_unique<RigidPlane>(point, normal);
}

std::unique_ptr<RigidSurface> make_rigid_cylinder(const Eigen::Vector3d& point,
                                                  const Eigen::Vector3d& axis, double radius,
                                                  bool outside) {
  if (!(radius > 0.0)) throw Error("rigid-cylinder contact: the radius must be > 0");
  if (!(axis.norm() > 0.0)) throw Error("rigid-cylinder contact: the axis is zero");
  return std::make_unique<RigidCylinder>(point, axis, radius, outside);
}

Contact::Contact(ContactOptions options) : options_(std::move(options)) {
  if (!(options_.penalty > 0.0) || !std::isfinite(options_.penalty))
    throw Error(options_.name + ": the penalty must be finite and > 0");
}

ContactSummary Contact::summary(const Eigen::VectorXd& u) const {
  ContactSummary s;
  for (const ContactPoint& p : points(u)) {
    ++s.points;
    if (p.pressure > 0.0) ++s.active_points;
    s.force += p.pressure * p.weight * p.normal;
    s.max_penetration = std::max(s.max_penetration, -p.gap);
  }
  return s;
}

double Contact::update_multipliers(const Eigen::VectorXd& u) {
  const std::vector<ContactPoint> pts = points(u);
  double worst = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    // Penetration where the point presses; a point lifted off (p = 0) has a gap, no error.
    if (pts[k].pressure > 0.0) worst = std::max(worst, -pts[k].gap);
    lambda_[k] = pts[k].pressure;
  }
  return worst;
}

std::shared_ptr<Contact> make_rigid_contact(const Model& model, const std::string& group,
                                            std::shared_ptr<const RigidSurface> surface,
                                            ContactOptions options) {
  return std::make_shared<RigidContact>(model, group, std::move(surface), std::move(options));
}

double mean_facet_size(const Mesh& mesh, const std::string& group) {
  const PhysicalGroup& g = mesh.group(group);
  double sum = 0.0;
  std::size_t count = 0;
  auto X = [&](std::size_t n) {
    return Eigen::Vector3d(mesh.nodes[n][0], mesh.nodes[n][1], mesh.nodes[n][2]);
  };
  for (const auto& blk : g.blocks) {
    const auto npe = static_cast<std::size_t>(nodes_per_element(blk.type));
    const int corners = blk.type == ElementType::line2 || blk.type == ElementType::line3 ? 2
                        : blk.type == ElementType::quad4 || blk.type == ElementType::quad8 ||
                                blk.type == ElementType::quad9
                            ? 4
                            : 3;
    for (std::size_t e = 0; e < blk.ids.size(); ++e) {
      const std::size_t* c = blk.connectivity.data() + e * npe;
      if (corners == 2) {
        sum += (X(c[1]) - X(c[0])).norm();
      } else {
        double area = 0.0;  // fan of the corner polygon
        for (int k = 1; k + 1 < corners; ++k)
          area += 0.5 * (X(c[k]) - X(c[0])).cross(X(c[k + 1]) - X(c[0])).norm();
        sum += std::sqrt(area);
      }
      ++count;
    }
  }
  if (count == 0) throw Error("group `" + group + "` has no facets");
  return sum / static_cast<double>(count);
}

}  // namespace partita::fem
