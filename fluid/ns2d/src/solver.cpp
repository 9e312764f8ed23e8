#include "partita/ns2d/solver.hpp"

#include <algorithm>

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/ns2d/fast_poisson.hpp"

namespace partita::ns2d {
namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

Solver::Solver(MacLayout layout, double viscosity, PressureMethod pressure)
    : layout_(std::move(layout)), nu_(viscosity), op_(build_operators(layout_)) {
  if (!(viscosity > 0.0)) {
    throw ConfigError("ns2d: the kinematic viscosity must be positive, got " +
                      std::to_string(viscosity) + " m^2/s");
  }
  set_pressure_method(pressure);
  const auto& m = layout_;
  fixed_u_.assign(static_cast<std::size_t>(m.n_u()), false);
  fixed_v_.assign(static_cast<std::size_t>(m.n_v()), false);
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      fixed_u_[static_cast<std::size_t>(m.u_index(i, j))] = m.u_dirichlet(i);
    }
  }
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) {
      fixed_v_[static_cast<std::size_t>(m.v_index(i, j))] = m.v_dirichlet(j);
    }
  }
  // Row weights of the Helmholtz systems: the face volumes, scaled so that the largest
  // interior volume is 1 (exactly 1, and 1/2 on outflow faces, on a uniform grid).
  const auto& g = m.grid();
  const double ref = g.max_hx() * g.max_hy();
  weight_u_ = op_.vol_u / ref;
  weight_v_ = op_.vol_v / ref;
  // Local spacing of each face along its own direction, for the Courant number: the narrower
  // of the two cells the face's value is carried across.
  const Widths wx(g, true, m.bc().periodic_x());
  const Widths wy(g, false, m.bc().periodic_y());
  inv_hu_.resize(m.n_u());
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) {
      const double lo = (i == 0 && !m.bc().periodic_x()) ? wx.cell(0) : wx.cell(i - 1);
      const double hi = (i == m.nx()) ? wx.cell(m.nx() - 1) : wx.cell(i);
      inv_hu_[m.u_index(i, j)] = 1.0 / std::min(lo, hi);
    }
  }
  inv_hv_.resize(m.n_v());
  for (int j = 0; j < m.nvy(); ++j) {
    const double lo = (j == 0 && !m.bc().periodic_y()) ? wy.cell(0) : wy.cell(j - 1);
    const double hi = (j == m.ny()) ? wy.cell(m.ny() - 1) : wy.cell(j);
    for (int i = 0; i < m.nvx(); ++i) inv_hv_[m.v_index(i, j)] = 1.0 / std::min(lo, hi);
  }
  u_ = Vec::Zero(m.n_u());
  v_ = Vec::Zero(m.n_v());
  p_ = Vec::Zero(m.n_p());
}

Solver::~Solver() = default;

void Solver::set_initial(const Field& u0, const Field& v0, const Field& p0) {
  const auto& m = layout_;
  const auto& g = m.grid();
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) u_[m.u_index(i, j)] = u0(g.xf(i), g.yc(j));
  }
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) v_[m.v_index(i, j)] = v0(g.xc(i), g.yf(j));
  }
  if (p0) {
    for (int j = 0; j < m.ny(); ++j) {
      for (int i = 0; i < m.nx(); ++i) p_[m.p_index(i, j)] = p0(g.xc(i), g.yc(j));
    }
  }
  apply_dirichlet(m, t_, u_, v_);
  nu_old_.resize(0);
  dt_old_ = 0.0;
  p_prev_.resize(0);
  have_p_time_ = false;
}

std::array<double, 2> Solver::body_force(double rho) const {
  std::array<double, 2> f{0.0, 0.0};
  auto add = [&f](const std::array<double, 2>& fb) {
    f[0] += fb[0];
    f[1] += fb[1];
  };
  for (const auto& b : bodies_) add(b->body_force(rho));
  for (const auto& b : sharp_) add(b->body_force(rho));
  return f;
}

double Solver::max_slip() const {
  double slip = 0.0;
  for (const auto& b : bodies_) slip = std::max(slip, b->slip());
  for (const auto& b : sharp_) slip = std::max(slip, b->slip());
  return slip;
}

void Solver::set_time(double t) {
  if (!std::isfinite(t)) throw Error("ns2d: set_time: the time is not finite");
  t_ = t;
  apply_dirichlet(layout_, t_, u_, v_);
}

void Solver::set_body_force(TimeField fx, TimeField fy) {
  fx_ = std::move(fx);
  fy_ = std::move(fy);
}

DirectForcing& Solver::add_body(LagrangianPoints points, DeltaKernel kernel, int iterations,
                                double body_area) {
  bodies_.push_back(
      std::make_unique<DirectForcing>(layout_, std::move(points), kernel, iterations, body_area));
  return *bodies_.back();
}

ForcedPoints& Solver::add_forced_points(const LagrangianPoints& points, DeltaKernel kernel,
                                        double density) {
  forced_.push_back(std::make_unique<ForcedPoints>(layout_, points, kernel, density));
  return *forced_.back();
}

