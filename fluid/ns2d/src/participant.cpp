// The coupled fluid of partita-fluid2d (partita/ns2d/participant.hpp): one window of the
// velocity- or force-driven body, the checkpoints, and the [participant] settings.
#include "partita/ns2d/participant.hpp"

#include <cmath>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/ns2d/stress.hpp"

namespace partita::ns2d {

ParticipantSettings read_participant_settings(const Config& settings) {
  ParticipantSettings ps;
  const auto t = settings.optional_table("participant");
  if (!t) return ps;
  t->check_keys({"mesh", "substeps", "fields_every", "writes"});
  ps.mesh = t->string("mesh", "interface");
  if (ps.mesh.empty()) t->fail("mesh", "must be a non-empty name (the case's participants.<name>.mesh)");
  Range r;
  r.min = 0;
  r.max = 1e6;
  ps.substeps = static_cast<int>(t->integer("substeps", 0, r));
  ps.fields_every = static_cast<int>(t->integer("fields_every", 0, r));
  ps.writes = t->strings("writes", {});
  for (const auto& w : ps.writes) {
    if (w != "force" && w != "traction" && w != "normal" && w != "weight" && w != "velocity")
      t->fail("writes", "names `" + w + "`, which the fluid does not write; accepted: \"force\", "
                        "\"traction\", \"normal\", \"weight\" (coupling = \"velocity\"), "
                        "\"velocity\" (coupling = \"force\")");
  }
  return ps;
}

std::vector<double> inertia_shares(const LagrangianPoints& p, double area) {
  const std::size_t n = p.size();
  double a2 = 0.0, cx = 0.0, cy = 0.0;  // twice the signed area; 6 A times the centroid
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t l = (k + 1) % n;
    const double c = p.x[k] * p.y[l] - p.x[l] * p.y[k];
    a2 += c;
    cx += (p.x[k] + p.x[l]) * c;
    cy += (p.y[k] + p.y[l]) * c;
  }
  if (!(std::abs(a2) > 0.0) || n < 3)
    throw Error("ns2d inertia shares: the " + std::to_string(n) +
                " points enclose no area, so the fluid inside the body is undefined");
  cx /= 3.0 * a2;
  cy /= 3.0 * a2;
  std::vector<double> t(n);  // T_{k,k+1}
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t l = (k + 1) % n;
    t[k] = 0.5 * ((p.x[k] - cx) * (p.y[l] - cy) - (p.x[l] - cx) * (p.y[k] - cy));
  }
  std::vector<double> a(n);
  for (std::size_t k = 0; k < n; ++k) a[k] = area * (t[(k + n - 1) % n] + t[k]) / a2;
  return a;
}

