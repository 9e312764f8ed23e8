// Restart state of the solid's participant modes (protocol 2, partita/interfaces/state.hpp):
// what DirichletNeumannSolid and ImmersedSolid hold at the start of a window, as a checked blob.
// Apart from participant.cpp so that partita_fem does not depend on the interfaces library.
#include <string>

#include "partita/common/error.hpp"
#include "partita/fem/participant.hpp"
#include "partita/interfaces/state.hpp"

namespace partita::fem {

namespace {

constexpr const char* kDnTag = "partita-solid dirichlet-neumann 1";  // a dead traction
// The last input's meaning differs with participant.reads and .load (a load vector or a nodal
// traction): each has its own tag, so a blob is not restored into another kind.
constexpr const char* kDnFollowerTag = "partita-solid dirichlet-neumann follower 1";
constexpr const char* kDnForceTag = "partita-solid dirichlet-neumann force 1";
constexpr const char* kIfemTag = "partita-solid ifem 1";

const char* dn_tag(InterfaceReads reads, InterfaceLoad load) {
  if (reads == InterfaceReads::force) return kDnForceTag;
  return load == InterfaceLoad::follower ? kDnFollowerTag : kDnTag;
}

std::span<const double> span_of(const Eigen::VectorXd& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

// The header every blob starts with: what wrote it, for which window and mesh size.
void put_header(StateWriter& w, const char* tag, std::uint64_t window, std::size_t dofs) {
  w.put(std::string(tag));
  w.put(window);
  w.put(static_cast<std::uint64_t>(dofs));
}

void check_header(StateReader& r, const char* tag, std::uint64_t window, std::size_t dofs) {
  const std::string got = r.get_string();
  if (got != tag)
    throw Error("restart state: written by `" + got + "`, this is `" + std::string(tag) +
                "` (the case's participant.mode changed, or its reads or load?)");
  const std::uint64_t w = r.get_u64();
  if (w != window)
    throw Error("restart state: saved at the start of window " + std::to_string(w) +
                ", the coupler restarts at window " + std::to_string(window));
  const std::uint64_t n = r.get_u64();
  if (n != dofs)
    throw Error("restart state: saved with " + std::to_string(n) + " DOFs, this mesh has " +
                std::to_string(dofs) + " (mesh.size or the mesh file changed?)");
}

void get_vector(StateReader& r, Eigen::VectorXd& v, std::size_t n) {
  v.resize(static_cast<Eigen::Index>(n));
  r.get_doubles(std::span<double>(v.data(), n));
}

}  // namespace

std::vector<std::uint8_t> DirichletNeumannSolid::save_state(std::uint64_t window) const {
  StateWriter w;
  put_header(w, dn_tag(reads_, load_), window, model_.num_dofs());
  w.put(static_cast<std::uint64_t>(started_ ? 1 : 0));
  w.put(static_cast<std::uint64_t>(have_load_ ? 1 : 0));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model_.num_dofs()));
  const bool s = started_ && ga_;
  w.put(span_of(s ? ga_->u() : zero));
  w.put(span_of(s ? ga_->v() : zero));
  w.put(span_of(s ? ga_->a() : zero));
  w.put(s ? ga_->time() : 0.0);
  w.put(static_cast<std::uint64_t>(s ? ga_->state().step : 0));
  w.put(span_of(last_load_));
  return w.bytes();
}

void DirichletNeumannSolid::restore_state(std::span<const std::uint8_t> blob,
                                          std::uint64_t window) {
  if (!ga_) throw Error("internal: DirichletNeumannSolid::restore_state before start()");
  StateReader r(blob, "partita-solid restart state");
  const std::size_t n = model_.num_dofs();
  check_header(r, dn_tag(reads_, load_), window, n);
  const bool started = r.get_u64() != 0;
  const bool have_load = r.get_u64() != 0;
  GeneralizedAlpha::State st;
  get_vector(r, st.u, n);
  get_vector(r, st.v, n);
  get_vector(r, st.a, n);
  st.t = r.get_double();
  st.step = static_cast<int>(r.get_u64());
  Eigen::VectorXd load;
  get_vector(r, load, n);
  r.expect_end();
  started_ = started;
  have_load_ = have_load;
  last_load_ = load;
  if (started_) ga_->restore(st);
}

std::vector<std::uint8_t> ImmersedSolid::save_state(std::uint64_t window) const {
  StateWriter w;
  put_header(w, kIfemTag, window, model_.num_dofs());
  w.put(span_of(u_));
  w.put(span_of(v_));
  w.put(t_);
  w.put(std::span<const double>(force_.data(), force_.size()));
  return w.bytes();
}

void ImmersedSolid::restore_state(std::span<const std::uint8_t> blob, std::uint64_t window) {
  StateReader r(blob, "partita-solid restart state");
  const std::size_t n = model_.num_dofs();
  check_header(r, kIfemTag, window, n);
  Eigen::VectorXd u, v;
  get_vector(r, u, n);
  get_vector(r, v, n);
  const double t = r.get_double();
  std::vector<double> force(force_.size());
  r.get_doubles(force);
  r.expect_end();
  u_ = u;
  v_ = v;
  t_ = t;
  force_ = force;
  // The diagnostics: f_int is a function of the state (the same call as evaluate(), so the
  // same bits); the excess inertia is what is left of the saved force (a is not saved).
  model_.assemble(u_, f_int_, nullptr, 1.0, model_.viscous() ? &v_ : nullptr);
  inertia_ = Eigen::VectorXd::Zero(f_int_.size());
  if (mode_ == CouplingMode::ifem)
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      for (int c = 0; c < 2; ++c) {
        const auto k = static_cast<Eigen::Index>(nodes_[i]) * 2 + c;
        inertia_(k) = gravity_(k) - f_int_(k) - force_[2 * i + static_cast<std::size_t>(c)];
      }
}

}  // namespace partita::fem
