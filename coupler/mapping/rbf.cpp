// Radial basis function interpolation with the linear polynomial, as an augmented
// (saddle-point) system (Lindner, Mehl & Uekermann 2017, "Radial basis function interpolation
// for black-box multi-physics simulations", Coupled Problems 2017; de Boer et al. 2007;
// Wendland 2005, "Scattered Data Approximation").
//
// With system points y_1..y_n (src), values f and the polynomial basis q_1..q_m (1 and the
// determined linear directions), the interpolant s(x) = sum_j alpha_j phi(|x - y_j|) +
// sum_k beta_k q_k(x) solves
//     [ Phi  P ] [alpha]   [f]         Phi_ij = phi(|y_i - y_j|),  P_ik = q_k(y_i),
//     [ P^T  0 ] [beta ] = [0],
// the second row making alpha orthogonal to the polynomials (so that a linear f is reproduced
// by beta alone, alpha = 0, exactly). At the dst points x_l: out = [Phi_e Q_e] A^{-1} [f; 0]
// with (Phi_e)_lj = phi(|x_l - y_j|), (Q_e)_lk = q_k(x_l). So M = [Phi_e Q_e] A^{-1} [I; 0].
// A is symmetric, so M^T = [I 0] A^{-1} [Phi_e Q_e]^T needs the same factorization.
//
// Coordinates are shifted to the src centroid and divided by the src extent (largest side of
// the bounding box), so that Phi and P have entries of order one and the dense LU keeps its
// digits. The thin-plate spline is invariant to that scaling: phi(s r) = s^2 phi(r) +
// s^2 log(s) r^2, and sum_j alpha_j |x - y_j|^2 is a constant when P^T alpha = 0.
//
// Thin-plate spline in 3D: r^2 log r is the 2D biharmonic kernel, but it is conditionally
// positive definite of order 2 in every dimension (Wendland 2005, thin-plate splines), so with the
// linear polynomial the 3D system is uniquely solvable too; preCICE uses the same form in 3D.
//
// Degenerate point sets: all points on a line in 2D (a straight flag edge), on a plane or a line
// in 3D. Then P has dependent columns and A is singular. The rank of P is found from the
// singular values of the centred coordinates (the constant column is orthogonal to them, so
// rank P = 1 + their rank); a direction whose singular value is below 1e-8 of the largest (the
// set is flatter than 1e-8 of its size in that direction) is dropped, and the polynomial keeps
// 1 and the remaining principal directions. A linear field is still reproduced on such a set:
// along the dropped direction it has no variation the points could see.
#include <Eigen/SparseLU>
#include <chrono>
#include <cmath>
#include <sstream>

#include "operators.hpp"
#include "partita/common/error.hpp"
#include "search.hpp"

namespace partita::coupler::mapping::detail {

namespace {

std::string point_text(const double* x, int dim) {
  std::ostringstream s;
  s.precision(10);
  s << "(" << x[0] << ", " << x[1];
  if (dim == 3) s << ", " << x[2];
  s << ")";
  return s.str();
}

// Relative singular value below which a polynomial direction counts as not determined.
constexpr double kDegenerateDirection = 1e-8;

}  // namespace

struct RbfOperator::Impl {
  Method method = Method::rbf_thin_plate;
  int dim = 2;
  std::size_t n = 0, m = 0;    // src, dst points
  Eigen::VectorXd centre;      // m, src centroid
  double scale = 1.0;          // m, src extent
  Eigen::MatrixXd directions;  // dim x (terms - 1): the kept linear directions
  int terms = 0;               // polynomial terms (0 without polynomial)
  double rho = 0.0;            // support radius, scaled coordinates
  bool use_sparse = false;
  // dense: the operator itself, m x n
  Eigen::MatrixXd dense;
  // sparse: the factorization and the evaluation matrices
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
  Eigen::SparseMatrix<double, Eigen::RowMajor> phi_eval;  // m x n
  Eigen::MatrixXd q_eval;                                 // m x terms

  double phi(double r2) const {
    if (method == Method::rbf_thin_plate) return r2 > 0.0 ? 0.5 * r2 * std::log(r2) : 0.0;
    const double t = std::sqrt(r2) / rho;  // Wendland C2
    if (t >= 1.0) return 0.0;
    const double u = 1.0 - t;
    return u * u * u * u * (4.0 * t + 1.0);
  }
  Eigen::MatrixXd scaled(const PointCloud& c) const {
    Eigen::MatrixXd y(static_cast<Eigen::Index>(c.points()), dim);
    for (std::size_t i = 0; i < c.points(); ++i)
      for (int d = 0; d < dim; ++d)
        y(static_cast<Eigen::Index>(i), d) =
            (c.coords[i * static_cast<std::size_t>(dim) + static_cast<std::size_t>(d)] -
             centre(d)) /
            scale;
    return y;
  }
  Eigen::MatrixXd polynomial(const Eigen::MatrixXd& y) const {
    Eigen::MatrixXd q(y.rows(), terms);
    if (terms == 0) return q;
    q.col(0).setOnes();
    if (terms > 1) q.rightCols(terms - 1) = y * directions;
    return q;
  }
  void setup_geometry(const PointCloud& src, const Options& options, const std::string& src_name);
  void factor_dense(const Eigen::MatrixXd& ys, const Eigen::MatrixXd& yd);
  void factor_sparse(const Eigen::MatrixXd& ys, const Eigen::MatrixXd& yd);
};

void RbfOperator::Impl::setup_geometry(const PointCloud& src, const Options& options,
                                       const std::string& src_name) {
  centre = Eigen::VectorXd::Zero(dim);
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(dim, INFINITY), upper = -lower;
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < dim; ++d) {
      const double x = src.coords[i * static_cast<std::size_t>(dim) + static_cast<std::size_t>(d)];
      centre(d) += x / static_cast<double>(n);
      lower(d) = std::min(lower(d), x);
      upper(d) = std::max(upper(d), x);
    }
  scale = (upper - lower).maxCoeff();
  if (!(scale > 0.0)) scale = 1.0;  // a single point: any length will do

