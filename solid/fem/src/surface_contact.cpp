// Two boundary curves against each other in 2D (contact.hpp, make_surface_contact): the slave
// curve's quadrature points projected on the master curve's facets (line2 or line3, with their
// own shape functions M_b(xi), xi in [-1, 1], so that a quadratic master passes the patch test).
//
// Closest point: xi solves (x_s - x(xi)) . x'(xi) = 0 (Newton), x(xi) = sum_b M_b x_b; the
// outward normal n = (t_y, -t_x) for a facet that has the master body on its left (flipped
// otherwise), t = x' / L, L = |x'|; the gap g = (x_s - x(xi)) . n. Its gradient (the variation of
// xi and of n drop out at the closest point) and its Hessian, with
//   A(dz) = t . (dx_s - sum_b M_b dx_b),   B(dz) = n . sum_b M_b' dx_b,
//   C = n . x'',   D = L^2 - g C:
//   dg = n . (dx_s - sum_b M_b dx_b),
//   d2g = -(C / D) A A^T - (L / D) (A B^T + B A^T) - (g / D) B B^T
// (from dn = -t n^T dx' / L and the closest-point condition's dxi = (L A + g B) / D; for a
// straight facet C = 0 and this is the node-to-segment form of Wriggers, Computational Contact
// Mechanics, 2nd ed., sec. 9.1.1). The point's facet is the one its projection falls on with the
// smallest |g|; a point that projects on no facet (beyond a convex corner or the master's end)
// is not in contact.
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

// A master facet: its nodes in gmsh order (line2: ends; line3: ends, midside) and the side of
// the master body.
struct MasterFacet {
  std::vector<std::size_t> nodes;
  double sign = 1.0;  // n = sign (t_y, -t_x) points out of the master body
};

// M_b, M_b' and M_b'' of line2 / line3 at xi (gmsh order: end0, end1, mid).
void line_shapes(std::size_t n, double xi, double* M, double* dM, double* ddM) {
  if (n == 2) {
    M[0] = 0.5 * (1 - xi), M[1] = 0.5 * (1 + xi);
    dM[0] = -0.5, dM[1] = 0.5;
    ddM[0] = ddM[1] = 0.0;
  } else {
    M[0] = 0.5 * xi * (xi - 1), M[1] = 0.5 * xi * (xi + 1), M[2] = 1 - xi * xi;
    dM[0] = xi - 0.5, dM[1] = xi + 0.5, dM[2] = -2 * xi;
    ddM[0] = 1.0, ddM[1] = 1.0, ddM[2] = -2.0;
  }
}

struct Projection {
  int facet = -1;
  double xi = 0.0, g = 0.0, L = 0.0, C = 0.0;
  Vec2 t, n;
  double M[3], dM[3], ddM[3];
};