CoupledFluid::CoupledFluid(const CaseSpec& spec, const ParticipantSettings& ps)
    : spec_(spec), ps_(ps) {
  std::size_t coupled = spec.bodies.size();
  int count = 0;
  for (std::size_t b = 0; b < spec.bodies.size(); ++b) {
    if (spec.bodies[b].coupling != BodyCoupling::none) {
      coupled = b;
      ++count;
    }
  }
  if (count != 1) {
    throw ConfigError(spec.file.string() + ": a coupled fluid needs exactly one [[body]] with "
                      "`coupling = \"velocity\"` or `\"force\"` (the coupler exchanges one mesh per "
                      "participant); found " + std::to_string(count));
  }
  const CircleBody& body = spec.bodies[coupled];
  coupled_ = coupled;
  mode_ = body.coupling;
  stress_traction_ = body.stress_traction;
  kernel_ = body.kernel;
  iterations_ = body.forcing_iterations;
  solver_ = make_solver(spec);
  auto& bodies = solver_->bodies();
  body_index_ = 0;  // make_solver adds every diffuse body in order (sharp ones apart)
  for (std::size_t b = 0; b < coupled; ++b) body_index_ += spec.bodies[b].sharp ? 0 : 1;
  if (body.sharp) {
    setup_sharp(body);  // ref_ and area_ from its resampled outline
  } else {
    ref_ = bodies[body_index_]->points();
    area_ = bodies[body_index_]->body_area();
  }
  // A force-coupled body from a gmsh surface group is the solid's volume: its points are the
  // mesh nodes in ascending order with their HRZ areas (CircleBody::volume_points), the points
  // partita-solid's IFEM mode declares for the same mesh, so the coupler sees identical meshes.
  const bool volume = mode_ == BodyCoupling::force && !body.volume_points.x.empty();
  if (volume) ref_ = body.volume_points;
  if (mode_ == BodyCoupling::force) {
    bodies.erase(bodies.begin() + static_cast<std::ptrdiff_t>(body_index_));
    solver_->add_forced_points(ref_, kernel_, spec.density);
  }
  outline_ = !volume;
  std::size_t sharp = 0, diffuse = 0;
  for (std::size_t b = 0; b < spec.bodies.size(); ++b) {
    if (spec.bodies[b].sharp) {
      slots_.push_back({true, sharp++});
    } else {
      // Force mode removed the coupled body from bodies(): the diffuse bodies after it moved up.
      const bool shifted = mode_ == BodyCoupling::force && b > coupled;
      slots_.push_back({false, diffuse++ - (shifted ? 1 : 0)});
    }
  }
  body_forces_.assign(spec.bodies.size(), {0.0, 0.0});
  if (body.solid_density) {
    if (!volume) throw ConfigError(spec.file.string() + ": `solid_density` needs the volume points of a "
                                   "force-coupled gmsh surface body");
    solid_density_ = *body.solid_density;
  }
  const double h = body_spacing(spec);
  const std::size_t n = ref_.size();
  ref_xy_.resize(2 * n);
  weight_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    ref_xy_[2 * k] = ref_.x[k];
    ref_xy_[2 * k + 1] = ref_.y[k];
    weight_[k] = volume ? ref_.dv[k] : ref_.dv[k] / h;  // m^2 (HRZ area) or m (arc length)
  }
  if (sharp_) weight_ = outline_weights(ref_xy_);
  probe_ = body.traction_probe * h;
  layer_inertia_ = body.traction_layer_inertia;
  layer_flux_ = body.traction_layer_flux;
  stress_.assign(2 * n, 0.0);
  u_start_.assign(2 * n, 0.0);
  d_start_.assign(2 * n, 0.0);
  x_ = ref_xy_;
  u_last_.assign(2 * n, 0.0);
  force_.assign(2 * n, 0.0);
  velocity_.assign(2 * n, 0.0);
}

CoupledFluid::~CoupledFluid() = default;

void CoupledFluid::check_input(const char* field, std::span<const double> v) const {
  if (v.size() != 2 * points()) {
    throw Error("field `" + std::string(field) + "` from the partner has " +
                std::to_string(v.size()) + " values; the fluid's mesh `" + ps_.mesh + "` has " +
                std::to_string(points()) + " points x 2 components = " +
                std::to_string(2 * points()));
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream os;
      os << "field `" << field << "` from the partner is not finite at point " << i / 2
         << " (component " << (i % 2 == 0 ? "x" : "y") << " = " << v[i]
         << ", at x = " << ref_xy_[i - i % 2] << ", y = " << ref_xy_[i - i % 2 + 1]
         << " m in the reference configuration); the partner diverged or sent garbage";
      throw NumericalError(os.str());
    }
  }
}

int CoupledFluid::choose_substeps(double window, std::span<const double> velocity) const {
  if (ps_.substeps > 0) return ps_.substeps;
  double target = solver_->stable_dt(spec_.cfl, spec_.velocity_scale);
  const auto& g = solver_->layout().grid();
  double rate = 0.0;  // the partner's point speeds: the fluid at the body will move as fast
  for (std::size_t k = 0; k + 1 < velocity.size(); k += 2)
    rate = std::max(rate, std::abs(velocity[k]) / g.min_hx() + std::abs(velocity[k + 1]) / g.min_hy());
  if (rate > 0.0) target = std::min(target, spec_.cfl / rate);
  // Keep the last count while its step stays within [0.7, 1.1] of the target: each change
  // refactorizes the Helmholtz matrices (the standalone program's rule).
  if (substeps_ > 0) {
    const double dt = window / substeps_;
    if (dt <= 1.1 * target && dt >= 0.7 * target) return substeps_;
  }
  return std::max(1, static_cast<int>(std::ceil(window / target * (1.0 - 1e-12))));
}