  // Coinciding points make two rows of A equal. "Coinciding" is closer than 1e-12 of the extent,
  // near the round-off of the scaled coordinates. The same search gives the spacing for the
  // automatic support radius.
  const KdTree tree(src.coords.data(), n, dim);
  double spacing = 0.0;
  for (std::size_t i = 0; i < n && n > 1; ++i) {
    const double* x = &src.coords[i * static_cast<std::size_t>(dim)];
    double d2 = 0.0;
    const std::uint32_t j = tree.nearest(x, &d2, static_cast<std::uint32_t>(i));
    if (std::sqrt(d2) <= 1e-12 * scale)
      throw ConfigError(src_name + " has points " + std::to_string(std::min<std::size_t>(i, j)) +
                        " and " + std::to_string(std::max<std::size_t>(i, j)) + " at " +
                        point_text(x, dim) +
                        " (closer than 1e-12 of the mesh size): RBF mapping needs distinct points "
                        "(its matrix would be singular). Remove the duplicate point.");
    spacing = std::max(spacing, std::sqrt(d2));
  }
  if (method == Method::rbf_wendland_c2) {
    const double r = options.support_radius > 0.0 ? options.support_radius
                                                  : kAutoSupportFactor * (n > 1 ? spacing : scale);
    rho = r / scale;
  }

