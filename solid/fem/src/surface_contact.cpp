// Two boundary curves against each other in 2D (contact.hpp, make_surface_contact): the slave
// curve's quadrature points projected on the master curve's segments (straight, between
// consecutive nodes; a line3 facet is two segments, as Model::boundary_segments gives them).
//
// Gap of a slave point x_s to the segment (x_1, x_2), a = x_2 - x_1, l = |a|, t = a / l, the
// outward normal n = (t_y, -t_x) (the master body is on the segment's left), d = x_s - x_1:
//   xi = d.t / l,   g = d.n.
// Its derivatives in (d, a) (x_s, x_1, x_2 enter through d = x_s - x_1, a = x_2 - x_1):
//   dg/dd = n,   dg/da = -xi n   (so dg/dx_1 = -(1 - xi) n, dg/dx_2 = -xi n),
//   d2g/dd da = -t n^T / l,   d2g/da2 = xi (n t^T + t n^T) / l - g n n^T / l^2,   d2g/dd2 = 0,
// the closed-point projection's variation included (Wriggers, Computational Contact Mechanics,
// 2nd ed., sec. 9.1.1, written in these variables). The point's segment is the one its
// projection falls on (0 <= xi <= 1) with the smallest |g|; a point that projects on no
// segment (beyond a convex corner or the master's end) is not in contact.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "contact_facets.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/contact.hpp"

namespace partita::fem {

namespace {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

struct Projection {
  int segment = -1;
  double xi = 0.0, g = 0.0, l = 0.0;
  Vec2 t, n;
};

class SurfaceContact final : public Contact {
 public:
  SurfaceContact(const Model& model, const std::string& slave, const std::string& master,
                 ContactOptions options)
      : Contact(std::move(options)), model_(model),
        slave_(detail::contact_facets(model, slave, options_.name)) {
    if (model.dim() != 2)
      throw Error(options_.name + ": surface-to-surface contact is implemented in 2D only "
                                  "(so far); use a rigid-plane or rigid-cylinder contact in 3D");
    detail::contact_facets(model, master, options_.name);  // checks the group's dimension
    segments_ = model.boundary_segments(master);
    std::size_t n = 0;
    for (const auto& f : slave_) n += f.weight.size();
    lambda_.assign(n, 0.0);
    // Candidates: master segments within search_distance of a slave facet (bounding boxes in
    // the reference configuration), not sharing a node with it (a body against itself).
    const auto& X = model.mesh().nodes;
    candidates_.resize(slave_.size());
    const double s = options_.search_distance;
    for (std::size_t i = 0; i < slave_.size(); ++i) {
      Vec2 lo = Vec2::Constant(std::numeric_limits<double>::max()), hi = -lo;
      for (std::size_t nd : slave_[i].nodes)
        for (int c = 0; c < 2; ++c) {
          lo(c) = std::min(lo(c), X[nd][c]);
          hi(c) = std::max(hi(c), X[nd][c]);
        }
      for (std::size_t j = 0; j < segments_.size(); ++j) {
        bool near = true;
        for (int c = 0; c < 2; ++c) {
          const double a = X[segments_[j][0]][c], b = X[segments_[j][1]][c];
          near = near && std::min(a, b) <= hi(c) + s && std::max(a, b) >= lo(c) - s;
        }
        const auto& sn = slave_[i].nodes;
        const bool shared = std::find(sn.begin(), sn.end(), segments_[j][0]) != sn.end() ||
                            std::find(sn.begin(), sn.end(), segments_[j][1]) != sn.end();
        if (near && !shared) candidates_[i].push_back(static_cast<int>(j));
      }
    }
  }

  std::vector<std::vector<int>> couplings(const Model&) const override {
    std::vector<std::vector<int>> out;
    for (std::size_t i = 0; i < slave_.size(); ++i)
      for (int j : candidates_[i]) out.push_back(local_dofs(i, j));
    return out;
  }
  void bind(const Model& model) override { detail::bind_facets(model, slave_); }

