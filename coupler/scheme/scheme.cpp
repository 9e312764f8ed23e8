#include "coupler/scheme/scheme.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "partita/common/error.hpp"

namespace partita::coupler {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string history_text(const std::vector<double>& h) {
  std::ostringstream os;
  os.precision(3);
  os << "[";
  for (std::size_t i = 0; i < h.size(); ++i) os << (i ? ", " : "") << h[i];
  os << "]";
  return os.str();
}

}  // namespace

CouplingScheme::CouplingScheme(const CaseSpec& spec, std::map<std::string, Link*> links,
                               std::map<std::string, Eigen::Index> sizes,
                               std::unique_ptr<Acceleration> acc, SchemeObserver& observer)
    : spec_(spec),
      links_(std::move(links)),
      sizes_(std::move(sizes)),
      acc_(std::move(acc)),
      observer_(observer),
      monitor_(spec.convergence),
      predictor_(spec.predictor) {
  // The iterated vector: what the second participant writes (serial), or what both write,
  // second's first (parallel). Its layout is fixed for the whole run.
  Eigen::Index offset = 0;
  auto add_fields_of = [&](const std::string& who) {
    for (const auto& x : spec_.exchanges) {
      if (x.from != who) continue;
      blocks_.push_back({x.field, offset, sizes_.at(x.field)});
      offset += sizes_.at(x.field);
    }
  };
  add_fields_of(spec_.second);
  if (!is_serial(spec_.scheme)) add_fields_of(spec_.first);
  if (acc_) acc_->initialize(blocks_);
}

Eigen::VectorXd CouplingScheme::pack(const FieldMap& m) const {
  Eigen::Index n = 0;
  for (const auto& b : blocks_) n += b.size;
  Eigen::VectorXd x(n);
  for (const auto& b : blocks_) x.segment(b.offset, b.size) = m.at(b.name);
  return x;
}

FieldMap CouplingScheme::unpack(const Eigen::VectorXd& x) const {
  FieldMap m;
  for (const auto& b : blocks_) m[b.name] = x.segment(b.offset, b.size);
  return m;
}

double CouplingScheme::amplification(const Eigen::VectorXd& dx, const Eigen::VectorXd& dh) const {
  // |D dH| / |D dx| with D scaling each block to unit size: the growth of a perturbation through
  // one pass, a lower bound of the map's Lipschitz constant and, once the iteration has aligned
  // with the dominant eigenvector, an estimate of |lambda_max| (power iteration).
  const double den = scale_.cwiseProduct(dx).norm();
  if (!(den > 0)) return 0;
  return scale_.cwiseProduct(dh).norm() / den;
}

void CouplingScheme::post_to(const std::string& who, std::uint64_t window,
                             std::uint32_t iteration, bool checkpointing, const FieldMap& reads) {
  wire::Step step;
  step.flags = wire::kOngoing;
  if (iteration == 0 && window > 0) step.flags |= wire::kWindowComplete;
  if (checkpointing) step.flags |= iteration == 0 ? wire::kWriteCheckpoint : wire::kReadCheckpoint;
  if (saving_ && iteration == 0) step.flags |= wire::kSaveState;
  step.window = window;
  step.iteration = iteration;
  step.time = static_cast<double>(window) * spec_.window_size;
  for (const auto& x : spec_.exchanges) {
    if (x.to != who) continue;
    const auto& v = reads.at(x.field);
    step.fields.push_back({x.field, x.components, std::vector<double>(v.data(), v.data() + v.size())});
  }
  links_.at(who)->post(step);
}

