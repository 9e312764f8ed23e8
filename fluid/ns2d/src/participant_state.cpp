// Restart state of the coupled fluid (protocol 2, partita/interfaces/state.hpp): what
// CoupledFluid holds at the start of a window, as a checked blob. Apart from participant.cpp
// so that only partita_ns2d_participant depends on the interfaces library.
#include <string>

#include "partita/common/error.hpp"
#include "partita/interfaces/state.hpp"
#include "partita/ns2d/participant.hpp"

namespace partita::ns2d {

namespace {

std::string tag_of(BodyCoupling c) {
  return std::string("partita-fluid2d ") + (c == BodyCoupling::force ? "force" : "velocity") + " 4";
}

std::span<const double> span_of(const Vec& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}
std::span<const double> span_of(const std::vector<double>& v) { return {v.data(), v.size()}; }

Vec get_vec(StateReader& r, Eigen::Index n, bool may_be_empty) {
  const std::vector<double> d = r.get_doubles();
  if (!(static_cast<Eigen::Index>(d.size()) == n || (may_be_empty && d.empty())))
    throw Error("restart state: a field of " + std::to_string(d.size()) + " values where this grid has " +
                std::to_string(n) + " (saved by a run on another grid?)");
  return Eigen::Map<const Vec>(d.data(), static_cast<Eigen::Index>(d.size()));
}

}  // namespace

std::vector<std::uint8_t> CoupledFluid::save_state(std::uint64_t window) const {
  const Memory m = memory();
  const auto& lay = solver_->layout();
  StateWriter w;
  w.put(tag_of(mode_));
  w.put(window);
  w.put(static_cast<std::uint64_t>(lay.nx()));
  w.put(static_cast<std::uint64_t>(lay.ny()));
  w.put(static_cast<std::uint64_t>(points()));
  w.put(span_of(m.solver.u));
  w.put(span_of(m.solver.v));
  w.put(span_of(m.solver.p));
  w.put(span_of(m.solver.nu_old));
  w.put(span_of(m.solver.nv_old));
  w.put(m.solver.dt_old);
  w.put(m.solver.t);
  w.put(static_cast<std::uint64_t>(m.solver.steps));
  w.put(span_of(m.solver.p_prev));  // mixture density's pressure history (empty otherwise)
  w.put(m.solver.p_time);
  w.put(m.solver.p_prev_time);
  w.put(static_cast<std::uint64_t>(m.solver.have_p_time ? 1 : 0));
  w.put(span_of(m.solver.r_u));  // mixture density (blob version 3; empty otherwise)
  w.put(span_of(m.solver.r_v));
  w.put(span_of(m.solver.indicator.u));
  w.put(span_of(m.solver.indicator.v));
  w.put(span_of(m.u_start));
  w.put(span_of(m.d_start));
  w.put(span_of(m.x));
  w.put(span_of(m.u_last));
  w.put(static_cast<std::uint64_t>(m.substeps));
  // Blob version 4: the sharp bodies' held momentum (x, y per body; the fresh faces are none
  // at a window's start, the state being taken after a step).
  std::vector<double> held;
  for (const auto& h : m.solver.sharp_held) held.insert(held.end(), {h[0], h[1]});
  w.put(span_of(held));
  // Since blob version 4 too, optional (earlier blobs end before it and mean AB2): the scheme
  // whose history nu_old, nv_old are (0 AB2, 1 semi-implicit).
  w.put(static_cast<std::uint64_t>(m.solver.history == ConvectionScheme::ab2 ? 0 : 1));
  return w.bytes();
}

void CoupledFluid::restore_state(std::span<const std::uint8_t> blob, std::uint64_t window) {
  StateReader r(blob, "partita-fluid2d restart state");
  const std::string tag = r.get_string();
  if (tag != tag_of(mode_))
    throw Error("restart state: written by `" + tag + "`, this is `" + tag_of(mode_) +
                "` (the coupled body's `coupling` changed?)");
  const std::uint64_t w = r.get_u64();
  if (w != window)
    throw Error("restart state: saved at the start of window " + std::to_string(w) +
                ", the coupler restarts at window " + std::to_string(window));
  const auto& lay = solver_->layout();
  const std::uint64_t nx = r.get_u64(), ny = r.get_u64();
  if (nx != static_cast<std::uint64_t>(lay.nx()) || ny != static_cast<std::uint64_t>(lay.ny()))
    throw Error("restart state: saved on a grid of " + std::to_string(nx) + " x " +
                std::to_string(ny) + " cells, this grid has " + std::to_string(lay.nx()) + " x " +
                std::to_string(lay.ny()) + " (`[grid]` changed?)");
  const std::uint64_t np = r.get_u64();
  if (np != points())
    throw Error("restart state: saved with " + std::to_string(np) + " interface points, the body has " +
                std::to_string(points()) + " (the body or `point_spacing` changed?)");
  Memory m;
  m.solver.u = get_vec(r, lay.n_u(), false);
  m.solver.v = get_vec(r, lay.n_v(), false);
  m.solver.p = get_vec(r, lay.n_p(), false);
  m.solver.nu_old = get_vec(r, lay.n_u(), true);
  m.solver.nv_old = get_vec(r, lay.n_v(), true);
  m.solver.dt_old = r.get_double();
  m.solver.t = r.get_double();
  m.solver.steps = static_cast<long>(r.get_u64());
  m.solver.p_prev = get_vec(r, lay.n_p(), true);
  m.solver.p_time = r.get_double();
  m.solver.p_prev_time = r.get_double();
  m.solver.have_p_time = r.get_u64() != 0;
  m.solver.r_u = get_vec(r, lay.n_u(), true);
  m.solver.r_v = get_vec(r, lay.n_v(), true);
  m.solver.indicator.u = get_vec(r, lay.n_u(), true);
  m.solver.indicator.v = get_vec(r, lay.n_v(), true);
  for (auto* v : {&m.u_start, &m.d_start, &m.x, &m.u_last}) {
    v->assign(2 * points(), 0.0);
    r.get_doubles(std::span<double>(v->data(), v->size()));
  }
  m.substeps = static_cast<int>(r.get_u64());
  const std::vector<double> held = r.get_doubles();
  if (held.size() != 2 * solver_->sharp_bodies().size())
    throw Error("restart state: saved with " + std::to_string(held.size() / 2) +
                " sharp bodies, this case has " + std::to_string(solver_->sharp_bodies().size()) +
                " (the [[body]] list changed?)");
  for (std::size_t k = 0; k + 1 < held.size(); k += 2) m.solver.sharp_held.push_back({held[k], held[k + 1]});
  if (!r.at_end()) {
    const std::uint64_t h = r.get_u64();
    if (h > 1) throw Error("restart state: unknown convection history " + std::to_string(h));
    m.solver.history = h == 0 ? ConvectionScheme::ab2 : ConvectionScheme::semi_implicit;
  }
  r.expect_end();
  set_memory(m);
}

}  // namespace partita::ns2d