  void add(const Eigen::VectorXd& u, Eigen::VectorXd& f, SparseMatrix* K) const override {
    std::size_t k = 0;
    for (std::size_t i = 0; i < slave_.size(); ++i) {
      const auto& fa = slave_[i];
      const std::size_t n = fa.nodes.size();
      for (std::size_t q = 0; q < fa.weight.size(); ++q, ++k) {
        const Eigen::Vector3d xs = detail::current_point(model_, fa, q, u);
        const Projection pr = project(i, xs.head<2>(), u);
        if (pr.segment < 0) continue;
        const double p = lambda_[k] - options_.penalty * pr.g;
        if (p < 0.0) continue;
        const double w = fa.weight[q];
        const double* N = fa.N.data() + q * n;
        // Local DOFs: slave facet nodes, then the segment's two nodes.
        const auto m = static_cast<Eigen::Index>(2 * (n + 2));
        Eigen::VectorXd G = Eigen::VectorXd::Zero(m);
        for (std::size_t a = 0; a < n; ++a) G.segment<2>(static_cast<Eigen::Index>(2 * a)) = N[a] * pr.n;
        G.segment<2>(m - 4) = -(1.0 - pr.xi) * pr.n;
        G.segment<2>(m - 2) = -pr.xi * pr.n;
        const std::vector<int> dofs = local_dofs(i, pr.segment);
        for (Eigen::Index r = 0; r < m; ++r) f(dofs[static_cast<std::size_t>(r)]) -= w * p * G(r);
        if (!K) continue;
        // Hessian in (x_s, x_1, x_2), then x_s = sum_a N_a x_a.
        const Mat2 Hda = -pr.t * pr.n.transpose() / pr.l;
        const Mat2 Haa = pr.xi * (pr.n * pr.t.transpose() + pr.t * pr.n.transpose()) / pr.l -
                         pr.g * pr.n * pr.n.transpose() / (pr.l * pr.l);
        Eigen::Matrix<double, 2, 6> Dd, Da;
        Dd << Mat2::Identity(), -Mat2::Identity(), Mat2::Zero();
        Da << Mat2::Zero(), -Mat2::Identity(), Mat2::Identity();
        const Eigen::Matrix<double, 6, 6> Hx = Dd.transpose() * Hda * Da +
                                               Da.transpose() * Hda.transpose() * Dd +
                                               Da.transpose() * Haa * Da;
        Eigen::MatrixXd T = Eigen::MatrixXd::Zero(6, m);
        for (std::size_t a = 0; a < n; ++a)
          T.block<2, 2>(0, static_cast<Eigen::Index>(2 * a)) = N[a] * Mat2::Identity();
        T.block<4, 4>(2, m - 4).setIdentity();
        const Eigen::MatrixXd Ke =
            w * (options_.penalty * G * G.transpose() - p * T.transpose() * Hx * T);
        std::vector<int> free(dofs.size());
        for (std::size_t r = 0; r < dofs.size(); ++r)
          free[r] = model_.free_index()[static_cast<std::size_t>(dofs[r])];
        detail::scatter(*K, free, Ke, options_.name);
      }
    }
  }

  std::vector<ContactPoint> points(const Eigen::VectorXd& u) const override {
    std::vector<ContactPoint> out;
    std::size_t k = 0;
    for (std::size_t i = 0; i < slave_.size(); ++i) {
      const auto& fa = slave_[i];
      for (std::size_t q = 0; q < fa.weight.size(); ++q, ++k) {
        ContactPoint cp;
        cp.X = fa.X[q];
        cp.x = detail::current_point(model_, fa, q, u);
        cp.weight = fa.weight[q];
        const Projection pr = project(i, cp.x.head<2>(), u);
        if (pr.segment >= 0) {
          cp.gap = pr.g;
          cp.normal.head<2>() = pr.n;
          cp.pressure = std::max(0.0, lambda_[k] - options_.penalty * pr.g);
        } else {
          cp.gap = std::numeric_limits<double>::infinity();
        }
        out.push_back(cp);
      }
    }
    return out;
  }