FieldMap CouplingScheme::collect_from(const std::string& who, std::uint64_t window,
                                      std::uint32_t iteration) {
  wire::Advance adv = links_.at(who)->collect();
  if (!std::isfinite(adv.compute_seconds) || adv.compute_seconds < 0) {
    throw CommunicationError("participant `" + who + "` reported compute_seconds = " +
                             std::to_string(adv.compute_seconds) + " in window " +
                             std::to_string(window) +
                             ": it must be the finite, non-negative wall time of its solve.");
  }
  const bool asked = saving_ && iteration == 0;
  if (adv.has_state && !asked) {
    throw CommunicationError("participant `" + who + "` sent its state with the Advance of window " +
                             std::to_string(window) + ", iteration " + std::to_string(iteration) +
                             ", which did not ask for it (no SaveState flag).");
  }
  if (asked) {
    if (!adv.has_state) {
      throw CommunicationError(
          "participant `" + who + "` sent no state with its Advance of window " +
          std::to_string(window) + ", whose Step asked for it (SaveState flag, restart " +
          "checkpoint every run.checkpoint_interval windows): it must call save_state() when " +
          "requires_saving_state() is true.");
    }
    pending_->participants[who] = std::move(adv.state);
  }
  auto& tot = totals_.participants[who];
  tot.compute_seconds += adv.compute_seconds;
  tot.solves += 1;

  if (!(std::abs(adv.dt - spec_.window_size) <= 1e-9 * spec_.window_size)) {  // NaN fails too
    throw CommunicationError("participant `" + who + "` advanced by dt = " + std::to_string(adv.dt) +
                             " s in window " + std::to_string(window) +
                             ", but the coupling window is " + std::to_string(spec_.window_size) +
                             " s. Participants must advance by window_size() (no subcycling yet).");
  }
  FieldMap out;
  for (const auto& x : spec_.exchanges) {
    if (x.from != who) continue;
    const wire::FieldData* f = nullptr;
    for (const auto& g : adv.fields) {
      if (g.name == x.field) f = &g;
    }
    if (!f) {
      throw CommunicationError("participant `" + who + "` did not send field `" + x.field +
                               "` in window " + std::to_string(window) +
                               "; the case says it writes it.");
    }
    const auto expected = static_cast<std::size_t>(sizes_.at(x.field));
    if (f->values.size() != expected) {
      throw CommunicationError("participant `" + who + "` sent " + std::to_string(f->values.size()) +
                               " values for `" + x.field + "`, expected " +
                               std::to_string(expected) + ".");
    }
    Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(f->values.data(), f->values.size());
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) {
        throw NumericalError("coupling diverged: participant `" + who +
                             "` returned a non-finite value in `" + x.field + "` (window " +
                             std::to_string(window) + ", iteration " + std::to_string(iteration) +
                             ", entry " + std::to_string(i) +
                             "). Likely cause: an unstable coupling (added-mass effect) or a "
                             "participant that failed without saying so.");
      }
    }
    out[x.field] = std::move(v);
  }
  return out;
}

FieldMap CouplingScheme::pass(std::uint64_t window, std::uint32_t iteration, bool checkpointing,
                              const Eigen::VectorXd& x) {
  const FieldMap in = unpack(x);
  FieldMap a, b;
  if (is_serial(spec_.scheme)) {
    post_to(spec_.first, window, iteration, checkpointing, in);
    a = collect_from(spec_.first, window, iteration);
    post_to(spec_.second, window, iteration, checkpointing, a);
    b = collect_from(spec_.second, window, iteration);
  } else {
    // Jacobi: both read from x~; posting both before collecting lets them run concurrently.
    post_to(spec_.first, window, iteration, checkpointing, in);
    post_to(spec_.second, window, iteration, checkpointing, in);
    a = collect_from(spec_.first, window, iteration);
    b = collect_from(spec_.second, window, iteration);
  }
  a.insert(b.begin(), b.end());
  return a;
}

SchemeState CouplingScheme::state() const {
  SchemeState st;
  st.window = totals_.windows;
  st.values = values_;
  st.predictor = predictor_.history();
  st.scale = scale_;
  if (acc_) {
    st.acceleration_kind = acc_->name();
    st.acceleration = acc_->save();
  }
  st.windows = totals_.windows;
  st.iterations = totals_.iterations;
  st.windows_not_converged = totals_.windows_not_converged;
  st.max_iterations_in_a_window = totals_.max_iterations_in_a_window;
  st.probe_amplification = totals_.probe_amplification;
  return st;
}

