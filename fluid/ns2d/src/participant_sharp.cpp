// The sharp coupled body of partita-fluid2d's participant (partita/ns2d/participant.hpp;
// docs/fluid_ns2d.md, "A sharp coupled body"): a `forcing = "sharp"` body with
// `coupling = "velocity"`, whose outline the participant moves with the partner's motion
// through Solver::move_sharp_body and whose traction is the stress at that outline
// (Solver::sharp_traction).
#include <cmath>
#include <numbers>

#include "partita/common/error.hpp"
#include "partita/ns2d/participant.hpp"
#include "partita/ns2d/stress.hpp"

namespace partita::ns2d {

std::vector<std::array<double, 2>> resample_outline(const std::vector<std::array<double, 2>>& v,
                                                    double spacing) {
  if (v.size() < 3) throw Error("ns2d sharp interface: an outline needs at least 3 vertices");
  if (!(spacing > 0.0)) throw Error("ns2d sharp interface: the point spacing must be positive");
  std::vector<std::array<double, 2>> out;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const auto& a = v[k];
    const auto& b = v[(k + 1) % v.size()];
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
    const int pieces = std::max(1, static_cast<int>(std::ceil(len / spacing * (1.0 - 1e-12))));
    out.push_back(a);
    for (int j = 1; j < pieces; ++j) {
      const double s = static_cast<double>(j) / pieces;
      out.push_back({a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])});
    }
  }
  return out;
}

std::vector<std::array<double, 2>> sharp_interface_outline(const CircleBody& b, double spacing) {
  if (!b.vertices.empty()) return resample_outline(b.vertices, spacing);
  if (b.flag_length > 0.0) {
    return resample_outline(
        cylinder_flag_outline(b.cx, b.cy, b.radius, b.flag_length, b.flag_thickness, spacing),
        spacing);
  }
  return resample_outline(circle_outline(b.cx, b.cy, b.radius, spacing), spacing);
}

// Why h/2: the outline between two interface points is a straight segment with a linear wall
// velocity, and the solid's motion reaches the fluid only at the points. At h/2 every cell the
// outline crosses holds about two of them, so each face's crossing B (and its u_B) is read
// from the solid's own motion within half a cell, a bend is resolved at the grid's scale, and
// sharp_traction's per-segment probes (1.5 h and 3 h along the normal) differ from segment to
// segment; closer points add classification cost and vertices whose segments all read the
// same cells. At D/20 on the Turek-Hron flag it is also the solid's quad9 node spacing.
void CoupledFluid::setup_sharp(const CircleBody& body) {
  if (mode_ != BodyCoupling::velocity)
    throw ConfigError(spec_.file.string() + ": a sharp body couples by velocity only");
  sharp_ = true;
  sharp_index_ = 0;
  for (std::size_t b = 0; b < coupled_; ++b) sharp_index_ += spec_.bodies[b].sharp ? 1 : 0;
  const double h = body_spacing(spec_);
  const auto outline = sharp_interface_outline(body, 0.5 * h);
  ref_ = LagrangianPoints{};
  std::vector<double> xy;
  for (const auto& p : outline) {
    xy.push_back(p[0]);
    xy.push_back(p[1]);
  }
  const std::vector<double> w = outline_weights(xy);
  for (std::size_t k = 0; k < outline.size(); ++k) {
    ref_.x.push_back(outline[k][0]);
    ref_.y.push_back(outline[k][1]);
    ref_.dv.push_back(w[k] * h);  // the delta body's convention: weight = dv / h
  }
  area_ = polygon_area(outline);
  ref_xy_ = xy;
  // The body at its declared points, at rest (zero vertex velocities: the same targets as
  // none, sharp.hpp), as place_sharp sets it for the first window.
  place_sharp(std::vector<double>(xy.size(), 0.0), std::vector<double>(xy.size(), 0.0));
}

void CoupledFluid::place_sharp(const std::vector<double>& d, const std::vector<double>& u) {
  const std::size_t n = ref_.size();
  std::vector<std::array<double, 2>> outline(n), vel(n);
  for (std::size_t k = 0; k < n; ++k) {
    outline[k] = {ref_xy_[2 * k] + d[2 * k], ref_xy_[2 * k + 1] + d[2 * k + 1]};
    vel[k] = {u[2 * k], u[2 * k + 1]};
  }
  solver_->move_sharp_body(sharp_index_, std::move(outline), std::move(vel));
}

void CoupledFluid::sharp_window(int steps, std::span<const double> velocity,
                                std::span<const double> displacement,
                                const std::function<void(int)>& step,
                                std::vector<std::array<double, 2>>& fixed) {
  const bool moves = !displacement.empty();
  const std::size_t n = points();
  const double rho = spec_.density;
  std::vector<double> tsum(2 * n, 0.0), fsum(2 * n, 0.0), u_j(2 * n), d_j(2 * n, 0.0);
  std::array<double, 2> body{0.0, 0.0};
  for (int j = 1; j <= steps; ++j) {
    // The partner's values at t_j = t0 + j W / n, linear from the window's start values (the
    // delta body's interpolation, participant.cpp), exactly the received ones at j = n.
    const double s = static_cast<double>(j) / steps;
    for (std::size_t i = 0; i < 2 * n; ++i) {
      u_j[i] = j == steps ? velocity[i] : u_start_[i] + s * (velocity[i] - u_start_[i]);
      if (moves) d_j[i] = j == steps ? displacement[i] : d_start_[i] + s * (displacement[i] - d_start_[i]);
    }
    place_sharp(d_j, u_j);  // the body at t_j, before the step that ends there
    step(j);
    add_fixed_body_forces(fixed);
    const SharpTraction tr = solver_->sharp_traction(sharp_index_, rho);
    for (std::size_t k = 0; k < n; ++k) {
      for (int c = 0; c < 2; ++c) {
        tsum[2 * k + static_cast<std::size_t>(c)] += tr.traction[k][static_cast<std::size_t>(c)];
        fsum[2 * k + static_cast<std::size_t>(c)] += tr.force[k][static_cast<std::size_t>(c)];
      }
    }
    const auto f = solver_->sharp_bodies()[sharp_index_]->body_force(rho);
    body[0] += f[0];
    body[1] += f[1];
  }
  for (std::size_t i = 0; i < 2 * n; ++i) {
    stress_[i] = tsum[i] / steps;
    force_[i] = fsum[i] / steps;
  }
  sharp_force_ = {body[0] / steps, body[1] / steps};
  slip_ = solver_->sharp_bodies()[sharp_index_]->slip();
  u_start_.assign(velocity.begin(), velocity.end());
  if (moves) d_start_.assign(displacement.begin(), displacement.end());
}

}  // namespace partita::ns2d
