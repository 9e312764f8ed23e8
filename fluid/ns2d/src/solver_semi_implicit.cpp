// Solver's semi-implicit convection (implicit_convection.hpp): the explicit half of the
// Crank-Nicolson transport and the two momentum solves that replace the Helmholtz solves.
#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"

namespace partita::ns2d {

namespace {
// BiCGSTAB's relative residual. The projection that follows removes the divergence the
// truncation leaves, and 1e-10 of u* is far below the step's O(dt^3) error (the iterations per
// system are in the coupled fluid's last log line and docs/fluid_ns2d.md).
constexpr double kMomentumTolerance = 1e-10;
}  // namespace

void Solver::refuse_semi_implicit_mixture() {
  throw ConfigError("ns2d: the semi-implicit convection is for a constant density; the mixture "
                      "density of an immersed solid (IFEM) needs time.convection = \"ab2\"");
}

void Solver::set_convection(ConvectionScheme scheme) {
  if (scheme == ConvectionScheme::semi_implicit && has_mixture()) refuse_semi_implicit_mixture();
  if (scheme != convection_) {
    // The history means N(u^{n-1}) under one scheme and u^{n-1} under the other: the next step
    // starts again (forward Euler, or the advecting velocity u^n).
    nu_old_.resize(0);
    nv_old_.resize(0);
  }
  convection_ = scheme;
}

void Solver::semi_implicit_convection(double dt, Vec& au, Vec& av) {
  if (!linear_convection_) {
    linear_convection_ = std::make_unique<LinearizedConvection>(layout_);
    implicit_ = std::make_unique<ImplicitMomentum>(op_, fixed_u_, fixed_v_, kMomentumTolerance);
  }
  // The advecting velocity at t^{n+1/2}: (1 + w/2) u^n - (w/2) u^{n-1}, u^n on the first step
  // and on the fresh faces of a moving sharp body (their u^{n-1} was the body's).
  Vec a_u = u_, a_v = v_;
  if (nu_old_.size() == u_.size() && nv_old_.size() == v_.size() && dt_old_ > 0.0) {
    const double w = dt / dt_old_;
    a_u = (1.0 + 0.5 * w) * u_ - (0.5 * w) * nu_old_;
    a_v = (1.0 + 0.5 * w) * v_ - (0.5 * w) * nv_old_;
    for (std::size_t k = 0; k < fresh_u_.size(); ++k) {
      if (fresh_u_[k]) a_u[static_cast<Eigen::Index>(k)] = u_[static_cast<Eigen::Index>(k)];
    }
    for (std::size_t k = 0; k < fresh_v_.size(); ++k) {
      if (fresh_v_[k]) a_v[static_cast<Eigen::Index>(k)] = v_[static_cast<Eigen::Index>(k)];
    }
  }
  fresh_u_.clear();
  fresh_v_.clear();
  // A coupling iteration repeats the window's steps from the same state: the same a, t and dt
  // give the same systems, bit for bit, so they are kept (measured: the update and the matrix
  // fill are a quarter of a step).
  const double t_half = t_ + 0.5 * dt;
  const bool same = dt == semi_dt_ && t_half == semi_t_ && semi_a_u_.size() == a_u.size() &&
                    semi_a_v_.size() == a_v.size() && a_u == semi_a_u_ && a_v == semi_a_v_;
  if (!same) {
    linear_convection_->update(a_u, a_v, t_half);
    implicit_->set(nu_, dt, *linear_convection_);
    semi_dt_ = dt;
    semi_t_ = t_half;
    semi_a_u_ = std::move(a_u);
    semi_a_v_ = std::move(a_v);
  }
  cun_ = linear_convection_->cu() * u_;
  cvn_ = linear_convection_->cv() * v_;
  au = -(0.5 * cun_ + linear_convection_->wall_u());
  av = -(0.5 * cvn_ + linear_convection_->wall_v());
  nu_old_ = u_;
  nv_old_ = v_;
  dt_old_ = dt;
}

void Solver::semi_implicit_solve(const Vec& ru, const Vec& rv, Vec& us, Vec& vs) {
  us = u_;  // the warm start
  vs = v_;
  implicit_->solve(ru, rv, us, vs);
  const auto it = implicit_->last_iterations();
  times_.momentum_iterations += it[0] + it[1];
  times_.momentum_solves += 2;
  ++times_.solved_steps;
}

}  // namespace partita::ns2d