void CouplingScheme::restore(const SchemeState& st) {
  const std::string what = "restart checkpoint (window " + std::to_string(st.window) + "): ";
  if (st.window == 0 || st.window > spec_.windows) {
    throw Error(what + "the window must be in [1, " + std::to_string(spec_.windows) +
                "], the windows of this case.");
  }
  for (const auto& x : spec_.exchanges) {
    const auto it = st.values.find(x.field);
    if (it == st.values.end() || it->second.size() != sizes_.at(x.field)) {
      throw Error(what + "field `" + x.field + "` has " +
                  (it == st.values.end() ? std::string("no values")
                                         : std::to_string(it->second.size()) + " values") +
                  "; this run exchanges " + std::to_string(sizes_.at(x.field)) + ".");
    }
  }
  Eigen::Index n = 0;
  for (const auto& b : blocks_) n += b.size;
  if (st.predictor.empty() || st.scale.size() != n) {
    throw Error(what + "the predictor history or the scaling of the iterated vector is missing "
                "or does not have " + std::to_string(n) + " entries.");
  }
  for (const auto& v : st.predictor) {
    if (v.size() != n) {
      throw Error(what + "a predictor vector has " + std::to_string(v.size()) +
                  " entries; the iterated vector has " + std::to_string(n) + ".");
    }
  }
  const std::string kind = acc_ ? acc_->name() : "";
  if (st.acceleration_kind != kind) {
    throw Error(what + "it holds the memory of acceleration `" + st.acceleration_kind +
                "`, but this run uses `" + (kind.empty() ? "none" : kind) + "`.");
  }
  if (acc_) acc_->load(st.acceleration);
  values_ = st.values;
  predictor_.restore(st.predictor);
  scale_ = st.scale;
  totals_.windows = st.windows;
  totals_.iterations = st.iterations;
  totals_.windows_not_converged = st.windows_not_converged;
  totals_.max_iterations_in_a_window = st.max_iterations_in_a_window;
  totals_.probe_amplification = st.probe_amplification;
  first_window_ = st.window;
  restored_ = true;
}

void CouplingScheme::begin_checkpoint(std::uint64_t n) {
  const auto every = spec_.checkpoint_interval;
  // The window a restart begins with has its checkpoint already (the one restarted from).
  saving_ = every > 0 && n > 0 && n % every == 0 && !(restored_ && n == first_window_);
  pending_.reset();
  if (saving_) {
    pending_.emplace();
    pending_->scheme = state();
    pending_->scheme.window = n;
  }
}

void CouplingScheme::run(const FieldMap& initial) {
  if (restored_) {
    for (std::uint64_t n = first_window_; n < spec_.windows; ++n) {
      if (is_implicit(spec_.scheme)) {
        run_implicit_window(n);
      } else {
        run_explicit_window(n);
      }
    }
    return;
  }
  values_ = initial;
  Eigen::VectorXd x0 = pack(values_);
  scale_ = Eigen::VectorXd::Ones(x0.size());
  for (const auto& b : blocks_) {
    const double n = x0.segment(b.offset, b.size).norm() / std::sqrt(static_cast<double>(b.size));
    if (n > 0) scale_.segment(b.offset, b.size).setConstant(1.0 / n);
  }
  predictor_.push(x0);
  const bool implicit = is_implicit(spec_.scheme);
  if (!implicit && spec_.stability_probe > 0) probe_stability();
  for (std::uint64_t n = 0; n < spec_.windows; ++n) {
    if (implicit) {
      run_implicit_window(n);
    } else {
      run_explicit_window(n);
    }
  }
}

