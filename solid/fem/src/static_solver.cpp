#include "partita/fem/static_solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace partita::fem {

namespace {

std::string history(const std::vector<double>& r) {
  std::ostringstream s;
  s.precision(3);
  s << std::scientific;
  for (std::size_t i = 0; i < r.size(); ++i) s << (i ? ", " : "") << r[i];
  return s.str();
}

}  // namespace

StaticResult solve_static(const Model& model, const StaticLoads& loads, const StaticOptions& opt,
                          const StepObserver& observer) {
  if (opt.load_steps < 1) throw Error("load_steps must be >= 1");
  StaticResult out;
  const auto n = static_cast<Eigen::Index>(model.num_dofs());
  out.u = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd f_ext_free = model.restrict_free(loads.force);
  // Statics has no velocities, so only follower pressure makes the tangent unsymmetric.
  const bool symmetric = !model.has_follower_pressure();
  if (!symmetric && opt.linear_solver == LinearSolverKind::cholmod) {
    throw Error(
        "linear_solver = \"cholmod\" needs a symmetric tangent; follower pressure makes "
        "it unsymmetric: use \"umfpack\" or \"automatic\"");
  }
  SparseDirectSolver solver(symmetric ? opt.linear_solver : LinearSolverKind::umfpack);
  SparseMatrix K;
  Eigen::VectorXd f_int, f_trial;
  const auto& fixed = model.is_prescribed();

  for (int step = 1; step <= opt.load_steps; ++step) {
    StepReport rep;
    rep.load_factor = static_cast<double>(step) / opt.load_steps;
    const double lam = rep.load_factor;
    for (Eigen::Index i = 0; i < n; ++i)
      if (fixed[static_cast<std::size_t>(i)]) out.u(i) = lam * model.prescribed()(i);

    auto residual = [&](const Eigen::VectorXd& u, Eigen::VectorXd& f, SparseMatrix* Kp) {
      model.assemble(u, f, Kp, lam);
      return Eigen::VectorXd(model.restrict_free(f) - lam * f_ext_free);
    };
    Eigen::VectorXd r = residual(out.u, f_int, &K);
    const double scale = std::max(lam * f_ext_free.norm(), r.norm());
    bool converged = false;
    for (int it = 0;; ++it) {
      const double rn = r.norm();
      rep.residuals.push_back(rn);
      if (!std::isfinite(rn)) {
        throw NewtonError("Newton: the residual became " + std::to_string(rn) + " in load step " +
                              std::to_string(step) + "; history: " + history(rep.residuals),
                          rep);
      }
      if (rn <= opt.tolerance * scale || scale == 0.0) {
        converged = true;
        break;
      }
      if (it >= opt.max_iterations) break;
      solver.factorize(K);
      const Eigen::VectorXd du = solver.solve(-r);
      // Round-off floor: the residual cannot drop below ~eps |K| |u| (large element forces
      // cancelling to a small load), so a correction below displacement_tolerance |u| ends
      // the iteration too (Wriggers sec. 5.1, displacement criterion).
      const double u_norm = model.restrict_free(out.u).norm();
      if (it > 0 && du.norm() <= opt.displacement_tolerance * u_norm) {
        model.add_free(du, 1.0, out.u);
        r = residual(out.u, f_int, &K);
        rep.residuals.push_back(r.norm());
        converged = true;
        break;
      }

      // Line search on the energy derivative R(alpha) = du . r(u + alpha du), R(0) = -du.K du
      // (Bonet & Wood, 2nd ed., sec. 9.5.3): keep the full step when |R(1)| <= 0.5 |R(0)|,
      // otherwise take the zero of the interpolant R(a) ~ R0 (1 - a) + R1 a^2. An inverted
      // element at the trial state halves alpha instead.
      const double R0 = du.dot(r);
      double alpha = 1.0;
      Eigen::VectorXd u_trial;
      Eigen::VectorXd r_trial;
      int tries = 0;
      for (;; ++tries) {
        u_trial = out.u;
        model.add_free(du, alpha, u_trial);
        try {
          r_trial = residual(u_trial, f_trial, nullptr);
        } catch (const InvertedElementError&) {
          if (opt.line_search == LineSearch::none || tries >= opt.max_backtracks) throw;
          alpha *= 0.5;
          continue;
        }
        if (opt.line_search == LineSearch::none || tries > 0 || R0 >= 0.0) break;
        const double ratio = du.dot(r_trial) / R0;  // R(1)/R(0)
        if (std::abs(ratio) <= 0.5) break;
        double a = ratio < 0.0 ? (1.0 - std::sqrt(1.0 - 4.0 * ratio)) / (2.0 * ratio) : 0.5 / ratio;
        a = std::clamp(a, 0.1, 1.0);
        if (a == 1.0) break;
        alpha = a;
      }
      rep.backtracks += tries;
      out.u = u_trial;
      r = residual(out.u, f_int, &K);
    }
    if (!converged) {
      std::ostringstream msg;
      msg << "Newton did not converge in load step " << step << " of " << opt.load_steps
          << " (load factor " << lam << ") within " << opt.max_iterations
          << " iterations; residual history: " << history(rep.residuals)
          << ". Likely causes: load steps too large (raise load_steps), a limit point "
             "(buckling), or a tolerance below round-off (raise tolerance)";
      throw NewtonError(msg.str(), rep);
    }
    if (observer) observer(rep, out.u);
    out.steps.push_back(std::move(rep));
  }
  out.symbolic_analyses = solver.symbolic_analyses();
  out.factorizations = solver.factorizations();
  out.linear_solver = solver.active();
  return out;
}

}  // namespace partita::fem