double Solver::courant(double dt) const {
  return dt * (u_.cwiseAbs().cwiseProduct(inv_hu_).maxCoeff() +
               v_.cwiseAbs().cwiseProduct(inv_hv_).maxCoeff());
}

double Solver::stable_dt(double cfl, double speed_floor) const {
  const auto& g = layout_.grid();
  const double rate =
      std::max(u_.cwiseAbs().cwiseProduct(inv_hu_).maxCoeff(), speed_floor / g.min_hx()) +
      v_.cwiseAbs().cwiseProduct(inv_hv_).maxCoeff();
  double dt = cfl / rate;
  if (viscous_number_ > 0.0) {
    const double hx = g.min_hx();
    const double hy = g.min_hy();
    dt = std::min(dt, viscous_number_ / (nu_ * (1.0 / (hx * hx) + 1.0 / (hy * hy))));
  }
  if (!sharp_.empty()) dt = std::min(dt, sharp_viscous_dt());
  return dt;
}

bool helmholtz_cg_pays(double viscous_number, long faces) {
  if (faces < 30000) return false;
  return viscous_number <= (faces >= 60000 ? 0.2 : 0.12);
}

double Solver::viscous_number(double dt) const {
  const auto& g = layout_.grid();
  return nu_ * dt * (1.0 / (g.min_hx() * g.min_hx()) + 1.0 / (g.min_hy() * g.min_hy()));
}

double Solver::sharp_viscous_dt() const {
  // The sharp forcing reads the explicit predictor u + dt (nu L u + ...), whose diffusion part
  // is stable for nu dt (2/hx^2 + 2/hy^2) <= 1 (forward Euler on the 5-point Laplacian); above
  // it the targets amplify grid-scale noise (measured: the immersed Poiseuille test blows up at
  // nu dt/h^2 = 1.6 and is stable at 0.8 only because the noise decays there).
  return 0.5 / viscous_number(1.0);  // nu dt (1/hx^2 + 1/hy^2) <= 1/2
}

void Solver::check_dt(double dt, double cfl_max) const {
  const double c = courant(dt);
  if (!(c <= cfl_max)) {
    std::ostringstream os;
    os << "ns2d: the fixed time step dt = " << dt << " s gives a Courant number " << c
       << " at t = " << t_ << " s (step " << times_.steps << "), above the limit " << cfl_max
       << (convection_ == ConvectionScheme::ab2 ? " of AB2 convection"
                                                 : " (time.max_cfl of the semi-implicit convection)")
       << "; the largest admissible step now is " << stable_dt(cfl_max, 0.0)
       << " s. Reduce dt (or let the fluid choose it)";
    throw NumericalError(os.str());
  }
  if (!sharp_.empty() && dt > sharp_viscous_dt() * (1.0 + 1e-12)) {
    std::ostringstream os;
    os << "ns2d: the fixed time step dt = " << dt
       << " s is above the explicit viscous limit of the sharp bodies' forcing, "
          "nu dt (1/hx^2 + 1/hy^2) <= 1/2, here dt <= "
       << sharp_viscous_dt() << " s; reduce dt (or let the fluid choose it)";
    throw NumericalError(os.str());
  }
}

void Solver::factor_helmholtz(double dt) {
  const double a = 0.5 * nu_ * dt;
  // A non-uniform mixture density is solved iteratively (Jacobi-PCG) unless refactorization
  // was asked for; a uniform one (rho_s = rho_f) is the constant-density system, solved as
  // helmholtz_method_ says (`automatic`: helmholtz_cg_pays at this dt).
  const bool nonuniform = has_mixture() && r_max_ != r0_;
  bool iterative = helmholtz_method_ == HelmholtzMethod::jacobi_cg;
  if (nonuniform) {
    iterative = mixture_helmholtz_ == MixtureHelmholtz::jacobi_cg;
  } else if (helmholtz_method_ == HelmholtzMethod::automatic) {
    iterative = helmholtz_cg_pays(viscous_number(dt), std::min(layout_.n_u(), layout_.n_v()));
  }
  if (helm_u_ && helm_u_->coefficient() == a && helm_iterative_ == iterative) {
    if (density_changed_) {  // same dt, new mixture density: numeric refactorization only
      helm_u_->refactor(r_u_);
      helm_v_->refactor(r_v_);
      ++times_.refactorizations;
    }
  } else {
    const double tol = iterative ? cg_tolerance_ : 0.0;
    helm_u_ = std::make_unique<HelmholtzSolver>(op_.lap_u, a, fixed_u_, weight_u_, r_u_, tol);
    helm_v_ = std::make_unique<HelmholtzSolver>(op_.lap_v, a, fixed_v_, weight_v_, r_v_, tol);
    helm_iterative_ = iterative;
  }
  if (density_changed_ && has_mixture() &&
      mixture_pressure_ == MixturePressure::variable_coefficient) {
    const SpMat a_r = op_.div_u * r_u_.cwiseInverse().asDiagonal() * op_.grad_x +
                      op_.div_v * r_v_.cwiseInverse().asDiagonal() * op_.grad_y;
    if (!pressure_var_) {
      pressure_var_ = std::make_unique<PressureSolver>(a_r, op_.vol_p,
                                                       layout_.bc().pressure_singular());
    } else {
      pressure_var_->refactor(a_r);
    }
  }
  density_changed_ = false;
}