void CoupledFluid::place_body(const std::vector<double>& xy, const Vec& ux, const Vec& uy) {
  LagrangianPoints p = ref_;
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.x[k] = xy[2 * k];
    p.y[k] = xy[2 * k + 1];
  }
  auto& slot = solver_->bodies()[body_index_];
  slot = std::make_unique<DirectForcing>(solver_->layout(), std::move(p), kernel_, iterations_,
                                         area_);
  slot->set_target_velocity(ux, uy);
}

void CoupledFluid::solve_window(double window, std::span<const double> velocity,
                                std::span<const double> displacement,
                                std::span<const double> force) {
  if (!(window > 0.0)) throw Error("ns2d participant: the window size must be positive");
  if (mode_ == BodyCoupling::velocity) check_input("velocity", velocity);
  if (mode_ == BodyCoupling::force) check_input("force", force);
  const bool moves = !displacement.empty();
  if (moves) check_input("displacement", displacement);
  // The substep count from the CFL limit at the window's start; when the flow accelerates within
  // the window so that a substep exceeds time.max_cfl, the window is solved again from its start
  // with twice as many (deterministic: the same inputs give the same count).
  const int chosen = choose_substeps(window, mode_ == BodyCoupling::velocity
                                                 ? velocity
                                                 : std::span<const double>{});
  if (ps_.substeps > 0) {
    attempt(window, chosen, velocity, displacement, force);
    return;
  }
  const Memory start = memory();
  for (int steps = chosen;; steps *= 2) {
    try {
      attempt(window, steps, velocity, displacement, force);
      return;
    } catch (const NumericalError&) {
      if (steps >= 4096 * chosen || steps > 1 << 20) throw;
      set_memory(start);
    }
  }
}