void CouplingScheme::accept(std::uint64_t n, WindowRecord& rec, const FieldMap& out,
                            const Eigen::VectorXd& x) {
  for (const auto& [k, v] : out) values_[k] = v;
  predictor_.push(x);
  totals_.windows += 1;
  totals_.iterations += static_cast<std::uint64_t>(rec.iterations);
  totals_.max_iterations_in_a_window = std::max(totals_.max_iterations_in_a_window, rec.iterations);
  if (!rec.converged) totals_.windows_not_converged += 1;
  rec.window = n;
  rec.time = static_cast<double>(n + 1) * spec_.window_size;
  observer_.on_window(rec, values_);
  if (pending_) {
    // Both participants answered the SaveState flag (collect_from() insists): the checkpoint
    // is complete, and the window it starts has been accepted.
    saving_ = false;
    observer_.on_checkpoint(*pending_);
    pending_.reset();
  }
}

void CouplingScheme::probe_stability() {
  // The spectral radius of the Jacobian of one coupling pass at the initial state, by Arnoldi's
  // method on finite differences: J v ~ (H(x0 + s v) - H(x0)) / s, v of a small scaled size s so
  // the probe never leaves the linear range (plain iterations of an unstable map would: on the
  // tube they leave the tube law's range within a few passes). Each pass is window 0 from the
  // same checkpoint; afterwards the participants restore it once more and the explicit window 0
  // runs as usual, so results are exactly those of the explicit scheme.
  //
  // Arnoldi, not the power iteration the probe first used: k passes give the k Ritz values of
  // the Krylov space, whose largest modulus converges to an outlying eigenvalue in a few passes
  // where the power iteration's norm ratio can stay far below it. On the Turek-Hron FSI3 flag
  // the power iteration from the start-up response read 0.31 after three passes (it had not
  // turned from the flag's axial mode, excited by the starting flow, to the transverse one) and
  // the explicit run grew by 1.5 per window. The start vector therefore also holds a fixed
  // pseudo-random part, so every mode is in the Krylov space from the first pass.
  const Eigen::VectorXd x0 = pack(values_);
  const Eigen::VectorXd h0 = pack(pass(0, 0, true, x0));
  probed_ = true;
  // Work in scaled coordinates y = D x (each block to unit size).
  const Eigen::Index n = x0.size();
  Eigen::VectorXd start = scale_.cwiseProduct(h0 - x0);
  Eigen::VectorXd noise(n);
  std::uint64_t seed = 0x9e3779b97f4a7c15ull;
  for (Eigen::Index i = 0; i < n; ++i) {  // splitmix64: the same vector in every run
    seed += 0x9e3779b97f4a7c15ull;
    std::uint64_t z = seed;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    noise[i] = static_cast<double>(z >> 11) / 9007199254740992.0 - 0.5;
  }
  noise.normalize();
  start = start.norm() > 0 ? Eigen::VectorXd(start.normalized() + noise) : noise;
  // Perturbation size: 1e-4 of the (scaled) state, well above round-off of a 1e-10 Newton
  // solve and well inside the linear range.
  const double size = 1e-4 * std::max(1.0, scale_.cwiseProduct(x0).norm());
  const int m = spec_.stability_probe;
  Eigen::MatrixXd V(n, m + 1), H = Eigen::MatrixXd::Zero(m + 1, m);
  V.col(0) = start.normalized();
  int k = 0;
  for (; k < m; ++k) {
    const Eigen::VectorXd dx = (size * V.col(k)).cwiseQuotient(scale_);
    Eigen::VectorXd w =
        scale_.cwiseProduct(pack(pass(0, static_cast<std::uint32_t>(k + 1), true, x0 + dx)) - h0) /
        size;
    if (!w.allFinite()) throw NumericalError("stability probe: a participant returned non-finite "
                                             "values for a perturbation of size " +
                                             std::to_string(size) + " of its interface");
    for (int i = 0; i <= k; ++i) {  // modified Gram-Schmidt
      H(i, k) = V.col(i).dot(w);
      w -= H(i, k) * V.col(i);
    }
    H(k + 1, k) = w.norm();
    if (!(H(k + 1, k) > 1e-12 * H.col(k).head(k + 1).norm())) {  // invariant subspace: exact
      ++k;
      break;
    }
    V.col(k + 1) = w / H(k + 1, k);
  }
  double amp = 0;
  if (k > 0) {
    const Eigen::EigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(k, k), false);
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i)
      amp = std::max(amp, std::abs(es.eigenvalues()[i]));
  }
  probe_passes_ = k + 1;
  totals_.probe_amplification = amp;
  // Explicit staggering is stricter than the iteration. On the tube, backward Euler makes the
  // fluid's pressure respond to the second difference of the area (continuity gives v from
  // (A^{n+1} - A^n)/dt, momentum p from (v^{n+1} - v^n)/dt), so an interface error lagged by
  // one window obeys e^{n+1} = lambda (e^n - 2 e^{n-1} + e^{n-2}). Its characteristic
  // polynomial mu^3 = lambda (mu - 1)^2 has the root mu = -1 at lambda = -1/4: the explicit
  // scheme is stable only for |lambda| < 1/4 (docs/tube_stability.md, measured there too).
  std::ostringstream os;
  os.precision(3);
  // Where the interface error is lagged by one window only (e^{n+1} = lambda e^n: a rigid body's
  // added mass, IFEM's lagged inertia) the bound is |lambda| < 1 instead; between 1/4 and 1 the
  // probe alone cannot tell which applies, so the warning says so.
  if (amp > 1.0) {
    os << "WARNING: stability probe: one coupling pass amplifies interface perturbations by "
       << amp << " > 1. Explicit coupling (" << to_string(spec_.scheme)
       << ") is unstable for this case (added-mass effect): its results will be wrong or "
       << "diverge. Use scheme = \"serial-implicit\" with acceleration kind = \"iqn-ils\".";
  } else if (amp > 0.25) {
    os << "WARNING: stability probe: one coupling pass amplifies interface perturbations by "
       << amp << " > 1/4, the explicit bound where the fluid responds to the second difference "
       << "of the interface motion (the tube); where it responds with a lag of one window "
       << "(a rigid body's added mass, IFEM) the bound is 1. Explicit coupling ("
       << to_string(spec_.scheme) << ") may be unstable here (added-mass effect): check its "
       << "history, or use scheme = \"serial-implicit\" with acceleration kind = \"iqn-ils\".";
  } else {
    os << "stability probe: amplification " << amp << " < 1/4: explicit coupling is stable here.";
  }
  observer_.log(os.str());
}