void Solver::set_helmholtz_method(HelmholtzMethod method) { helmholtz_method_ = method; }

void Solver::set_mixture_helmholtz(MixtureHelmholtz mode, double cg_tolerance) {
  if (!(cg_tolerance > 0.0 && cg_tolerance < 1e-3)) {
    throw Error("ns2d mixture density: the CG tolerance of the Helmholtz solves must be in "
                "(0, 1e-3), got " + std::to_string(cg_tolerance));
  }
  mixture_helmholtz_ = mode;
  cg_tolerance_ = cg_tolerance;
}

void Solver::set_pressure_method(PressureMethod method) {
  // The FFT solver is built at once (cheap, and it checks the grid here); the factorization of
  // D G waits for the first step that needs it: with a sharp body every step solves the masked
  // system instead, and the unmasked factor would only take memory and setup time.
  if (method == PressureMethod::fft) {
    pressure_ = std::make_unique<FastPressureSolver>(layout_);
  } else {
    pressure_.reset();
  }
  pressure_method_ = method;
}

PressureSolverInterface& Solver::pressure() const {
  if (!pressure_) {
    pressure_ = std::make_unique<PressureSolver>(op_.pressure, op_.vol_p,
                                                 layout_.bc().pressure_singular());
  }
  return *pressure_;
}

void Solver::set_mixture_pressure(MixturePressure mode) {
  if (mode != mixture_pressure_) density_changed_ = has_mixture();
  mixture_pressure_ = mode;
}

void Solver::set_mixture_density(const Vec& rho_u, const Vec& rho_v, double rho_fluid) {
  if (!sharp_.empty()) {
    throw Error("ns2d: a mixture density cannot be combined with a sharp-interface body");
  }
  const auto& m = layout_;
  const auto& g = m.grid();
  if (!(std::isfinite(rho_fluid) && rho_fluid > 0.0)) {
    throw Error("ns2d mixture density: the fluid density must be finite and positive, got " +
                std::to_string(rho_fluid) + " kg/m^3");
  }
  if (rho_u.size() != m.n_u() || rho_v.size() != m.n_v()) {
    std::ostringstream os;
    os << "ns2d mixture density: got " << rho_u.size() << " x-face and " << rho_v.size()
       << " y-face densities; the grid has " << m.n_u() << " and " << m.n_v();
    throw Error(os.str());
  }
  auto check = [&](const Vec& r, bool xface) {
    for (Eigen::Index k = 0; k < r.size(); ++k) {
      if (std::isfinite(r[k]) && r[k] > 0.0) continue;
      const int nxs = xface ? m.nux() : m.nvx();
      const int i = static_cast<int>(k % nxs);
      const int j = static_cast<int>(k / nxs);
      std::ostringstream os;
      os << "ns2d mixture density: rho_bar = " << r[k] << " kg/m^3 on the "
         << (xface ? "x" : "y") << "-face (" << i << ", " << j << ") at ("
         << (xface ? g.xf(i) : g.xc(i)) << ", " << (xface ? g.yc(j) : g.yf(j))
         << ") m; it must be finite and positive (with an indicator above 1 a solid lighter "
            "than the fluid can make it negative: check rho_solid and the volume points' areas)";
      throw Error(os.str());
    }
  };
  check(rho_u, true);
  check(rho_v, false);
  r_u_ = rho_u / rho_fluid;
  r_v_ = rho_v / rho_fluid;
  update_density_bounds();
  density_changed_ = true;
}

void Solver::update_density_bounds() {
  if (!has_mixture()) {
    r0_ = r_max_ = 1.0;
    return;
  }
  // r0: the smallest ratio on the free faces (Dodd & Ferrante require r0 <= min r).
  r0_ = std::numeric_limits<double>::infinity();
  r_max_ = 0.0;
  for (Eigen::Index k = 0; k < r_u_.size(); ++k) {
    if (fixed_u_[static_cast<std::size_t>(k)]) continue;
    r0_ = std::min(r0_, r_u_[k]);
    r_max_ = std::max(r_max_, r_u_[k]);
  }
  for (Eigen::Index k = 0; k < r_v_.size(); ++k) {
    if (fixed_v_[static_cast<std::size_t>(k)]) continue;
    r0_ = std::min(r0_, r_v_[k]);
    r_max_ = std::max(r_max_, r_v_[k]);
  }
}

