#include "partita/fem/static_solver.hpp"

#include "partita/fem/contact.hpp"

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

namespace detail {

Watchdog::Watchdog(int steps, double r0) : steps_(steps), checkpoints_{r0} {
  if (steps < 1) throw Error("watchdog_steps must be >= 1, got " + std::to_string(steps));
}

double Watchdog::reference() const {
  const std::size_t n = checkpoints_.size();
  double ref = 0.0;
  for (std::size_t j = n > kMemory ? n - kMemory : 0; j < n; ++j)
    ref = std::max(ref, checkpoints_[j]);
  return ref;
}

Watchdog::Verdict Watchdog::judge(double r_trial, double alpha, bool usable) {
  const double ref = reference();
  if (usable && r_trial * r_trial <= (1.0 - 2.0 * kArmijo * alpha) * ref * ref) {
    checkpoints_.push_back(r_trial);
    watched_ = 0;
    return Verdict::pass;
  }
  if (usable && ++watched_ < steps_) return Verdict::watch;
  watched_ = 0;
  return Verdict::revert;
}

void Watchdog::restart(double r) {
  checkpoints_.assign(1, r);
  watched_ = 0;
}

}  // namespace detail

namespace {

// One Newton solve at load factor lam from u (all DOFs; prescribed values already set), with
// the watchdog line search (see static_solver.hpp); the residuals go into rep. scale < 0: set
// from the first residual. Returns whether it converged within max_iterations.
bool newton_solve(const Model& model, const StaticOptions& opt, const Eigen::VectorXd& f_ext_free,
                  SparseDirectSolver& solver, double lam, bool first_step, int step_number,
                  double& scale, Eigen::VectorXd& u, StepReport& rep) {
  SparseMatrix K;
  Eigen::VectorXd f_int, f_trial;
  auto residual = [&](const Eigen::VectorXd& x, Eigen::VectorXd& f, SparseMatrix* Kp) {
    model.assemble(x, f, Kp, lam);
    return Eigen::VectorXd(model.restrict_free(f) - lam * f_ext_free);
  };
  Eigen::VectorXd r = residual(u, f_int, &K);
  if (scale < 0.0) scale = std::max(lam * f_ext_free.norm(), r.norm());
  bool converged = false;
  Eigen::VectorXd cp_u, cp_du;  // watchdog checkpoint: state and its Newton step
  double cp_R0 = 0.0;           // du . r there
  detail::Watchdog watchdog(opt.watchdog_steps, r.norm());
  int reverts_seen = 0;
  for (int it = 0;; ++it) {
    const double rn = r.norm();
    rep.residuals.push_back(rn);
    if (!std::isfinite(rn) && first_step && it == 0 && rep.residuals.size() == 1) {
      // Before any Newton step: the input itself is beyond double arithmetic.
      throw NewtonError("Newton: the first residual, before any step, is " +
                            std::to_string(rn) + ": the material parameters ([[materials]] "
                            "youngs_modulus, shear_modulus, c1, c2, lambda) or the loads "
                            "([[traction]], [[pressure]], [body_force] gravity) are too large "
                            "for double arithmetic; give them in Pa, N/m^2, m/s^2",
                        rep);
    }
    if (!std::isfinite(rn)) {
      throw NewtonError("Newton: the residual became " + std::to_string(rn) + " in load step " +
                            std::to_string(step_number) + "; history: " + history(rep.residuals),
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
    const double u_norm = model.restrict_free(u).norm();
    if (it > 0 && du.norm() <= opt.displacement_tolerance * u_norm) {
      model.add_free(du, 1.0, u);
      r = residual(u, f_int, &K);
      rep.residuals.push_back(r.norm());
      converged = true;
      break;
    }

    // Watchdog (Chamberlain et al. 1982; Nocedal & Wright, 2nd ed., sec. 15.6) with a
    // non-monotone reference (Grippo, Lampariello & Lucidi 1986): the full Newton step is
    // taken, even when it raises the merit |r|. It passes when |r_trial|^2 <= (1 - 2c alpha)
    // ref^2, Armijo on |r|^2/2 (whose slope along a Newton step is -|r|^2) with c = 1e-4 and
    // ref the largest |r| of the last 5 passing states (checkpoints); a passing state is the
    // new checkpoint. Watched (non-passing) states never enter ref: were they to, a raised
    // |r| would become the reference and let |r| grow without bound (1 -> 1e4 -> 5e3 passes
    // -> 5e7 -> 2.5e7 passes ...). Checkpoint |r| values are each below the reference they
    // passed, so ref never rises (between reverts: a revert restarts it at the state it reaches). After watchdog_steps
    // non-passing steps in a row, or a non-finite one, the iteration goes back to the
    // checkpoint and takes one energy line search step there. Why non-monotone: from the
    // undeformed flag the first full step raises |r| by 10^3-10^4 and the energy too (CSM1,
    // h = 0.01: dPi = +20 against a predicted R0/2 = -0.19), and is still the step that
    // converges in 7 iterations; a monotone test cut it (16 iterations in one load step, 36
    // in four).
    if (opt.line_search != LineSearch::none && watchdog.watched() == 0) {
      cp_u = u;
      cp_du = du;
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
    const double alpha_full = trial_step(u, du, 1.0);
    if (opt.line_search != LineSearch::none) {
      const double rt = r_trial.norm();
      const bool finite = std::isfinite(rt);
      // A watched step whose full length inverts an element is not trusted either.
      const bool usable = finite && !(watchdog.watched() > 0 && alpha_full < 1.0);
      if (watchdog.judge(rt, alpha_full, usable) == detail::Watchdog::Verdict::revert) {
        // Back to the checkpoint; energy line search along its Newton step
        // R(alpha) = du . r(u + alpha du), R(0) = -du.K du (Bonet & Wood, 2nd ed., sec.
        // 9.5.3): alpha = zero of the interpolant R0 (1 - a) + R1 a^2, clamped to [0.1, 0.5]
        // (the full step is the one that began the failed watch: not taken again).
        ++rep.watchdog_reverts;
        const double R0 = cp_R0;
        const double alpha = trial_step(cp_u, cp_du, 1.0);
        double a = 0.5;
        if (!std::isfinite(r_trial.norm())) {
          a = 0.1;
        } else if (R0 < 0.0) {
          const double ratio = cp_du.dot(r_trial) / R0;  // R(1)/R(0)
          if (ratio < 0.0)
            a = (1.0 - std::sqrt(1.0 - 4.0 * ratio)) / (2.0 * ratio);
          else if (ratio > 0.5)
            a = 0.5 / ratio;
        }
        trial_step(cp_u, cp_du, std::clamp(a, 0.1, 0.5) * alpha);
        ++rep.backtracks;
      }
    }
    u = u_trial;
    r = residual(u, f_int, &K);
    if (rep.watchdog_reverts > reverts_seen) {
      reverts_seen = rep.watchdog_reverts;
      watchdog.restart(r.norm());
    }
  }
  return converged;
}

}  // namespace

StaticResult solve_static(const Model& model, const StaticLoads& loads, const StaticOptions& opt,
                          const StepObserver& observer) {
  if (opt.load_steps < 1) throw Error("load_steps must be >= 1");
  if (opt.watchdog_steps < 1) {
    throw Error("StaticOptions::watchdog_steps must be >= 1 (got " +
                std::to_string(opt.watchdog_steps) +
                "): it is the number of non-passing full Newton steps kept in a row");
  }
  StaticResult out;
  int max_updates = 0;  // augmented Lagrange: the largest max_updates of the contacts
  for (const auto& c : model.contacts())
    max_updates = std::max(max_updates, c->options().max_updates);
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
  const auto& fixed = model.is_prescribed();

  // Load increments (cutback): nominally 1/load_steps; a failed increment (Newton not
  // converging, an inverted element, a singular matrix: contact's active set and large steps
  // cause all three) is halved and retried from the last converged state, up to max_cutbacks
  // times in a row; after 2 converged increments in a row the increment doubles back toward
  // the nominal one.
  const double nominal = 1.0 / opt.load_steps;
  double lam_done = 0.0, dlam = nominal;
  int cuts = 0, streak = 0, step = 0;
  Eigen::VectorXd u_done = out.u;
  auto save_multipliers = [&]() {
    std::vector<std::vector<double>> m;
    for (const auto& c : model.contacts()) m.push_back(c->multipliers());
    return m;
  };
  std::vector<std::vector<double>> multipliers_done = save_multipliers();
  bool augmented = false;
  for (const auto& c : model.contacts())
    augmented = augmented || c->options().method == ContactMethod::augmented_lagrange;
  while (lam_done < 1.0) {
    StepReport rep;
    rep.load_factor = lam_done + dlam >= 1.0 - 1e-12 ? 1.0 : lam_done + dlam;
    rep.cutbacks = cuts;
    const double lam = rep.load_factor;
    for (Eigen::Index i = 0; i < n; ++i)
      if (fixed[static_cast<std::size_t>(i)]) out.u(i) = lam * model.prescribed()(i);

    double scale = -1.0;  // the step's residual scale, from its first Newton solve
    auto newton = [&]() {
      return newton_solve(model, opt, f_ext_free, solver, lam, step == 0, step + 1, scale, out.u,
                          rep);
    };
    auto solve_step = [&]() {
      if (!newton()) {
        std::ostringstream msg;
        msg << "Newton did not converge in load step " << step + 1 << " (load factor " << lam
            << ") within " << opt.max_iterations
            << " iterations; residual history: " << history(rep.residuals)
            << ". Likely causes: load steps too large (raise load_steps), a limit point "
               "(buckling), or a tolerance below round-off (raise tolerance)";
        throw NewtonError(msg.str(), rep);
      }
      // Augmented Lagrange (contact.hpp): Uzawa updates of the contact pressures, each followed
      // by a Newton solve, until every penetration is below its contact's tolerance.
      for (int update = 0; augmented; ++update) {
        double worst = 0.0;  // largest penetration / tolerance
        std::string which;
        for (const auto& c : model.contacts()) {
          if (c->options().method != ContactMethod::augmented_lagrange) continue;
          const double ratio = c->summary(out.u).max_penetration / c->options().tolerance;
          if (ratio > worst) {
            worst = ratio;
            which = c->options().name;
          }
        }
        // Within the tolerance: the multipliers stay those the state was solved with (an
        // update now would report pressures the state does not carry).
        if (worst <= 1.0) break;
        if (update >= max_updates) {
          std::ostringstream msg;
          msg << which << ": augmented Lagrange did not bring the penetration below its "
              << "tolerance in " << max_updates << " updates (load factor " << lam
              << "; penetration " << worst << " times the tolerance); raise the penalty, "
              << "the tolerance or max_updates";
          throw NewtonError(msg.str(), rep);
        }
        for (const auto& c : model.contacts())
          if (c->options().method == ContactMethod::augmented_lagrange)
            c->update_multipliers(out.u);
        ++rep.multiplier_updates;
        if (!newton()) {
          std::ostringstream msg;
          msg << "Newton did not converge after augmented-Lagrange update "
              << rep.multiplier_updates << " in load step " << step + 1 << " (load factor " << lam
              << "); residual history: " << history(rep.residuals);
          throw NewtonError(msg.str(), rep);
        }
      }
    };
    try {
      solve_step();
    } catch (const NumericalError& e) {
      if (cuts >= opt.max_cutbacks) {
        if (cuts == 0) throw;
        std::ostringstream msg;
        msg << e.what() << " (after " << cuts << " cutbacks of the load increment to " << dlam
            << "; static.max_cutbacks = " << opt.max_cutbacks << ")";
        throw NewtonError(msg.str(), rep);
      }
      // Back to the last converged state and its contact pressures, half the increment.
      out.u = u_done;
      const auto& contacts = model.contacts();
      for (std::size_t c = 0; c < contacts.size(); ++c)
        contacts[c]->set_multipliers(multipliers_done[c]);
      dlam *= 0.5;
      ++cuts;
      streak = 0;
      continue;
    }
    ++step;
    lam_done = lam;
    u_done = out.u;
    multipliers_done = save_multipliers();
    cuts = 0;
    if (++streak >= 2 && dlam < nominal) {
      dlam = std::min(nominal, 2.0 * dlam);
      streak = 0;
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