void CouplingScheme::run_explicit_window(std::uint64_t n) {
  const auto t0 = std::chrono::steady_clock::now();
  begin_checkpoint(n);
  WindowRecord rec;
  rec.iterations = 1;
  rec.relaxation = std::numeric_limits<double>::quiet_NaN();
  rec.amplification = n == 0 ? totals_.probe_amplification : 0;
  const Eigen::VectorXd x = pack(values_);
  // After the probe the participants hold window-0 state of an iteration: restore it first.
  const bool restore = n == 0 && probed_;
  FieldMap out = pass(n, restore ? static_cast<std::uint32_t>(probe_passes_) : 0u, restore, x);
  FieldMap old = values_;
  rec.residuals = monitor_.measure(out, old);
  rec.wall_seconds = seconds_since(t0);
  const Eigen::VectorXd h = pack(out);
  accept(n, rec, out, h);
  watch_explicit(n, h);
}

void CouplingScheme::watch_explicit(std::uint64_t n, const Eigen::VectorXd& x) {
  // An unstable explicit scheme's interface error grows like mu^n with mu = -|mu| or a complex
  // pair: it changes sign within a few windows. A physical history changes smoothly, its second
  // difference a fraction W/T of its first. So: over the last kWindows windows the second
  // difference is at least half the first (the median of the windows) AND the second grew by
  // kGrowth (1.33 per window): the added-mass instability, stopped with a message instead of left to
  // crash a participant (the FSI3 flag inverted an element after 52 windows, growing by about
  // 1.5 per window, the tube law left its range). Smooth start-up growth (the ramped inflow of
  // FSI3 grows the first difference 2500-fold in 50 windows) has a ratio far below 1/2.
  // coupling.explicit_divergence = "warn" logs it once and goes on.
  constexpr std::size_t kWindows = 8;
  constexpr double kGrowth = 10.0, kRatio = 0.5;
  if (watch_prev2_.size() == x.size()) {
    const double d1 = scale_.cwiseProduct(x - watch_prev_).norm();
    const double d2 = scale_.cwiseProduct(x - 2.0 * watch_prev_ + watch_prev2_).norm();
    watch_.push_back({d2, d1 > 0 ? d2 / d1 : 0.0});
    if (watch_.size() > kWindows) watch_.erase(watch_.begin());
    bool oscillating = false;
    if (watch_.size() == kWindows) {  // the median ratio: one smooth window does not hide it
      std::vector<double> r;
      for (const auto& w : watch_) r.push_back(w[1]);
      std::nth_element(r.begin(), r.begin() + kWindows / 2, r.end());
      oscillating = r[kWindows / 2] >= kRatio;
    }
    // The second difference itself must grow: a body accelerating under a steady load while it
    // vibrates has a large ratio and a growing first difference, but a bounded second one.
    const double growth = watch_.front()[0] > 0 ? watch_.back()[0] / watch_.front()[0] : 0.0;
    if (oscillating && growth > kGrowth && !watch_fired_) {
      std::ostringstream os;
      os.precision(3);
      os << "explicit coupling diverged in window " << n << " (t = "
         << (n + 1) * spec_.window_size << " s): the interface changes sign from window to "
         << "window (second difference at least " << kRatio << " of the first, median of the last "
         << kWindows << " windows) and its second difference grew " << growth
         << "-fold over them (" << std::pow(growth, 1.0 / (kWindows - 1))
         << " per window). This is the added-mass instability of " << to_string(spec_.scheme)
         << " coupling";
      if (probed_)
        os << " (the stability probe estimated an amplification of "
           << totals_.probe_amplification << " per pass)";
      os << ". Use scheme = \"serial-implicit\" with acceleration kind = \"iqn-ils\" or "
            "\"iqn-imvj\".";
      if (spec_.stop_on_explicit_divergence) throw NumericalError(os.str());
      watch_fired_ = true;
      observer_.log("WARNING: " + os.str() + " (coupling.explicit_divergence = \"warn\": the run "
                    "goes on)");
    }
  }
  watch_prev2_ = watch_prev_;
  watch_prev_ = x;
}