void Solver::set_mixture_density(const Field& rho, double rho_fluid) {
  const auto& m = layout_;
  const auto& g = m.grid();
  Vec ru(m.n_u()), rv(m.n_v());
  for (int j = 0; j < m.nuy(); ++j) {
    for (int i = 0; i < m.nux(); ++i) ru[m.u_index(i, j)] = rho(g.xf(i), g.yc(j));
  }
  for (int j = 0; j < m.nvy(); ++j) {
    for (int i = 0; i < m.nvx(); ++i) rv[m.v_index(i, j)] = rho(g.xc(i), g.yf(j));
  }
  set_mixture_density(ru, rv, rho_fluid);
}

void Solver::set_solid(const LagrangianPoints& points, DeltaKernel kernel, double rho_fluid,
                       double rho_solid) {
  if (!(std::isfinite(rho_solid) && rho_solid > 0.0)) {
    throw Error("ns2d mixture density: the solid density must be finite and positive, got " +
                std::to_string(rho_solid) + " kg/m^3");
  }
  if (!(std::isfinite(rho_fluid) && rho_fluid > 0.0)) {
    throw Error("ns2d mixture density: the fluid density must be finite and positive, got " +
                std::to_string(rho_fluid) + " kg/m^3");
  }
  Indicator ind = solid_indicator(layout_, points, kernel);
  const double drho = rho_solid - rho_fluid;
  set_mixture_density((rho_fluid + drho * ind.u.array()).matrix(),
                      (rho_fluid + drho * ind.v.array()).matrix(), rho_fluid);
  indicator_ = std::move(ind);
}

void Solver::ab2_convection(double dt, Vec& au, Vec& av) {
  Vec nu, nv;
  convection(layout_, u_, v_, t_, nu, nv);
  if (nu_old_.size() == 0) {  // first step: forward Euler
    nu_old_ = nu;
    nv_old_ = nv;
    dt_old_ = dt;
  }
  const double w = dt / dt_old_;
  const double c1 = 1.0 + 0.5 * w;
  const double c0 = -0.5 * w;
  au = -(c1 * nu + c0 * nu_old_);
  av = -(c1 * nv + c0 * nv_old_);
  // Fresh faces of a moving sharp body (free now, forced in the last step): their N^{n-1} was
  // computed inside the body; FreshHistory::euler restarts them with forward Euler.
  if (fresh_history_ == FreshHistory::euler) {
    for (std::size_t k = 0; k < fresh_u_.size(); ++k) {
      if (fresh_u_[k]) au[static_cast<Eigen::Index>(k)] = -nu[static_cast<Eigen::Index>(k)];
    }
    for (std::size_t k = 0; k < fresh_v_.size(); ++k) {
      if (fresh_v_[k]) av[static_cast<Eigen::Index>(k)] = -nv[static_cast<Eigen::Index>(k)];
    }
  }
  fresh_u_.clear();
  fresh_v_.clear();
  nu_old_ = std::move(nu);
  nv_old_ = std::move(nv);
  dt_old_ = dt;
}

double Solver::inlet_static_pressure() const {
  const auto& bc = layout_.bc();
  if (!bc.pressure_inlet()) return 0.0;
  if (!bc.inlet_total) return bc.inlet_pressure;
  // Total pressure: p0/rho - ubar^2/2, ubar the mean normal velocity through the inlet now.
  const auto& g = layout_.grid();
  double q = 0.0;
  for (int j = 0; j < layout_.ny(); ++j) q += u_[layout_.u_index(0, j)] * g.hy(j);
  const double ubar = q / g.ly();
  return bc.inlet_pressure - 0.5 * ubar * ubar;
}

