#include "partita/fem/dynamic_solver.hpp"

#include <cmath>
#include <sstream>

#include "partita/common/error.hpp"

namespace partita::fem {

GeneralizedAlpha::GeneralizedAlpha(const Model& model, Eigen::VectorXd f_ext,
                                   const DynamicOptions& options)
    : model_(model), f_ext_(model.restrict_free(f_ext)), opt_(options) {
  if (!(opt_.time_step > 0.0)) throw Error("generalized-alpha: time_step must be > 0");
  if (!(opt_.rho_inf >= 0.0 && opt_.rho_inf <= 1.0))
    throw Error("generalized-alpha: rho_inf must be in [0, 1]");
  const double r = opt_.rho_inf;
  am_ = (2.0 * r - 1.0) / (r + 1.0);
  af_ = r / (r + 1.0);
  gamma_ = 0.5 - am_ + af_;
  beta_ = 0.25 * (1.0 - am_ + af_) * (1.0 - am_ + af_);
  M_ = model.mass();
  if (!model.symmetric() && opt_.linear_solver == LinearSolverKind::cholmod) {
    throw Error(
        "linear_solver = \"cholmod\" needs a symmetric tangent; follower pressure makes "
        "it unsymmetric: use \"umfpack\" or \"automatic\"");
  }
  solver_ = std::make_unique<SparseDirectSolver>(model.symmetric() ? opt_.linear_solver
                                                                   : LinearSolverKind::umfpack);
}

GeneralizedAlpha::~GeneralizedAlpha() = default;

void GeneralizedAlpha::set_follower_load(FollowerLoad load) {
  if (load && opt_.linear_solver == LinearSolverKind::cholmod)
    throw Error(
        "linear_solver = \"cholmod\" needs a symmetric tangent; a follower load (the coupled "
        "solid's participant.load = \"follower\") makes it unsymmetric: use \"umfpack\" or "
        "\"automatic\"");
  // A follower load switched on or off changes the Newton matrix's form (and maybe the solver):
  // a carried factorization is not used across that.
  if (static_cast<bool>(load) != static_cast<bool>(follower_)) carried_factorization_ = false;
  // The constructor chose CHOLMOD-first for a symmetric model: LU from here on.
  if (load && !follower_ && model_.symmetric())
    solver_ = std::make_unique<SparseDirectSolver>(LinearSolverKind::umfpack);
  follower_ = std::move(load);
}

void GeneralizedAlpha::start(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0) {
  u_ = u0;
  v_ = v0;
  const auto& fixed = model_.is_prescribed();
  for (Eigen::Index i = 0; i < u_.size(); ++i) {
    if (fixed[static_cast<std::size_t>(i)]) {
      u_(i) = model_.prescribed()(i);
      v_(i) = 0.0;
    }
  }
  Eigen::VectorXd f_int;
  model_.assemble(u_, f_int, nullptr, 1.0, model_.viscous() ? &v_ : nullptr);
  Eigen::VectorXd rhs = f_ext_ - model_.restrict_free(f_int);
  if (follower_) {
    Eigen::VectorXd g;
    follower_(u_, g, nullptr);
    rhs += model_.restrict_free(g);
  }
  SparseDirectSolver mass_solver(LinearSolverKind::automatic);
  mass_solver.factorize(M_);
  a_ = Eigen::VectorXd::Zero(u_.size());
  model_.add_free(mass_solver.solve(rhs), 1.0, a_);
  t_ = 0.0;
  step_ = 0;
  carried_factorization_ = false;
}

StepReport GeneralizedAlpha::step() {
  const double dt = opt_.time_step;
  const double c_a = 1.0 / (beta_ * dt * dt);  // d a_{n+1} / d u_{n+1}
  const Eigen::VectorXd un = u_, vn = v_, an = a_;
  // Predictor: constant velocity; u_{n+1} - u_n = dt v_n is also where a_{n+1} stays finite.
  Eigen::VectorXd u1 = un;
  model_.add_free(model_.restrict_free(vn) * dt, 1.0, u1);
  auto accel = [&](const Eigen::VectorXd& u) {
    return Eigen::VectorXd(c_a * (u - un - dt * vn) - (0.5 - beta_) / beta_ * an);
  };
  StepReport rep;
  rep.load_factor = t_ + dt;
  SparseMatrix& K = K_;
  SparseMatrix& G = G_;
  Eigen::VectorXd f_int, g;
  double scale = 0.0, last_rn = 0.0;
  bool converged = false;
  const bool keep = opt_.newton_matrix != NewtonMatrix::every_iteration;
  const bool across = opt_.newton_matrix == NewtonMatrix::kept_across_steps;
  // The solver holds a usable factorization: made in this step, or carried from an earlier one.
  bool factorized = across && carried_factorization_;
  const bool viscous = model_.viscous();
  for (int it = 0;; ++it) {
    const Eigen::VectorXd a1 = accel(u1);
    const Eigen::VectorXd ua = (1.0 - af_) * u1 + af_ * un;
    // v_{n+1-af}; d v_{n+1-af} / d u_{n+1-af} = gamma / (beta dt) (the (1-af) cancel).
    Eigen::VectorXd va;
    if (viscous) va = (1.0 - af_) * (vn + dt * ((1.0 - gamma_) * an + gamma_ * a1)) + af_ * vn;
    // The forces at ua, and their tangents into K and G when `tangent`.
    auto evaluate = [&](bool tangent) {
      model_.assemble(ua, f_int, tangent ? &K : nullptr, 1.0, viscous ? &va : nullptr,
                      gamma_ / (beta_ * dt));
      if (follower_) follower_(ua, g, tangent ? &G : nullptr);
    };
    // Modified Newton guesses that the kept factorization will do; a refactorization then
    // assembles again with the tangent.
    bool have_tangent = !(keep && factorized);
    evaluate(have_tangent);
    Eigen::VectorXd f_ext = f_ext_;
    if (follower_) f_ext += model_.restrict_free(g);
    const Eigen::VectorXd inertia = M_ * model_.restrict_free((1.0 - am_) * a1 + am_ * an);
    const Eigen::VectorXd r = inertia + model_.restrict_free(f_int) - f_ext;
    const double rn = r.norm();
    rep.residuals.push_back(rn);
    if (it == 0) scale = std::max({f_ext.norm(), inertia.norm(), rn});
    if (!std::isfinite(rn)) break;
    if (rn <= opt_.tolerance * scale) {
      a_ = a1;
      converged = true;
      break;
    }
    if (it >= opt_.max_iterations) break;
    // A carried factorization is tried once unchecked (there is no earlier residual in this
    // step); from then on the residual must contract.
    const bool reuse = keep && factorized && (it == 0 || rn <= opt_.reuse_contraction * last_rn);
    last_rn = rn;
    if (!reuse) {
      if (!have_tangent) evaluate(true);
      factorize_newton_matrix(c_a);
      factorized = true;
    }
    const Eigen::VectorXd du = solver_->solve(-r);
    model_.add_free(du, 1.0, u1);
    if (it > 0 && du.norm() <= opt_.displacement_tolerance * model_.restrict_free(u1).norm()) {
      a_ = accel(u1);  // accepted on the displacement criterion (round-off floor)
      converged = true;
      break;
    }
  }
  carried_factorization_ = across && factorized && converged;
  if (!converged) {
    std::ostringstream msg;
    msg << "generalized-alpha: Newton did not converge in time step " << step_ + 1
        << " (t = " << t_ + dt << " s); residual history:";
    for (double r : rep.residuals) msg << " " << r;
    msg << ". Likely causes: time step too large for the nonlinearity (reduce time_step), or "
           "an unstable structure";
    throw NewtonError(msg.str(), rep);
  }
  v_ = vn + dt * ((1.0 - gamma_) * an + gamma_ * a_);
  u_ = u1;
  t_ += dt;
  ++step_;
  return rep;
}

// S = (1-am) c_a M + (1-af) (K - G) = d r / d u_{n+1}, formed entry by entry (M, K and G share
// the model's pattern), and factorized.
void GeneralizedAlpha::factorize_newton_matrix(double c_a) {
  if (!same_pattern(S_, M_)) S_ = M_;
  if (!same_pattern(K_, M_) || (follower_ && !same_pattern(G_, M_)))
    throw Error("internal: generalized-alpha: the tangent left the model's sparsity pattern");
  const double cm = (1.0 - am_) * c_a, ck = 1.0 - af_;
  const double* m = M_.valuePtr();
  const double* k = K_.valuePtr();
  double* s = S_.valuePtr();
  const auto nnz = static_cast<std::size_t>(M_.nonZeros());
  if (follower_) {
    const double* gv = G_.valuePtr();
    for (std::size_t i = 0; i < nnz; ++i) s[i] = cm * m[i] + ck * (k[i] - gv[i]);
  } else {
    for (std::size_t i = 0; i < nnz; ++i) s[i] = cm * m[i] + ck * k[i];
  }
  solver_->factorize(S_);
}

int GeneralizedAlpha::symbolic_analyses() const { return solver_->symbolic_analyses(); }
int GeneralizedAlpha::factorizations() const { return solver_->factorizations(); }

}  // namespace partita::fem