void CoupledFluid::attempt(double window, int steps, std::span<const double> velocity,
                           std::span<const double> displacement, std::span<const double> force) {
  const bool moves = !displacement.empty();
  const std::size_t n = points();
  const auto ni = static_cast<Eigen::Index>(n);
  substeps_ = steps;
  const double dt = window / steps;
  auto step = [&](int j) {
    try {
      solver_->check_dt(dt, spec_.max_cfl);
    } catch (const NumericalError& e) {
      if (ps_.substeps == 0) throw;
      throw NumericalError("participant.substeps = " + std::to_string(ps_.substeps) +
                           " is too few for this window (substep " + std::to_string(j) + " of " +
                           std::to_string(steps) + "): " + e.what() +
                           "; raise participant.substeps or remove it (then the CFL limit "
                           "time.cfl chooses)");
    }
    solver_->step(dt);
  };
  const double rho = spec_.density;
  std::vector<std::array<double, 2>> fixed(spec_.bodies.size(), {0.0, 0.0});

  if (sharp_) {
    sharp_window(steps, velocity, displacement, step, fixed);
  } else if (mode_ == BodyCoupling::velocity) {
    std::vector<double> sum(2 * n, 0.0), u_prev = u_start_, u_j(2 * n), x_j = ref_xy_;
    for (std::size_t i = 0; moves && i < 2 * n; ++i) x_j[i] = ref_xy_[i] + d_start_[i];
    // The probe layer's momentum at the window's start; after each substep it is the next
    // substep's start value (the outline does not move between them).
    std::vector<double> m_before;
    if (layer_inertia_) m_before = layer_momentum(x_j);
    std::vector<double> stress(2 * n, 0.0);
    std::vector<double> shares = inertia_shares(ref_, area_);
    Vec ux(ni), uy(ni);
    for (int j = 1; j <= steps; ++j) {
      const double s = static_cast<double>(j) / steps;
      for (std::size_t i = 0; i < 2 * n; ++i) {
        u_j[i] = j == steps ? velocity[i] : u_start_[i] + s * (velocity[i] - u_start_[i]);
        if (moves) {
          const double d =
              j == steps ? displacement[i] : d_start_[i] + s * (displacement[i] - d_start_[i]);
          x_j[i] = ref_xy_[i] + d;
        }
      }
      for (std::size_t k = 0; k < n; ++k) {
        ux[static_cast<Eigen::Index>(k)] = u_j[2 * k];
        uy[static_cast<Eigen::Index>(k)] = u_j[2 * k + 1];
      }
      if (moves) {
        place_body(x_j, ux, uy);
        LagrangianPoints p = ref_;
        for (std::size_t k = 0; k < n; ++k) {
          p.x[k] = x_j[2 * k];
          p.y[k] = x_j[2 * k + 1];
        }
        shares = inertia_shares(p, area_);
      } else {
        solver_->bodies()[body_index_]->set_target_velocity(ux, uy);
      }
      step(j);
      add_fixed_body_forces(fixed);
      std::vector<double> dmdt;
      if (layer_inertia_) {
        const std::vector<double> m_after = layer_momentum(x_j);
        dmdt.resize(2 * n);
        for (std::size_t i = 0; i < 2 * n; ++i) dmdt[i] = (m_after[i] - m_before[i]) / dt;
        m_before = m_after;
      }
      const std::vector<double> t_j =
          stress_at(x_j, layer_inertia_ ? &dmdt : nullptr, layer_flux_ ? &u_j : nullptr);
      for (std::size_t i = 0; i < 2 * n; ++i) stress[i] += t_j[i];
      const DirectForcing& b = *solver_->bodies()[body_index_];
      for (std::size_t k = 0; k < n; ++k) {
        const auto kk = static_cast<Eigen::Index>(k);
        sum[2 * k] += rho * (-b.force_x()[kk] * ref_.dv[k] + shares[k] * (u_j[2 * k] - u_prev[2 * k]) / dt);
        sum[2 * k + 1] +=
            rho * (-b.force_y()[kk] * ref_.dv[k] + shares[k] * (u_j[2 * k + 1] - u_prev[2 * k + 1]) / dt);
      }
      u_prev = u_j;
    }
    for (std::size_t i = 0; i < 2 * n; ++i) {
      force_[i] = sum[i] / steps;
      stress_[i] = stress[i] / steps;
    }
    slip_ = solver_->bodies()[body_index_]->slip();
    u_start_.assign(velocity.begin(), velocity.end());
    if (moves) d_start_.assign(displacement.begin(), displacement.end());
  } else {
    LagrangianPoints p = ref_;
    for (std::size_t k = 0; k < n; ++k) {
      p.x[k] = moves ? ref_xy_[2 * k] + displacement[2 * k] : x_[2 * k];
      p.y[k] = moves ? ref_xy_[2 * k + 1] + displacement[2 * k + 1] : x_[2 * k + 1];
    }
    auto& slot = solver_->forced_points().front();
    slot = std::make_unique<ForcedPoints>(solver_->layout(), p, kernel_, rho);
    // Semi-implicit IFEM: the mixture density of the window-start points, and the excess weight
    // (rho_s - rho_f) dV_k g on each point (spread with the same kernel it is (rho_bar - rho_f) g
    // on the faces exactly, the indicator being the spread of dV_k).
    std::array<double, 2> weight{0.0, 0.0};
    if (solid_density_ > 0.0) {
      solver_->set_solid(p, kernel_, rho, solid_density_);
      weight = {(solid_density_ - rho) * spec_.gravity[0], (solid_density_ - rho) * spec_.gravity[1]};
    }
    Vec fx(ni), fy(ni);
    for (std::size_t k = 0; k < n; ++k) {
      fx[static_cast<Eigen::Index>(k)] = force[2 * k] + weight[0] * ref_.dv[k];
      fy[static_cast<Eigen::Index>(k)] = force[2 * k + 1] + weight[1] * ref_.dv[k];
    }
    slot->set_force(fx, fy);
    for (int j = 1; j <= steps; ++j) {
      step(j);
      add_fixed_body_forces(fixed);
    }
    const ForcedPoints& fp = *solver_->forced_points().front();
    for (std::size_t k = 0; k < n; ++k) {
      const auto kk = static_cast<Eigen::Index>(k);
      velocity_[2 * k] = fp.velocity_x()[kk];
      velocity_[2 * k + 1] = fp.velocity_y()[kk];
      force_[2 * k] = fx[kk];  // what was spread: the partner's force + the excess weight
      force_[2 * k + 1] = fy[kk];
    }
    for (std::size_t i = 0; i < 2 * n; ++i) {
      x_[i] = moves ? (i % 2 == 0 ? p.x[i / 2] : p.y[i / 2])
                    : x_[i] + window * (0.5 * (u_last_[i] + velocity_[i]));
    }
    u_last_ = velocity_;
    slip_ = 0.0;
  }
  courant_ = solver_->courant(dt);
  const std::array<double, 2> coupled = total_force();
  const double sign = mode_ == BodyCoupling::velocity ? 1.0 : -1.0;  // force mode: on the fluid
  for (std::size_t b = 0; b < fixed.size(); ++b) {
    body_forces_[b] = b != coupled_ ? std::array<double, 2>{fixed[b][0] / steps, fixed[b][1] / steps}
                      : sharp_  ? sharp_force_
                                : std::array<double, 2>{sign * coupled[0], sign * coupled[1]};
  }
}