void Solver::step(double dt) {
  if (!(dt > 0.0)) throw NumericalError("ns2d: time step must be positive");
  if (has_mixture()) {
    step_mixture(dt);
    return;
  }
  const bool semi = convection_ == ConvectionScheme::semi_implicit;
  const auto t_factor = std::chrono::steady_clock::now();
  if (!semi) factor_helmholtz(dt);
  const auto t_start = std::chrono::steady_clock::now();
  times_.factorize += std::chrono::duration<double>(t_start - t_factor).count();
  const auto& m = layout_;
  const auto& g = m.grid();
  const double t1 = t_ + dt;

  // The inertia of the fluid the sharp bodies hold, d/dt int_body u dA, from the momentum of
  // their configuration at t^{n+1} (set by move_sharp_body) and at t^n.
  for (std::size_t k = 0; k < sharp_.size(); ++k) {
    const auto now = sharp_[k]->held_momentum();
    if (std::isnan(sharp_held_[k][0])) {  // the first step after add_sharp_body
      sharp_[k]->set_inertia({0.0, 0.0});
    } else {
      sharp_[k]->set_inertia({(now[0] - sharp_held_[k][0]) / dt, (now[1] - sharp_held_[k][1]) / dt});
    }
    sharp_held_[k] = now;
  }

  // 1. Provisional velocity.
  Vec au, av;
  if (semi) {
    semi_implicit_convection(dt, au, av);
  } else {
    ab2_convection(dt, au, av);
  }
  Vec ru = u_ + dt * (au - op_.grad_x * p_ - inlet_gradient(m, inlet_static_pressure()) +
                      0.5 * nu_ * (op_.lap_u * u_) + nu_ * op_.bc_u);
  Vec rv = v_ + dt * (av - op_.grad_y * p_ + 0.5 * nu_ * (op_.lap_v * v_) + nu_ * op_.bc_v);
  if (fx_ || fy_) {
    const double th = t_ + 0.5 * dt;
    for (int j = 0; j < m.nuy(); ++j) {
      for (int i = 0; i < m.nux(); ++i) {
        if (fx_ && !m.u_dirichlet(i)) ru[m.u_index(i, j)] += dt * fx_(g.xf(i), g.yc(j), th);
      }
    }
    for (int j = 0; j < m.nvy(); ++j) {
      if (m.v_dirichlet(j) || !fy_) continue;
      for (int i = 0; i < m.nvx(); ++i) rv[m.v_index(i, j)] += dt * fy_(g.xc(i), g.yf(j), th);
    }
  }
  const auto t_forcing = std::chrono::steady_clock::now();

  // Immersed bodies: force from the explicit predictor, into the momentum right-hand side.
  if (!bodies_.empty() || !sharp_.empty()) {
    Vec up = ru + (0.5 * nu_ * dt) * (op_.lap_u * u_);
    Vec vp = rv + (0.5 * nu_ * dt) * (op_.lap_v * v_);
    if (semi) {  // the implicit half of the transport, explicitly
      up -= (0.5 * dt) * cun_;
      vp -= (0.5 * dt) * cvn_;
    }
    apply_dirichlet(m, t1, up, vp);
    Vec gu = Vec::Zero(m.n_u());
    Vec gv = Vec::Zero(m.n_v());
    for (auto& b : bodies_) b->compute_force(up, vp, dt, gu, gv);
    if (!sharp_.empty()) {
      // The sharp bodies force last, from the predictor with the delta-function forcing in it, so
      // their faces end at their targets whatever a delta-function body spreads onto them (a
      // flag's points at its root, next to the cylinder's faces). Forcing both from the bare
      // predictor left the delta-function share on the held faces, which the projection keeps:
      // the flag of the Turek-Hron scene, clamped on a sharp cylinder, blew up within 20 steps.
      Vec up_delta = up, vp_delta = vp;
      if (!bodies_.empty()) {
        up_delta += dt * gu;
        vp_delta += dt * gv;
      }
      for (auto& b : sharp_) b->compute_force(up_delta, vp_delta, u_, v_, dt, gu, gv);
    }
    ru += dt * gu;
    rv += dt * gv;
  }
  if (!forced_.empty()) {
    Vec gu = Vec::Zero(m.n_u());
    Vec gv = Vec::Zero(m.n_v());
    for (const auto& f : forced_) f->add_acceleration(gu, gv);
    ru += dt * gu;
    rv += dt * gv;
  }
  const auto t_momentum = std::chrono::steady_clock::now();
  times_.forcing += std::chrono::duration<double>(t_momentum - t_forcing).count();

  apply_dirichlet(m, t1, ru, rv);
  Vec us, vs;
  if (semi) {
    semi_implicit_solve(ru, rv, us, vs);
  } else {
    if (helm_iterative_) {  // the warm start of the CG solves (a factorization needs none)
      us = u_;
      vs = v_;
    }
    helm_u_->solve(ru, us);
    helm_v_->solve(rv, vs);
  }
  const auto t_proj = std::chrono::steady_clock::now();
  times_.momentum += std::chrono::duration<double>(t_proj - t_momentum).count() +
                     std::chrono::duration<double>(t_forcing - t_start).count();

  // 2. Projection.
  const Vec div = op_.div_u * us + op_.div_v * vs;
  Vec phi;
  if (sharp_.empty() || sharp_projection_ == SharpProjection::whole_grid) {
    pressure().solve(div / dt, phi);
    times_.pressure += seconds_since(t_proj);
    u_ = us - dt * (op_.grad_x * phi);
    v_ = vs - dt * (op_.grad_y * phi);
    p_ += phi - 0.5 * nu_ * div;
  } else {  // forced faces prescribed, decoupled cells hold phi = 0 (solver.hpp)
    // The continuity of cut cells counts the fluid part of each cut forced face (sharp.hpp).
    cut_div_ = cut_flux_divergence(us, vs, u_, v_);
    const Vec div_cut = div + cut_div_;
    Vec rhs = div_cut / dt;
    for (int c = 0; c < m.n_p(); ++c) {
      if (decoupled_[static_cast<std::size_t>(c)]) rhs[c] = 0.0;
    }
    if (sharp_pin_ >= 0) {
      // Without an outflow the coupled region's right-hand side must sum to zero (its net flux
      // through the forced faces, which need not vanish: targets and the implicit solve's
      // misses); spread the imbalance over the region instead of into the pinned cell.
      double sum = 0.0, vol = 0.0;
      for (int c = 0; c < m.n_p(); ++c) {
        if (decoupled_[static_cast<std::size_t>(c)]) continue;
        sum += op_.vol_p[c] * rhs[c];
        vol += op_.vol_p[c];
      }
      for (int c = 0; c < m.n_p(); ++c) {
        if (!decoupled_[static_cast<std::size_t>(c)]) rhs[c] -= sum / vol;
      }
      rhs[sharp_pin_] = 0.0;
    }
    pressure_sharp_->solve(rhs, phi);
    times_.pressure += seconds_since(t_proj);
    const Vec gx = op_.grad_x * phi;
    const Vec gy = op_.grad_y * phi;
    for (auto& b : sharp_) b->add_projection_force(gx, gy);
    u_ = us - dt * (grad_x_sharp_ * phi);
    v_ = vs - dt * (grad_y_sharp_ * phi);
    p_ += phi - 0.5 * nu_ * div_cut;
    for (int c = 0; c < m.n_p(); ++c) {
      if (decoupled_[static_cast<std::size_t>(c)]) p_[c] = 0.0;
    }
  }
  for (auto& b : bodies_) b->measure_slip(u_, v_);
  for (auto& b : sharp_) b->measure_slip(u_, v_);
  for (auto& f : forced_) f->interpolate(u_, v_);
  t_ = t1;
  ++times_.steps;
  times_.total += seconds_since(t_start);
  if (!u_.allFinite() || !v_.allFinite()) {
    std::ostringstream os;
    os << "ns2d: the velocity became non-finite at t = " << t_ << " s (step " << times_.steps
       << ", dt = " << dt << " s); the step probably exceeded the convective limit";
    throw NumericalError(os.str());
  }
}