  terms = 0;
  if (!options.polynomial) return;
  const Eigen::MatrixXd y = scaled(src);
  terms = 1;
  if (n < 2) return;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(y, Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  int kept = 0;
  for (int k = 0; k < s.size(); ++k)
    if (s(k) > kDegenerateDirection * s(0)) ++kept;
  directions = svd.matrixV().leftCols(kept);
  terms = 1 + kept;
}

void RbfOperator::Impl::factor_dense(const Eigen::MatrixXd& ys, const Eigen::MatrixXd& yd) {
  const auto ni = static_cast<Eigen::Index>(n), mi = static_cast<Eigen::Index>(m);
  const Eigen::Index size = ni + terms;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(size, size);
  for (Eigen::Index j = 0; j < ni; ++j)
    for (Eigen::Index i = j; i < ni; ++i)
      a(i, j) = a(j, i) = phi((ys.row(i) - ys.row(j)).squaredNorm());
  const Eigen::MatrixXd p = polynomial(ys);
  a.topRightCorner(ni, terms) = p;
  a.bottomLeftCorner(terms, ni) = p.transpose();
  // The transposed evaluation matrix [Phi_e Q_e]^T, size x m, column by column.
  Eigen::MatrixXd et(size, mi);
  const Eigen::MatrixXd qe = polynomial(yd);
  for (Eigen::Index l = 0; l < mi; ++l) {
    for (Eigen::Index j = 0; j < ni; ++j) et(j, l) = phi((yd.row(l) - ys.row(j)).squaredNorm());
    et.block(ni, l, terms, 1) = qe.row(l).transpose();
  }
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(a);
  const double rcond = lu.rcond();
  if (!(rcond > 1e-15))
    throw NumericalError("RBF mapping: the interpolation matrix of " + std::to_string(n) +
                         " points is singular to working precision (reciprocal condition " +
                         std::to_string(rcond) +
                         "). Points nearly coincide, or the Wendland support radius is much "
                         "larger than the mesh; set a smaller support_radius.");
  dense = lu.solve(et).topRows(ni).transpose();
}

void RbfOperator::Impl::factor_sparse(const Eigen::MatrixXd& ys, const Eigen::MatrixXd& yd) {
  const auto ni = static_cast<Eigen::Index>(n), mi = static_cast<Eigen::Index>(m);
  const Eigen::Index size = ni + terms;
  // Neighbour search in scaled coordinates (the tree needs point-major storage).
  const RowBlock ysr = ys, ydr = yd;
  const KdTree tree(ysr.data(), n, dim);
  std::vector<Eigen::Triplet<double>> t;
  std::vector<std::uint32_t> near;
  const Eigen::MatrixXd p = polynomial(ys);
  for (Eigen::Index i = 0; i < ni; ++i) {
    near.clear();
    tree.within(ysr.row(i).data(), rho, near);
    for (const std::uint32_t j : near)
      t.emplace_back(static_cast<int>(i), static_cast<int>(j),
                     phi((ys.row(i) - ys.row(j)).squaredNorm()));
    for (int k = 0; k < terms; ++k) {
      t.emplace_back(static_cast<int>(i), static_cast<int>(ni + k), p(i, k));
      t.emplace_back(static_cast<int>(ni + k), static_cast<int>(i), p(i, k));
    }
  }
  Eigen::SparseMatrix<double> a(size, size);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  lu.analyzePattern(a);
  lu.factorize(a);
  if (lu.info() != Eigen::Success)
    throw NumericalError("RBF mapping: the sparse LU of the Wendland C2 matrix of " +
                         std::to_string(n) + " points failed (" + lu.lastErrorMessage() +
                         "). Points nearly coincide; check the mesh.");
  t.clear();
  for (Eigen::Index l = 0; l < mi; ++l) {
    near.clear();
    tree.within(ydr.row(l).data(), rho, near);
    for (const std::uint32_t j : near)
      t.emplace_back(static_cast<int>(l), static_cast<int>(j),
                     phi((yd.row(l) - ys.row(j)).squaredNorm()));
  }
  phi_eval.resize(mi, ni);
  phi_eval.setFromTriplets(t.begin(), t.end());
  q_eval = polynomial(yd);
}

RbfOperator::RbfOperator(const PointCloud& src, const PointCloud& dst, const Options& options,
                         const std::string& src_name, const std::string& dst_name)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.method = options.method;
  s.dim = src.dim;
  s.n = src.points();
  s.m = dst.points();
  s.setup_geometry(src, options, src_name);
  const Eigen::MatrixXd ys = s.scaled(src), yd = s.scaled(dst);
  if (options.method == Method::rbf_wendland_c2 && !options.polynomial) {
    // Without the constant term a point with no src point within the support gets 0.
    const RowBlock ysr = ys, ydr = yd;
    const KdTree tree(ysr.data(), s.n, s.dim);
    for (std::size_t l = 0; l < s.m; ++l) {
      double d2 = 0.0;
      tree.nearest(ydr.row(static_cast<Eigen::Index>(l)).data(), &d2);
      if (std::sqrt(d2) >= s.rho)
        throw ConfigError(
            dst_name + " has point " + std::to_string(l) + " at " +
            point_text(&dst.coords[l * static_cast<std::size_t>(s.dim)], s.dim) +
            " with no point of " + src_name + " within the Wendland support radius " +
            std::to_string(s.rho * s.scale) +
            " m, so it would get 0. Increase support_radius or set polynomial = true.");
    }
  }
  s.use_sparse = options.method == Method::rbf_wendland_c2 &&
                 (options.solver == RbfSolver::sparse ||
                  (options.solver == RbfSolver::automatic && s.n > kDenseRbfLimit));
  if (!s.use_sparse && s.n > kMaxDenseRbfPoints)
    throw ConfigError(
        to_string(options.method) + " on " + std::to_string(s.n) + " points of " + src_name +
        " needs a dense " + std::to_string(s.n) + "^2 system (" +
        std::to_string(16.0 * static_cast<double>(s.n) * static_cast<double>(s.n) / 1e9) +
        " GB); the limit is " + std::to_string(kMaxDenseRbfPoints) +
        " points. Use rbf-wendland-c2 (sparse) or nearest-projection.");
  if (s.use_sparse)
    s.factor_sparse(ys, yd);
  else
    s.factor_dense(ys, yd);
}

RbfOperator::~RbfOperator() = default;

void RbfOperator::forward(const ConstValues& in, Values& out) const {
  const Impl& s = *impl_;
  if (!s.use_sparse) {
    out.noalias() = s.dense * in;
    return;
  }
  const auto ni = static_cast<Eigen::Index>(s.n);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(ni + s.terms, in.cols());
  rhs.topRows(ni) = in;
  const Eigen::MatrixXd coef = s.lu.solve(rhs);
  out.noalias() = s.phi_eval * coef.topRows(ni);
  if (s.terms > 0) out.noalias() += s.q_eval * coef.bottomRows(s.terms);
}

void RbfOperator::transposed(const ConstValues& in, Values& out) const {
  const Impl& s = *impl_;
  if (!s.use_sparse) {
    out.noalias() = s.dense.transpose() * in;
    return;
  }
  const auto ni = static_cast<Eigen::Index>(s.n);
  Eigen::MatrixXd rhs(ni + s.terms, in.cols());
  rhs.topRows(ni) = s.phi_eval.transpose() * in;
  if (s.terms > 0) rhs.bottomRows(s.terms) = s.q_eval.transpose() * in;
  const Eigen::MatrixXd coef = s.lu.solve(rhs);  // A = A^T
  out = coef.topRows(ni);
}

double RbfOperator::support_radius() const { return impl_->rho * impl_->scale; }
int RbfOperator::polynomial_terms() const { return impl_->terms; }
bool RbfOperator::sparse() const { return impl_->use_sparse; }

}  // namespace partita::coupler::mapping::detail