void CouplingScheme::run_implicit_window(std::uint64_t n) {
  const auto t0 = std::chrono::steady_clock::now();
  begin_checkpoint(n);
  WindowRecord rec;
  Eigen::VectorXd x = predictor_.predict();
  if (acc_) acc_->start_window();
  FieldMap previous;  // previous iteration's output, for the non-iterated fields
  Eigen::VectorXd x_prev, h_prev;
  double min_residual = 0;
  for (int k = 0;; ++k) {
    FieldMap out = pass(n, static_cast<std::uint32_t>(k), true, x);
    Eigen::VectorXd h = pack(out);
    // Measures: iterated fields against the input x~, the others against the last iteration.
    FieldMap old = previous;
    for (const auto& [name, v] : unpack(x)) old[name] = v;
    rec.residuals = monitor_.measure(out, old);
    rec.field_history.push_back(rec.residuals);
    const Eigen::VectorXd r = h - x;
    const double rnorm = r.norm();
    const double rel = h.norm() > 0 ? rnorm / h.norm() : rnorm;
    rec.residual_history.push_back(rel);
    // Power-iteration estimate of the map's amplification, from steps large enough to be above
    // round-off; the latest one is the best aligned with the dominant mode.
    if (k > 0 && (x - x_prev).norm() > 1e-8 * x.norm()) {
      rec.amplification = amplification(x - x_prev, h - h_prev);
    }
    rec.iterations = k + 1;
    const bool converged =
        ConvergenceMonitor::all_converged(rec.residuals) && rec.iterations >= spec_.min_iterations;
    // Divergence: the residual has grown by divergence_limit over its smallest value in this
    // window, and is not round-off (a relative residual below 1e-8 is never "diverged").
    min_residual = k == 0 ? rnorm : std::min(min_residual, rnorm);
    if (!converged && rnorm > spec_.divergence_limit * min_residual && rel > 1e-8) {
      std::ostringstream os;
      os << "coupling diverged in window " << n << " (t = " << (n + 1) * spec_.window_size
         << " s), iteration " << k << ": the residual grew by a factor "
         << rnorm / min_residual << " > divergence_limit " << spec_.divergence_limit << ".";
      diverged(os.str(), rec);
    }
    if (converged || rec.iterations >= spec_.max_iterations) {
      rec.converged = converged;
      if (!converged) {
        std::ostringstream os;
        os << "window " << n << " did not converge in max_iterations = " << spec_.max_iterations
           << "; residual history " << history_text(rec.residual_history);
        if (acc_) os << ", last relaxation " << acc_->relaxation();
        if (spec_.on_max_iterations == OnMaxIterations::Stop) {
          throw NumericalError(os.str() + ". The case says on_max_iterations = \"stop\". Likely " +
                               "cause: too few iterations for this acceleration, or an unstable " +
                               "scheme; try acceleration kind = \"iqn-ils\" or more iterations.");
        }
        observer_.log("WARNING: " + os.str() + "; accepted (on_max_iterations = \"continue\").");
      }
      if (acc_) {
        rec.relaxation = acc_->relaxation();
        rec.columns = acc_->columns();
        acc_->end_window();
      }
      rec.wall_seconds = seconds_since(t0);
      accept(n, rec, out, h);
      return;
    }
    previous = out;
    x_prev = x;
    h_prev = h;
    x = acc_ ? acc_->accelerate(x, h) : h;
    if (!x.allFinite()) {
      diverged("coupling diverged in window " + std::to_string(n) + ", iteration " +
                   std::to_string(k) + ": the acceleration produced a non-finite interface value.",
               rec);
    }
  }
}

void CouplingScheme::diverged(const std::string& what, const WindowRecord& rec) const {
  std::ostringstream os;
  os << what << " Residual history " << history_text(rec.residual_history);
  if (acc_) os << ", acceleration " << acc_->name() << " (last relaxation " << acc_->relaxation()
               << ", " << acc_->columns() << " columns)";
  if (rec.amplification > 0) os << ", estimated amplification " << rec.amplification;
  os << ". Likely cause: the interface map is unstable (added-mass effect) and the acceleration "
        "does not control it; use acceleration kind = \"iqn-ils\" or a smaller initial relaxation.";
  throw NumericalError(os.str());
}

void CouplingScheme::finish() {
  for (const auto& who : {spec_.first, spec_.second}) {
    wire::Step step;
    step.flags = wire::kWindowComplete;
    step.window = spec_.windows;
    step.time = static_cast<double>(spec_.windows) * spec_.window_size;
    for (const auto& x : spec_.exchanges) {
      if (x.to != who) continue;
      const auto& v = values_.at(x.field);
      step.fields.push_back({x.field, x.components, std::vector<double>(v.data(), v.data() + v.size())});
    }
    links_.at(who)->post(step);
  }
}

}  // namespace partita::coupler