Solver::State Solver::state() const {
  return State{u_,      v_,     p_,          nu_old_,      nv_old_,     dt_old_, t_,
               times_.steps, p_prev_, p_time_, p_prev_time_, have_p_time_, r_u_, r_v_,
               indicator_,   sharp_held_, fresh_u_, fresh_v_, convection_};
}

void Solver::restore(const State& s) {
  const auto& m = layout_;
  const bool old_ok = (s.nu_old.size() == 0 && s.nv_old.size() == 0) ||
                      (s.nu_old.size() == m.n_u() && s.nv_old.size() == m.n_v());
  if (s.u.size() != m.n_u() || s.v.size() != m.n_v() || s.p.size() != m.n_p() || !old_ok) {
    throw Error("ns2d: a saved state of " + std::to_string(s.u.size()) + " x-faces, " +
                std::to_string(s.v.size()) + " y-faces and " + std::to_string(s.p.size()) +
                " cells does not fit this grid (" + std::to_string(m.n_u()) + ", " +
                std::to_string(m.n_v()) + ", " + std::to_string(m.n_p()) + ")");
  }
  if (s.p_prev.size() != 0 && s.p_prev.size() != m.n_p()) {
    throw Error("ns2d: a saved state's pressure history p_prev has " +
                std::to_string(s.p_prev.size()) + " values, this grid has " +
                std::to_string(m.n_p()) + " cells (empty when there is none)");
  }
  const bool mixture_ok = (s.r_u.size() == 0 && s.r_v.size() == 0) ||
                          (s.r_u.size() == m.n_u() && s.r_v.size() == m.n_v());
  const bool indicator_ok = (s.indicator.u.size() == 0 && s.indicator.v.size() == 0) ||
                            (s.indicator.u.size() == m.n_u() && s.indicator.v.size() == m.n_v());
  if (!mixture_ok || !indicator_ok) {
    throw Error("ns2d: a saved state's mixture density has " + std::to_string(s.r_u.size()) +
                " x-face and " + std::to_string(s.r_v.size()) + " y-face ratios and an indicator of " +
                std::to_string(s.indicator.u.size()) + " and " +
                std::to_string(s.indicator.v.size()) + " values; this grid has " +
                std::to_string(m.n_u()) + " and " + std::to_string(m.n_v()) +
                " faces (both empty without a mixture)");
  }
  if (s.r_u.size() != 0 && !sharp_.empty()) {
    throw Error("ns2d: a saved state with a mixture density cannot be restored into a solver with "
                "sharp-interface bodies (the two are not combined)");
  }
  for (const Vec* r : {&s.r_u, &s.r_v}) {
    for (Eigen::Index k = 0; k < r->size(); ++k) {
      if (std::isfinite((*r)[k]) && (*r)[k] > 0.0) continue;
      throw Error("ns2d: a saved state's mixture density ratio rho_bar/rho_f on the " +
                  std::string(r == &s.r_u ? "x" : "y") + "-face of index " + std::to_string(k) +
                  " is " + std::to_string((*r)[k]) + "; it must be finite and positive");
    }
  }
  if (!s.sharp_held.empty() && s.sharp_held.size() != sharp_.size()) {
    throw Error("ns2d: a saved state holds the momentum of " + std::to_string(s.sharp_held.size()) +
                " sharp bodies, this solver has " + std::to_string(sharp_.size()));
  }
  for (const auto* f : {&s.fresh_u, &s.fresh_v}) {
    const auto want = static_cast<std::size_t>(f == &s.fresh_u ? m.n_u() : m.n_v());
    if (!f->empty() && f->size() != want) {
      throw Error("ns2d: a saved state's fresh-face flags have " + std::to_string(f->size()) +
                  " values, this grid " + std::to_string(want) + " (empty when there are none)");
    }
  }
  if (!s.sharp_held.empty()) sharp_held_ = s.sharp_held;
  fresh_u_ = s.fresh_u;
  fresh_v_ = s.fresh_v;
  u_ = s.u;
  v_ = s.v;
  p_ = s.p;
  nu_old_ = s.history == convection_ ? s.nu_old : Vec();
  nv_old_ = s.history == convection_ ? s.nv_old : Vec();
  dt_old_ = s.dt_old;
  t_ = s.t;
  times_.steps = s.steps;
  // Mixture density's pressure history (Dodd-Ferrante extrapolation); an empty p_prev means
  // none (the next mixture step then takes p^ = p).
  p_prev_ = s.p_prev;
  p_time_ = s.p_time;
  p_prev_time_ = s.p_prev_time;
  have_p_time_ = s.have_p_time;
  // The density: the systems built from it are refreshed at the next step when it differs
  // (their matrices are functions of r only, so the bits do not depend on the densities set
  // in between).
  const auto same = [](const Vec& a, const Vec& b) {
    return a.size() == b.size() && (a.size() == 0 || a == b);
  };
  if (!same(r_u_, s.r_u) || !same(r_v_, s.r_v)) {
    r_u_ = s.r_u;
    r_v_ = s.r_v;
    update_density_bounds();
    density_changed_ = true;
  }
  indicator_ = s.indicator;
}