void CoupledFluid::add_fixed_body_forces(std::vector<std::array<double, 2>>& sum) const {
  const double rho = spec_.density;
  for (std::size_t b = 0; b < slots_.size(); ++b) {
    if (b == coupled_) continue;
    const std::array<double, 2> f = slots_[b].sharp
                                        ? solver_->sharp_bodies()[slots_[b].index]->body_force(rho)
                                        : solver_->bodies()[slots_[b].index]->body_force(rho);
    sum[b][0] += f[0];
    sum[b][1] += f[1];
  }
}

std::array<double, 2> CoupledFluid::total_body_force() const {
  std::array<double, 2> f{0.0, 0.0};
  for (const auto& b : body_forces_) {
    f[0] += b[0];
    f[1] += b[1];
  }
  return f;
}

// t_k = sigma(P_k) n_k (w^P_k / w_k), P_k = X_k + d n_k: the force per unit outline length
// that crosses the probe polygon, whose arc lengths w^P_k exceed the outline's w_k by about
// 1 + d kappa (20 % on the D/20 cylinder at d = 2h). Then sum_k t_k w_k = sum_k sigma n w^P_k,
// the stress part of the momentum flux through the probe polygon; the inertia of the fluid
// between the polygons (`dmdt`) and the convective part rho u ((u - U).n) (`body_velocity`) are
// subtracted when given (docs/fluid_ns2d.md, "Stress traction").
std::vector<double> CoupledFluid::stress_at(const std::vector<double>& xy,
                                            const std::vector<double>* dmdt,
                                            const std::vector<double>* body_velocity) const {
  const std::vector<double> nrm = outline_normals(xy);
  std::vector<double> probe(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) probe[i] = xy[i] + probe_ * nrm[i];
  const std::vector<double> w = outline_weights(xy), wp = outline_weights(probe);
  const StressSampler sampler(solver_->layout());
  std::vector<double> t(xy.size());
  for (std::size_t k = 0; k < xy.size() / 2; ++k) {
    const double nx = nrm[2 * k], ny = nrm[2 * k + 1], scale = wp[k] / w[k];
    const auto s = sampler.stress(solver_->u(), solver_->v(), solver_->p(), spec_.density,
                                  solver_->viscosity(), probe[2 * k], probe[2 * k + 1]);
    t[2 * k] = (s[0] * nx + s[1] * ny) * scale;
    t[2 * k + 1] = (s[1] * nx + s[2] * ny) * scale;
    if (dmdt) {
      t[2 * k] -= (*dmdt)[2 * k];
      t[2 * k + 1] -= (*dmdt)[2 * k + 1];
    }
    if (body_velocity) {  // the momentum carried out through the moving probe arc
      const double u = sampler.velocity_u(solver_->u(), probe[2 * k], probe[2 * k + 1]);
      const double v = sampler.velocity_v(solver_->v(), probe[2 * k], probe[2 * k + 1]);
      const double un = (u - (*body_velocity)[2 * k]) * nx + (v - (*body_velocity)[2 * k + 1]) * ny;
      t[2 * k] -= spec_.density * u * un * scale;
      t[2 * k + 1] -= spec_.density * v * un * scale;
    }
  }
  return t;
}