class SurfaceContact final : public Contact {
 public:
  SurfaceContact(const Model& model, const std::string& slave, const std::string& master,
                 ContactOptions options)
      : Contact(std::move(options)),
        model_(model),
        slave_(detail::contact_facets(model, slave, options_.name)) {
    if (model.dim() != 2)
      throw Error(options_.name +
                  ": surface-to-surface contact is implemented in 2D only "
                  "(so far); use a rigid-plane or rigid-cylinder contact in 3D");
    // The master's facets in group order, oriented by Model::boundary_segments (which splits a
    // line3 into two segments, counterclockwise about the body).
    const auto facets = detail::contact_facets(model, master, options_.name);
    const auto segments = model.boundary_segments(master);
    std::size_t k = 0;
    for (const auto& f : facets) {
      MasterFacet m{f.nodes, 1.0};
      if (f.nodes.size() > 3) throw Error(options_.name + ": master facets must be line2 or line3");
      m.sign = segments.at(k)[0] == f.nodes[0] ? 1.0 : -1.0;
      k += f.nodes.size() - 1;
      master_.push_back(std::move(m));
    }
    std::size_t n = 0;
    for (const auto& f : slave_) n += f.weight.size();
    lambda_.assign(n, 0.0);
    // Candidates: master facets within search_distance of a slave facet (bounding boxes in the
    // reference configuration), not sharing a node with it (a body against itself).
    const auto& X = model.mesh().nodes;
    candidates_.resize(slave_.size());
    const double s = options_.search_distance;
    auto box = [&](const std::vector<std::size_t>& nodes, Vec2& lo, Vec2& hi) {
      lo = Vec2::Constant(std::numeric_limits<double>::max());
      hi = -lo;
      for (std::size_t nd : nodes)
        for (int c = 0; c < 2; ++c) {
          lo(c) = std::min(lo(c), X[nd][c]);
          hi(c) = std::max(hi(c), X[nd][c]);
        }
    };
    for (std::size_t i = 0; i < slave_.size(); ++i) {
      Vec2 lo, hi, mlo, mhi;
      box(slave_[i].nodes, lo, hi);
      for (std::size_t j = 0; j < master_.size(); ++j) {
        box(master_[j].nodes, mlo, mhi);
        bool near = true;
        for (int c = 0; c < 2; ++c) near = near && mlo(c) <= hi(c) + s && mhi(c) >= lo(c) - s;
        if (near && !shares_node(i, j)) candidates_[i].push_back(static_cast<int>(j));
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
        if (pr.facet < 0) continue;
        const double p = lambda_[k] - options_.penalty * pr.g;
        if (p < 0.0) continue;
        const double w = fa.weight[q];
        const double* N = fa.N.data() + q * n;
        const std::size_t nm = master_[static_cast<std::size_t>(pr.facet)].nodes.size();
        // Local DOFs: the slave facet's nodes, then the master facet's.
        const auto m = static_cast<Eigen::Index>(2 * (n + nm));
        Eigen::VectorXd G = Eigen::VectorXd::Zero(m), A = G, B = G;
        for (std::size_t a = 0; a < n; ++a) {
          G.segment<2>(static_cast<Eigen::Index>(2 * a)) = N[a] * pr.n;
          A.segment<2>(static_cast<Eigen::Index>(2 * a)) = N[a] * pr.t;
        }
        for (std::size_t b = 0; b < nm; ++b) {
          const auto r = static_cast<Eigen::Index>(2 * (n + b));
          G.segment<2>(r) = -pr.M[b] * pr.n;
          A.segment<2>(r) = -pr.M[b] * pr.t;
          B.segment<2>(r) = pr.dM[b] * pr.n;
        }
        const std::vector<int> dofs = local_dofs(i, pr.facet);
        for (Eigen::Index r = 0; r < m; ++r) f(dofs[static_cast<std::size_t>(r)]) -= w * p * G(r);
        if (!K) continue;
        const double D = pr.L * pr.L - pr.g * pr.C;
        const Eigen::MatrixXd H = -(pr.C / D) * A * A.transpose() -
                                  (pr.L / D) * (A * B.transpose() + B * A.transpose()) -
                                  (pr.g / D) * B * B.transpose();
        const Eigen::MatrixXd Ke = w * (options_.penalty * G * G.transpose() - p * H);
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
        if (pr.facet >= 0) {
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
  bool shares_node(std::size_t slave, std::size_t master) const {
    const auto& sn = slave_[slave].nodes;
    for (std::size_t nd : master_[master].nodes)
      if (std::find(sn.begin(), sn.end(), nd) != sn.end()) return true;
    return false;
  }
  std::vector<int> local_dofs(std::size_t facet, int master) const {
    std::vector<int> dofs = slave_[facet].dofs;
    for (std::size_t nd : master_[static_cast<std::size_t>(master)].nodes)
      for (int c = 0; c < 2; ++c) dofs.push_back(static_cast<int>(2 * nd) + c);
    return dofs;
  }
  // The closest point of xs on master facet j (Newton on (x_s - x(xi)) . x'(xi) = 0 from the
  // chord's projection; one step for a straight facet). facet = -1 when it falls outside.
  Projection project_on(int j, const Vec2& xs, const Eigen::VectorXd& u) const {
    const MasterFacet& mf = master_[static_cast<std::size_t>(j)];
    const std::size_t nm = mf.nodes.size();
    Vec2 y[3];
    for (std::size_t b = 0; b < nm; ++b) y[b] = node_x(mf.nodes[b], u);
    Projection pr;
    const Vec2 chord = y[1] - y[0];
    const double l2 = chord.squaredNorm();
    if (!(l2 > 0.0))
      throw NumericalError(options_.name + ": a master facet collapsed to zero length");
    double xi = 2.0 * (xs - y[0]).dot(chord) / l2 - 1.0;
    Vec2 x, dx, ddx;
    for (int it = 0; it < 25; ++it) {
      line_shapes(nm, xi, pr.M, pr.dM, pr.ddM);
      x.setZero(), dx.setZero(), ddx.setZero();
      for (std::size_t b = 0; b < nm; ++b) {
        x += pr.M[b] * y[b];
        dx += pr.dM[b] * y[b];
        ddx += pr.ddM[b] * y[b];
      }
      const Vec2 r = xs - x;
      const double phi = r.dot(dx), dphi = r.dot(ddx) - dx.squaredNorm();
      const double step = -phi / dphi;
      xi += step;
      if (std::abs(step) < 1e-14 || nm == 2) break;
      if (std::abs(xi) > 3.0) return pr;  // far outside the facet: not its point
    }
    if (xi < -1.0 || xi > 1.0) return pr;
    line_shapes(nm, xi, pr.M, pr.dM, pr.ddM);
    x.setZero(), dx.setZero(), ddx.setZero();
    for (std::size_t b = 0; b < nm; ++b) {
      x += pr.M[b] * y[b];
      dx += pr.dM[b] * y[b];
      ddx += pr.ddM[b] * y[b];
    }
    pr.L = dx.norm();
    pr.t = dx / pr.L;
    pr.n = mf.sign * Vec2(pr.t(1), -pr.t(0));
    pr.xi = xi;
    pr.g = (xs - x).dot(pr.n);
    pr.C = pr.n.dot(ddx);
    pr.facet = j;
    return pr;
  }
  // The facet of slave facet `facet`'s point at xs: among the candidates the projection inside
  // a facet with the smallest |g|, no deeper than the facet's chord behind it (the far side of
  // the master body is not a contact). A point that projects on no candidate but penetrates
  // another master facet is an error: the pattern lacks the pair.
  Projection project(std::size_t facet, const Vec2& xs, const Eigen::VectorXd& u) const {
    Projection best;
    double best_abs = std::numeric_limits<double>::infinity();
    for (int j : candidates_[facet]) {
      const Projection pr = project_on(j, xs, u);
      if (pr.facet < 0 || pr.g < -2.0 * pr.L) continue;
      if (std::abs(pr.g) < best_abs) {
        best_abs = std::abs(pr.g);
        best = pr;
      }
    }
    if (best.facet >= 0) return best;
    const auto& cand = candidates_[facet];
    for (int j = 0; j < static_cast<int>(master_.size()); ++j) {
      if (std::find(cand.begin(), cand.end(), j) != cand.end() ||
          shares_node(facet, static_cast<std::size_t>(j)))
        continue;
      const Projection pr = project_on(j, xs, u);
      if (pr.facet >= 0 && pr.g < 0.0 && pr.g > -2.0 * pr.L) {
        throw NumericalError(
            options_.name +
            ": a slave point penetrates a master facet farther than "
            "`search_distance` (" +
            std::to_string(options_.search_distance) +
            " m) from its facet in the reference configuration; raise `search_distance`");
      }
    }
    return best;
  }

  const Model& model_;
  std::vector<detail::ContactFacet> slave_;
  std::vector<MasterFacet> master_;
  std::vector<std::vector<int>> candidates_;  // per slave facet
};

}  // namespace

std::shared_ptr<Contact> make_surface_contact(const Model& model, const std::string& slave,
                                              const std::string& master, ContactOptions options) {
  if (slave == master && options.name.empty()) options.name = "surface contact";
  return std::make_shared<SurfaceContact>(model, slave, master, std::move(options));
}

}  // namespace partita::fem