void Solver::step_mixture(double dt) {
  if (convection_ == ConvectionScheme::semi_implicit) refuse_semi_implicit_mixture();
  const bool semi = convection_ == ConvectionScheme::semi_implicit;
  const auto t_factor = std::chrono::steady_clock::now();
  if (!semi) factor_helmholtz(dt);
  const auto t_start = std::chrono::steady_clock::now();
  times_.factorize += std::chrono::duration<double>(t_start - t_factor).count();
  const auto& m = layout_;
  const auto& g = m.grid();
  const double t1 = t_ + dt;
  const double th = t_ + 0.5 * dt;

  // 1. Provisional velocity, rows multiplied by r = rho_bar/rho_f (header comment).
  Vec au, av;  // accelerations per unit mass, m/s^2
  ab2_convection(dt, au, av);
  if (fx_) {
    for (int j = 0; j < m.nuy(); ++j) {
      for (int i = 0; i < m.nux(); ++i) {
        if (!m.u_dirichlet(i)) au[m.u_index(i, j)] += fx_(g.xf(i), g.yc(j), th);
      }
    }
  }
  if (fy_) {
    for (int j = 0; j < m.nvy(); ++j) {
      if (m.v_dirichlet(j)) continue;
      for (int i = 0; i < m.nvx(); ++i) av[m.v_index(i, j)] += fy_(g.xc(i), g.yf(j), th);
    }
  }
  Vec ru = r_u_.cwiseProduct(u_ + dt * au) +
           dt * (-(op_.grad_x * p_) - inlet_gradient(m, inlet_static_pressure()) +
                 0.5 * nu_ * (op_.lap_u * u_) + nu_ * op_.bc_u);
  Vec rv = r_v_.cwiseProduct(v_ + dt * av) +
           dt * (-(op_.grad_y * p_) + 0.5 * nu_ * (op_.lap_v * v_) + nu_ * op_.bc_v);
  const auto t_forcing = std::chrono::steady_clock::now();

  if (!bodies_.empty()) {  // direct forcing: accelerations, so multiplied by r
    Vec up = (ru + (0.5 * nu_ * dt) * (op_.lap_u * u_)).cwiseQuotient(r_u_);
    Vec vp = (rv + (0.5 * nu_ * dt) * (op_.lap_v * v_)).cwiseQuotient(r_v_);
    apply_dirichlet(m, t1, up, vp);
    Vec gu = Vec::Zero(m.n_u());
    Vec gv = Vec::Zero(m.n_v());
    for (auto& b : bodies_) b->compute_force(up, vp, dt, gu, gv);
    ru += dt * r_u_.cwiseProduct(gu);
    rv += dt * r_v_.cwiseProduct(gv);
  }
  if (!forced_.empty()) {  // IFEM forces (N/m / rho_f): not multiplied by r
    Vec gu = Vec::Zero(m.n_u());
    Vec gv = Vec::Zero(m.n_v());
    for (const auto& f : forced_) f->add_acceleration(gu, gv);
    ru += dt * gu;
    rv += dt * gv;
  }
  const auto t_momentum = std::chrono::steady_clock::now();
  times_.forcing += std::chrono::duration<double>(t_momentum - t_forcing).count();

  apply_dirichlet(m, t1, ru, rv);
  Vec us = u_, vs = v_;  // the warm start of the iterative solves
  helm_u_->solve(ru, us);
  helm_v_->solve(rv, vs);
  const auto t_proj = std::chrono::steady_clock::now();
  times_.momentum += std::chrono::duration<double>(t_proj - t_momentum).count() +
                     std::chrono::duration<double>(t_forcing - t_start).count();

  // 2. Projection.
  if (!have_p_time_) {
    p_time_ = t_ - 0.5 * dt;  // p^{-1/2} of set_initial
    have_p_time_ = true;
  }
  Vec phi;
  Vec div;
  if (mixture_pressure_ == MixturePressure::constant_coefficient) {
    // Dodd & Ferrante 2014: u** = u* - dt (1/r - 1/r0) G (p^ - p), p^ extrapolated to t^{n+1/2}
    // from the two previous pressures (p^ = p on the first step).
    if (p_prev_.size() == p_.size()) {
      const Vec dp = ((th - p_time_) / (p_time_ - p_prev_time_)) * (p_ - p_prev_);
      us -= dt * (r_u_.cwiseInverse().array() - 1.0 / r0_).matrix().cwiseProduct(op_.grad_x * dp);
      vs -= dt * (r_v_.cwiseInverse().array() - 1.0 / r0_).matrix().cwiseProduct(op_.grad_y * dp);
    }
    div = op_.div_u * us + op_.div_v * vs;
    pressure().solve((r0_ / dt) * div, phi);
    times_.pressure += seconds_since(t_proj);
    u_ = us - (dt / r0_) * (op_.grad_x * phi);
    v_ = vs - (dt / r0_) * (op_.grad_y * phi);
  } else {
    div = op_.div_u * us + op_.div_v * vs;
    pressure_var_->solve(div / dt, phi);
    times_.pressure += seconds_since(t_proj);
    u_ = us - dt * r_u_.cwiseInverse().cwiseProduct(op_.grad_x * phi);
    v_ = vs - dt * r_v_.cwiseInverse().cwiseProduct(op_.grad_y * phi);
  }
  p_prev_ = p_;
  p_prev_time_ = p_time_;
  // Rotational update -nu/2 D u (Brown et al. 2001) except with the Dodd-Ferrante split on a
  // non-uniform density: there it feeds the extrapolated pressure back with the gain
  // (r0 + nu dt k^2/2)(r - r0)/(r r0) per step, above 1 once nu dt k^2/2 > r0^2/(r - r0), and
  // diverged (docs/fluid_ns2d.md, "Mixture density"); that case uses p += phi (standard
  // incremental, unconditionally stable, pressure first order in time at walls).
  if (mixture_pressure_ == MixturePressure::variable_coefficient || r_max_ == r0_) {
    p_ += phi - 0.5 * nu_ * div;
  } else {
    p_ += phi;
  }
  p_time_ = th;
  for (auto& b : bodies_) b->measure_slip(u_, v_);
  for (auto& f : forced_) f->interpolate(u_, v_);
  t_ = t1;
  ++times_.steps;
  times_.total += seconds_since(t_start);
  if (!u_.allFinite() || !v_.allFinite() || !p_.allFinite()) {
    std::ostringstream os;
    os << "ns2d: the velocity or pressure became non-finite at t = " << t_ << " s (step "
       << times_.steps << ", dt = " << dt
       << " s, mixture density); the step probably exceeded the convective limit";
    throw NumericalError(os.str());
  }
}

Vec Solver::cut_flux_divergence(const Vec& u, const Vec& v, const Vec& u_last,
                                const Vec& v_last) const {
  std::size_t cut = 0;
  for (const auto& b : sharp_) cut += b->cut_faces();
  if (cut == 0) return Vec::Zero(layout_.n_p());  // no cut faces: skip the two products
  Vec du = Vec::Zero(layout_.n_u());
  Vec dv = Vec::Zero(layout_.n_v());
  for (const auto& b : sharp_) b->add_cut_flux(u, v, u_last, v_last, du, dv);
  return op_.div_u * du + op_.div_v * dv;
}

double Solver::max_divergence() const {
  Vec d = op_.div_u * u_ + op_.div_v * v_;
  if (!sharp_.empty() && sharp_projection_ == SharpProjection::masked) {
    d += cut_flux_divergence(u_, v_, u_, v_);  // from the field itself
  }
  if (!decoupled_.empty()) {
    for (int c = 0; c < layout_.n_p(); ++c) {
      if (decoupled_[static_cast<std::size_t>(c)]) d[c] = 0.0;
    }
  }
  return d.cwiseAbs().maxCoeff();
}

}  // namespace partita::ns2d