std::vector<double> CoupledFluid::layer_momentum(const std::vector<double>& xy) const {
  const std::vector<double> nrm = outline_normals(xy);
  std::vector<double> probe(xy.size()), mid(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) {
    probe[i] = xy[i] + probe_ * nrm[i];
    mid[i] = xy[i] + 0.5 * probe_ * nrm[i];
  }
  const std::vector<double> w = outline_weights(xy), wp = outline_weights(probe);
  const StressSampler sampler(solver_->layout());
  std::vector<double> m(xy.size());
  for (std::size_t k = 0; k < xy.size() / 2; ++k) {
    const double per_length = spec_.density * probe_ * 0.5 * (1.0 + wp[k] / w[k]);
    m[2 * k] = per_length * sampler.velocity_u(solver_->u(), mid[2 * k], mid[2 * k + 1]);
    m[2 * k + 1] = per_length * sampler.velocity_v(solver_->v(), mid[2 * k], mid[2 * k + 1]);
  }
  return m;
}

std::vector<double> CoupledFluid::current_positions() const {
  if (mode_ == BodyCoupling::force) return x_;
  std::vector<double> xy = ref_xy_;
  for (std::size_t i = 0; i < xy.size(); ++i) xy[i] += d_start_[i];
  return xy;
}

std::vector<double> CoupledFluid::current_normals() const {
  return outline_normals(current_positions());
}

std::vector<double> CoupledFluid::current_weights() const {
  return outline_weights(current_positions());
}

std::vector<std::uint32_t> CoupledFluid::interface_segments() const {
  if (!outline_) return {};
  const auto n = static_cast<std::uint32_t>(points());
  std::vector<std::uint32_t> seg;
  seg.reserve(2 * n);
  for (std::uint32_t k = 0; k < n; ++k) {
    seg.push_back(k);
    seg.push_back((k + 1) % n);
  }
  return seg;
}

std::vector<double> CoupledFluid::traction() const {
  return stress_traction_ || sharp_ ? stress_ : forcing_traction();
}

std::vector<double> CoupledFluid::forcing_traction() const {
  std::vector<double> t(force_.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = force_[i] / weight_[i / 2];
  return t;
}

std::array<double, 2> CoupledFluid::total_force() const {
  std::array<double, 2> f{0.0, 0.0};
  for (std::size_t i = 0; i < force_.size(); ++i) f[i % 2] += force_[i];
  return f;
}

std::array<double, 2> CoupledFluid::momentum() const {
  const auto& op = solver_->operators();
  if (solver_->has_mixture()) {  // rho_bar u = rho_f r u
    return {spec_.density * op.vol_u.dot(solver_->density_ratio_u().cwiseProduct(solver_->u())),
            spec_.density * op.vol_v.dot(solver_->density_ratio_v().cwiseProduct(solver_->v()))};
  }
  return {spec_.density * op.vol_u.dot(solver_->u()), spec_.density * op.vol_v.dot(solver_->v())};
}

CoupledFluid::Memory CoupledFluid::memory() const {
  return Memory{solver_->state(), u_start_, d_start_, x_, u_last_, substeps_};
}

void CoupledFluid::set_memory(const Memory& m) {
  // The solver's State does not hold the outline: the sharp body goes back to its window-start
  // outline and velocities first; restore then resets the fresh faces that move marked.
  if (sharp_) place_sharp(m.d_start, m.u_start);
  solver_->restore(m.solver);
  u_start_ = m.u_start;
  d_start_ = m.d_start;
  x_ = m.x;
  u_last_ = m.u_last;
  substeps_ = m.substeps;
}

void CoupledFluid::save_checkpoint() { checkpoint_ = std::make_unique<Memory>(memory()); }

void CoupledFluid::restore_checkpoint() {
  if (!checkpoint_) throw Error("ns2d participant: the coupler asked to read a checkpoint never written");
  set_memory(*checkpoint_);
}

}  // namespace partita::ns2d