 private:
  Vec2 node_x(std::size_t node, const Eigen::VectorXd& u) const {
    const auto& X = model_.mesh().nodes[node];
    const auto i = static_cast<Eigen::Index>(2 * node);
    return Vec2(X[0] + u(i), X[1] + u(i + 1));
  }
  std::vector<int> local_dofs(std::size_t facet, int segment) const {
    std::vector<int> dofs = slave_[facet].dofs;
    for (std::size_t nd : segments_[static_cast<std::size_t>(segment)])
      for (int c = 0; c < 2; ++c) dofs.push_back(static_cast<int>(2 * nd) + c);
    return dofs;
  }
  Projection project_on(int j, const Vec2& xs, const Eigen::VectorXd& u) const {
    Projection pr;
    const auto& s = segments_[static_cast<std::size_t>(j)];
    const Vec2 x1 = node_x(s[0], u), a = node_x(s[1], u) - x1;
    pr.l = a.norm();
    if (!(pr.l > 0.0))
      throw NumericalError(options_.name + ": a master segment collapsed to zero length");
    pr.t = a / pr.l;
    pr.n = Vec2(pr.t(1), -pr.t(0));
    const Vec2 d = xs - x1;
    pr.xi = d.dot(pr.t) / pr.l;
    pr.g = d.dot(pr.n);
    pr.segment = j;
    return pr;
  }
  // The segment of slave facet `facet`'s point at xs: among the candidates the projection
  // inside a segment with the smallest |g|, no deeper than a segment length behind it (the far
  // side of the master body is not a contact). A point penetrating a segment that is not a
  // candidate is an error: the pattern lacks the pair.
  Projection project(std::size_t facet, const Vec2& xs, const Eigen::VectorXd& u) const {
    Projection best;
    double best_abs = std::numeric_limits<double>::infinity();
    for (int j : candidates_[facet]) {
      const Projection pr = project_on(j, xs, u);
      if (pr.xi < 0.0 || pr.xi > 1.0 || pr.g < -pr.l) continue;
      if (std::abs(pr.g) < best_abs) {
        best_abs = std::abs(pr.g);
        best = pr;
      }
    }
    if (best.segment >= 0) return best;
    // On no candidate: a penetrated non-candidate segment means the search region was too
    // small (otherwise the point would silently pass through the master body).
    const auto& cand = candidates_[facet];
    for (int j = 0; j < static_cast<int>(segments_.size()); ++j) {
      if (std::find(cand.begin(), cand.end(), j) != cand.end()) continue;
      const auto& s = segments_[static_cast<std::size_t>(j)];
      const auto& sn = slave_[facet].nodes;
      if (std::find(sn.begin(), sn.end(), s[0]) != sn.end() ||
          std::find(sn.begin(), sn.end(), s[1]) != sn.end())
        continue;
      const Projection pr = project_on(j, xs, u);
      if (pr.xi >= 0.0 && pr.xi <= 1.0 && pr.g < 0.0 && pr.g > -pr.l) {
        throw NumericalError(
            options_.name + ": a slave point penetrates a master segment farther than "
                            "`search_distance` (" + std::to_string(options_.search_distance) +
            " m) from its facet in the reference configuration; raise `search_distance`");
      }
    }
    return best;
  }

  const Model& model_;
  std::vector<detail::ContactFacet> slave_;
  std::vector<std::array<std::size_t, 2>> segments_;
  std::vector<std::vector<int>> candidates_;  // per slave facet
};

}  // namespace

std::shared_ptr<Contact> make_surface_contact(const Model& model, const std::string& slave,
                                              const std::string& master, ContactOptions options) {
  if (slave == master && options.name.empty()) options.name = "surface contact";
  return std::make_shared<SurfaceContact>(model, slave, master, std::move(options));
}

}  // namespace partita::fem
