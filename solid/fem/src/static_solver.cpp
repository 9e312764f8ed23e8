#include "partita/fem/static_solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace partita::fem {

namespace {

constexpr double kArmijo = 1e-4;
constexpr std::size_t kMemory = 5;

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
    Eigen::VectorXd cp_u, cp_du;  // watchdog checkpoint: state and its Newton step
    double cp_r = 0.0, cp_R0 = 0.0;  // |r| there, and du . r
    int watched = 0;              // full steps taken since the checkpoint
    std::vector<double> recent{r.norm()};  // |r| of the accepted states of this load step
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

      // Watchdog (Chamberlain et al. 1982; Nocedal & Wright, 2nd ed., sec. 15.6) with a
      // non-monotone reference (Grippo, Lampariello & Lucidi 1986): the full Newton step is
      // taken, even when it raises the merit |r|, for up to watchdog_steps iterations after
      // the last state that decreased it sufficiently (the checkpoint). Sufficient decrease:
      // |r_trial|^2 <= (1 - 2c alpha) ref^2, Armijo on |r|^2/2 (whose slope along a Newton
      // step is -|r|^2) with c = 1e-4 and ref the largest |r| of the last kMemory accepted
      // states. Only if none of the watched steps passes, or one is not finite, does the
      // iteration go back to the checkpoint and take the energy line search there. Why
      // non-monotone: from the undeformed flag the first full step raises |r| by 10^3-10^4
      // and the energy too (CSM1, h = 0.01: dPi = +20 against a predicted R0/2 = -0.19),
      // and is still the step that converges in 7 iterations; a monotone test cut it (16
      // iterations in one load step, 36 in four).
      if (opt.line_search != LineSearch::none && watched == 0) {
        cp_u = out.u;
        cp_du = du;
        cp_r = rn;
        cp_R0 = du.dot(r);
      }
      Eigen::VectorXd u_trial;
      Eigen::VectorXd r_trial;
      auto trial_step = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& dir,
                            double alpha) {
        // An inverted element at the trial state halves alpha (line search on only).
        for (int tries = 0;; ++tries) {
          u_trial = from;
          model.add_free(dir, alpha, u_trial);
          try {
            r_trial = residual(u_trial, f_trial, nullptr);
            return alpha;
          } catch (const InvertedElementError&) {
            if (opt.line_search == LineSearch::none || tries >= opt.max_backtracks) throw;
            alpha *= 0.5;
            ++rep.backtracks;
          }
        }
      };
      const double alpha_full = trial_step(out.u, du, 1.0);
      if (opt.line_search != LineSearch::none) {
        const double rt = r_trial.norm();
        const bool finite = std::isfinite(rt);
        // Reference: the largest |r| of the last kMemory accepted states (Grippo, Lampariello &
        // Lucidi 1986), the checkpoint's if none is larger.
        double ref = cp_r;
        for (std::size_t j = recent.size() > kMemory ? recent.size() - kMemory : 0;
             j < recent.size(); ++j)
          ref = std::max(ref, recent[j]);
        // A watched step whose full length inverts an element is not trusted either.
        const bool usable = finite && !(watched > 0 && alpha_full < 1.0);
        if (usable && rt * rt <= (1.0 - 2.0 * kArmijo * alpha_full) * ref * ref) {
          watched = 0;
        } else if (usable && ++watched < opt.watchdog_steps) {
          // non-monotone: keep the full step
        } else {
          // Back to the checkpoint; energy line search along its Newton step
          // R(alpha) = du . r(u + alpha du), R(0) = -du.K du (Bonet & Wood, 2nd ed., sec.
          // 9.5.3): alpha = zero of the interpolant R0 (1 - a) + R1 a^2, in [0.1, 1].
          ++rep.watchdog_reverts;
          watched = 0;
          recent.clear();  // the states since the checkpoint are discarded
          const double R0 = cp_R0;
          double alpha = trial_step(cp_u, cp_du, 1.0);
          if (R0 < 0.0 && std::isfinite(r_trial.norm())) {
            const double ratio = cp_du.dot(r_trial) / R0;  // R(1)/R(0)
            if (std::abs(ratio) > 0.5) {
              double a = ratio < 0.0 ? (1.0 - std::sqrt(1.0 - 4.0 * ratio)) / (2.0 * ratio)
                                     : 0.5 / ratio;
              a = std::clamp(a, 0.1, 1.0) * alpha;
              if (a < alpha) trial_step(cp_u, cp_du, a);
            }
          } else if (!std::isfinite(r_trial.norm())) {
            trial_step(cp_u, cp_du, 0.1 * alpha);
          }
          ++rep.backtracks;
        }
      }
      out.u = u_trial;
      r = residual(out.u, f_int, &K);
      recent.push_back(r.norm());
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
