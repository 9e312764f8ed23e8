// The Solver's side of the sharp bodies (solver.hpp, sharp.hpp): adding and moving them, and
// the projection they need, D Z G with their forced faces prescribed, rebuilt when a body moves
// and refactorized only when the set of forced faces changed (docs/fluid_ns2d.md, "Moving sharp
// bodies").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "partita/common/error.hpp"
#include "partita/ns2d/solver.hpp"

namespace partita::ns2d {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

// What the projection of a set of sharp bodies is made of (build_sharp_projection).
struct Solver::SharpBuild {
  std::vector<char> fu, fv;              // forced faces after the release (1 solid, 2 interface)
  std::vector<char> forced_u, forced_v;  // before it (a quadratic target's E2 must be none)
  std::array<std::vector<char>, 2> released;
  SpMat gx, gy, a;  // Z G (x, y) and D Z G with -1 on the decoupled and pinned cells' diagonal
  std::vector<char> decoupled;
  int pin = -1;
  std::vector<char> decoupled_before;  // decoupled cells before the release
  bool unchanged = false;  // the forced set after the release is the current one: gx.. not built
};

SharpBody& Solver::add_sharp_body(std::vector<std::array<double, 2>> outline, bool quadratic) {
  if (has_mixture()) {
    throw Error("ns2d: a sharp-interface body cannot be combined with a mixture density");
  }
  auto body = std::make_unique<SharpBody>(layout_, op_, std::move(outline), quadratic);
  for (const auto& b : sharp_) body->check_apart(*b, layout_);
  // Built into locals first, so a refusal leaves the solver as it was.
  std::vector<SharpBody*> all;
  for (const auto& b : sharp_) all.push_back(b.get());
  all.push_back(body.get());
  SharpBuild build = build_sharp_projection(all);
  sharp_.push_back(std::move(body));
  // No held momentum before the first step: that step takes no inertia, so a body added and
  // then moved at once is not started impulsively by the bookkeeping (its contents' momentum
  // change is then force, as for a body at rest started in a stream).
  sharp_held_.push_back({std::nan(""), std::nan("")});
  commit_sharp_projection(build, all, false);
  return *sharp_.back();
}

void Solver::move_sharp_body(std::size_t index, std::vector<std::array<double, 2>> outline,
                             std::vector<std::array<double, 2>> vertex_velocity) {
  if (index >= sharp_.size()) {
    throw Error("ns2d: move_sharp_body: no sharp body " + std::to_string(index) + " (there are " +
                std::to_string(sharp_.size()) + ")");
  }
  const auto t0 = std::chrono::steady_clock::now();
  SharpBody& old = *sharp_[index];
  SharpBody moved(layout_, op_, std::move(outline), old.quadratic(), std::move(vertex_velocity));
  moved.set_cut_continuity(old.cut_continuity());
  std::vector<SharpBody*> all;
  for (std::size_t k = 0; k < sharp_.size(); ++k) {
    if (k != index) moved.check_apart(*sharp_[k], layout_);
    all.push_back(k == index ? &moved : sharp_[k].get());
  }
  move_stats_.classify_seconds += seconds_since(t0);
  SharpBuild build = build_sharp_projection(all);
  moved.set_inertia(old.inertia());
  old = std::move(moved);  // in place: references to the body stay valid
  all[index] = &old;
  commit_sharp_projection(build, all, true);
  ++move_stats_.moves;
}

void Solver::set_sharp_projection(SharpProjection mode) {
  if (mode == sharp_projection_) return;
  sharp_projection_ = mode;
  if (sharp_.empty()) return;
  std::vector<SharpBody*> all;
  for (const auto& b : sharp_) all.push_back(b.get());
  SharpBuild build = build_sharp_projection(all);
  sharp_fu_.clear();  // the masked system is rebuilt from scratch
  pressure_sharp_.reset();
  commit_sharp_projection(build, all, false);
}

Solver::SharpBuild Solver::build_sharp_projection(const std::vector<SharpBody*>& bodies) const {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& m = layout_;
  const auto& g = m.grid();
  SharpBuild out;
  auto& fu = out.fu;
  auto& fv = out.fv;
  fu.assign(static_cast<std::size_t>(m.n_u()), 0);
  fv.assign(static_cast<std::size_t>(m.n_v()), 0);
  for (const SharpBody* b : bodies) b->mark_forced(fu, fv);
  out.forced_u = fu;
  out.forced_v = fv;
  out.released = {std::vector<char>(fu.size(), 0), std::vector<char>(fv.size(), 0)};
  if (sharp_projection_ == SharpProjection::whole_grid) {
    // Fadlun et al. 2000: the projection corrects every face, so every cell keeps its
    // continuity equation; nothing to release, no matrix to build.
    move_stats_.mask_seconds += seconds_since(t0);
    return out;
  }
  SpMat& gx = out.gx;
  SpMat& gy = out.gy;
  SpMat& a = out.a;
  std::vector<char>& decoupled = out.decoupled;
  auto mask = [&] {
    Vec zu(m.n_u()), zv(m.n_v());
    for (int k = 0; k < m.n_u(); ++k) zu[k] = fu[static_cast<std::size_t>(k)] ? 0.0 : 1.0;
    for (int k = 0; k < m.n_v(); ++k) zv[k] = fv[static_cast<std::size_t>(k)] ? 0.0 : 1.0;
    gx = zu.asDiagonal() * op_.grad_x;
    gy = zv.asDiagonal() * op_.grad_y;
    gx.prune(0.0);
    gy.prune(0.0);
    a = op_.div_u * gx + op_.div_v * gy;
    a.prune(0.0);
    decoupled.assign(static_cast<std::size_t>(m.n_p()), 1);
    for (int k = 0; k < a.outerSize(); ++k) {
      for (SpMat::InnerIterator it(a, k); it; ++it)
        decoupled[static_cast<std::size_t>(it.row())] = 0;
    }
  };
  // The decoupled cells before the release are a function of the forced faces: reused when a
  // move left those as they were.
  if (pressure_sharp_ && fu == sharp_pre_fu_ && fv == sharp_pre_fv_) {
    decoupled = sharp_pre_decoupled_;
  } else {
    mask();
  }
  out.decoupled_before = decoupled;
  // A cell outside every body with all four faces forced has no continuity equation: its net
  // flux through interpolated faces is a mass source in the flow and its pressure is held at 0.
  // Such cells sit on the steps of a curved outline's staircase (about 45 degrees round the
  // Turek-Hron cylinder, 8-12 of them at D/70-D/80, with 0.4-0.6 m/s through them) and at
  // concave corners. Each gets back as a fluid face (sharp.hpp, `release`) the interface face it
  // shares with a coupled cell whose target weight w is the largest (the face farthest from the
  // wall); repeated until no such cell has a coupled neighbour through an interface face.
  std::vector<const SharpBody*> all(bodies.begin(), bodies.end());
  out.released = release_walled_cells(all, fu, fv, decoupled);
  if (pressure_sharp_ && fu == sharp_fu_ && fv == sharp_fv_) {  // the system stays as it is
    out.unchanged = true;
    move_stats_.mask_seconds += seconds_since(t0);
    return out;
  }
  mask();
  // Regions of coupled cells joined through open faces (a row of Z G holds the cells either
  // side of a face, or one cell at the outflow, where p = 0 fixes the level).
  std::vector<int> root(static_cast<std::size_t>(m.n_p()));
  for (int c = 0; c < m.n_p(); ++c) root[static_cast<std::size_t>(c)] = c;
  auto find = [&root](int c) {
    while (root[static_cast<std::size_t>(c)] != c) {
      root[static_cast<std::size_t>(c)] =
          root[static_cast<std::size_t>(root[static_cast<std::size_t>(c)])];
      c = root[static_cast<std::size_t>(c)];
    }
    return c;
  };
  std::vector<char> outflow(static_cast<std::size_t>(m.n_p()), 0);
  for (const SpMat* gm : {&gx, &gy}) {
    const SpMat rows = SpMat(gm->transpose());  // column k of rows = face k's cells
    for (int k = 0; k < rows.outerSize(); ++k) {
      int first = -1, count = 0;
      for (SpMat::InnerIterator it(rows, k); it; ++it) {
        const int c = static_cast<int>(it.row());
        if (first < 0) {
          first = c;
        } else {
          root[static_cast<std::size_t>(find(c))] = find(first);
        }
        ++count;
      }
      if (count == 1) outflow[static_cast<std::size_t>(first)] = 1;
    }
  }
  std::vector<char> region_outflow(static_cast<std::size_t>(m.n_p()), 0);
  std::vector<int> region_size(static_cast<std::size_t>(m.n_p()), 0);
  for (int c = 0; c < m.n_p(); ++c) {
    if (decoupled[static_cast<std::size_t>(c)]) continue;
    const auto r = static_cast<std::size_t>(find(c));
    region_outflow[r] = region_outflow[r] || outflow[static_cast<std::size_t>(c)];
    ++region_size[r];
  }
  const bool singular = m.bc().pressure_singular();
  int main_region = -1;  // without an outflow: the largest region, where the pressure is pinned
  if (singular) {
    for (int c = 0; c < m.n_p(); ++c) {
      if (main_region < 0 || region_size[static_cast<std::size_t>(c)] >
                                 region_size[static_cast<std::size_t>(main_region)]) {
        main_region = c;
      }
    }
  }
  for (int c = 0; c < m.n_p(); ++c) {
    if (decoupled[static_cast<std::size_t>(c)]) continue;
    const int r = find(c);
    if (singular ? r == main_region : region_outflow[static_cast<std::size_t>(r)] != 0) continue;
    std::ostringstream os;
    os << "ns2d: the fluid cell at (" << g.xc(c % m.nx()) << ", " << g.yc(c / m.nx())
       << ") m is enclosed by the faces the sharp bodies force ("
       << region_size[static_cast<std::size_t>(r)]
       << " cells cut off from the rest of the fluid, so their pressure is not determined): a "
          "gap or slot narrower than about two cells, or fluid trapped inside a body; refine the "
          "grid or close the gap";
    throw Error(os.str());
  }
  // Without an outflow the level is pinned in the first cell of the main region (PressureSolver
  // pins cell 0, which a body may cover): that cell is then treated like a decoupled one.
  if (singular) {
    for (int c = 0; c < m.n_p() && out.pin < 0; ++c) {
      if (!decoupled[static_cast<std::size_t>(c)]) out.pin = c;
    }
  }
  move_stats_.mask_seconds += seconds_since(t0);
  return out;
}

SpMat Solver::sharp_pressure_matrix(const SharpBuild& b, bool full_pattern) const {
  const auto& m = layout_;
  // full_pattern: every entry of D G stored (explicit zeros where masked), so every forced set
  // gives one sparsity pattern and CHOLMOD's symbolic analysis is kept across moves.
  SpMat a = full_pattern ? SpMat(0.0 * op_.pressure + b.a) : b.a;
  if (b.pin >= 0) {
    for (int k = 0; k < a.outerSize(); ++k) {
      for (SpMat::InnerIterator it(a, k); it; ++it) {
        if (it.row() == b.pin || it.col() == b.pin) it.valueRef() = 0.0;
      }
    }
    if (!full_pattern) a.prune(0.0);
  }
  std::vector<Eigen::Triplet<double>> diag;
  for (int c = 0; c < m.n_p(); ++c) {
    if (b.decoupled[static_cast<std::size_t>(c)] || c == b.pin) diag.emplace_back(c, c, -1.0);
  }
  SpMat d(m.n_p(), m.n_p());
  d.setFromTriplets(diag.begin(), diag.end());
  SpMat out = a + d;
  if (full_pattern && out.nonZeros() != op_.pressure.nonZeros()) {
    throw NumericalError(
        "ns2d: internal error, the sharp bodies' pressure matrix left the pattern "
        "of D G (" +
        std::to_string(out.nonZeros()) + " entries, D G has " +
        std::to_string(op_.pressure.nonZeros()) + ")");
  }
  return out;
}

void Solver::commit_sharp_projection(SharpBuild& b, const std::vector<SharpBody*>& bodies,
                                     bool moved) {
  const auto& m = layout_;
  for (SharpBody* body : bodies) {
    body->release(b.released[0], b.released[1]);
    body->keep_linear_where_forced(b.forced_u, b.forced_v);
  }
  // Fresh faces (forced before, free now) and freshly covered ones (free before, forced now).
  // Two moves between steps: a face fresh after either is fresh for the next step.
  if (moved && sharp_fu_.size() == b.fu.size()) {
    fresh_u_.resize(b.fu.size(), 0);
    fresh_v_.resize(b.fv.size(), 0);
    for (std::size_t k = 0; k < b.fu.size(); ++k) {
      fresh_u_[k] = fresh_u_[k] || (sharp_fu_[k] && !b.fu[k]);
      move_stats_.fresh_faces += fresh_u_[k];
      move_stats_.covered_faces += !sharp_fu_[k] && b.fu[k];
    }
    for (std::size_t k = 0; k < b.fv.size(); ++k) {
      fresh_v_[k] = fresh_v_[k] || (sharp_fv_[k] && !b.fv[k]);
      move_stats_.fresh_faces += fresh_v_[k];
      move_stats_.covered_faces += !sharp_fv_[k] && b.fv[k];
    }
  }
  // The matrix is a function of the forced faces after the release alone (decoupled cells and
  // the pin follow from them): refactorize only when those changed.
  const bool same = pressure_sharp_ && sharp_fu_ == b.fu && sharp_fv_ == b.fv;
  sharp_fu_ = b.fu;
  sharp_fv_ = b.fv;
  sharp_pre_fu_ = b.forced_u;
  sharp_pre_fv_ = b.forced_v;
  sharp_pre_decoupled_ = b.decoupled_before;
  if (sharp_projection_ == SharpProjection::whole_grid) {
    decoupled_.assign(static_cast<std::size_t>(m.n_p()), 0);
    sharp_pin_ = -1;
    return;
  }
  if (!same) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!moved) {
      // A body added: the pattern of the masked matrix itself, as a fixed body always had.
      pressure_sharp_ =
          std::make_unique<PressureSolver>(sharp_pressure_matrix(b, false), op_.vol_p, false);
      sharp_full_pattern_ = false;
    } else if (!sharp_full_pattern_ || sharp_refactor_ == SharpRefactorization::full) {
      pressure_sharp_ =
          std::make_unique<PressureSolver>(sharp_pressure_matrix(b, true), op_.vol_p, false);
      sharp_full_pattern_ = true;
      ++move_stats_.analyses;
    } else {
      pressure_sharp_->refactor(sharp_pressure_matrix(b, true));
      ++move_stats_.refactorizations;
    }
    if (moved) move_stats_.factorize_seconds += seconds_since(t0);
  }
  if (b.unchanged) return;  // Z G, the decoupled cells and the pin are those of the system kept
  grad_x_sharp_ = std::move(b.gx);
  grad_y_sharp_ = std::move(b.gy);
  decoupled_ = std::move(b.decoupled);
  sharp_pin_ = b.pin;
}

bool Solver::inside_sharp(const std::vector<const SharpBody*>& bodies, int c) const {
  const auto& g = layout_.grid();
  const double x = g.xc(c % layout_.nx()), y = g.yc(c / layout_.nx());
  const bool px = layout_.bc().periodic_x(), py = layout_.bc().periodic_y();
  for (const SharpBody* b : bodies) {
    for (int kx = px ? -1 : 0; kx <= (px ? 1 : 0); ++kx) {
      for (int ky = py ? -1 : 0; ky <= (py ? 1 : 0); ++ky) {
        if (b->inside(x + kx * g.lx(), y + ky * g.ly())) return true;
      }
    }
  }
  return false;
}

std::array<std::vector<char>, 2> Solver::release_walled_cells(
    const std::vector<const SharpBody*>& bodies, std::vector<char>& fu, std::vector<char>& fv,
    std::vector<char>& decoupled) const {
  const auto& m = layout_;
  // The candidates, found once (the inside test walks the outlines): decoupled cells outside.
  std::vector<int> walled;
  for (int c = 0; c < m.n_p(); ++c) {
    if (decoupled[static_cast<std::size_t>(c)] && !inside_sharp(bodies, c)) walled.push_back(c);
  }
  std::vector<double> wu(fu.size(), 0.0), wv(fv.size(), 0.0);
  for (const SharpBody* b : bodies) {
    for (const auto& r : b->interface_u()) wu[static_cast<std::size_t>(r.face)] = r.w;
    for (const auto& r : b->interface_v()) wv[static_cast<std::size_t>(r.face)] = r.w;
  }
  using RowMat = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  const std::array<RowMat, 2> cells_of = {RowMat(op_.grad_x),
                                          RowMat(op_.grad_y)};              // row f: its cells
  const std::array<const SpMat*, 2> faces_of = {&op_.grad_x, &op_.grad_y};  // column c: its faces
  const std::array<std::vector<char>*, 2> kind = {&fu, &fv};
  const std::array<const std::vector<double>*, 2> weight = {&wu, &wv};
  // Face f of cell c: an interface face (kind 2) with a coupled cell on its other side.
  auto opens_onto_coupled = [&](int dir, int f, int c) {
    if ((*kind[static_cast<std::size_t>(dir)])[static_cast<std::size_t>(f)] != 2) return false;
    for (RowMat::InnerIterator jt(cells_of[static_cast<std::size_t>(dir)], f); jt; ++jt) {
      const int o = static_cast<int>(jt.col());
      if (o != c && !decoupled[static_cast<std::size_t>(o)]) return true;
    }
    return false;
  };
  std::array<std::vector<char>, 2> out{std::vector<char>(fu.size(), 0),
                                       std::vector<char>(fv.size(), 0)};
  for (bool changed = true; changed;) {
    changed = false;
    for (const int c : walled) {
      if (!decoupled[static_cast<std::size_t>(c)]) continue;
      int best = -1, best_dir = 0;
      double best_w = -1.0;
      for (int dir = 0; dir < 2; ++dir) {
        for (SpMat::InnerIterator it(*faces_of[static_cast<std::size_t>(dir)], c); it; ++it) {
          const int f = static_cast<int>(it.row());
          const double w = (*weight[static_cast<std::size_t>(dir)])[static_cast<std::size_t>(f)];
          if (w > best_w && opens_onto_coupled(dir, f, c)) {
            best = f;
            best_dir = dir;
            best_w = w;
          }
        }
      }
      if (best < 0) continue;
      (*kind[static_cast<std::size_t>(best_dir)])[static_cast<std::size_t>(best)] = 0;
      out[static_cast<std::size_t>(best_dir)][static_cast<std::size_t>(best)] = 1;
      decoupled[static_cast<std::size_t>(c)] = 0;
      changed = true;
    }
  }
  return out;
}

std::size_t Solver::decoupled_cells(bool fluid_only) const {
  std::vector<const SharpBody*> bodies;
  for (const auto& b : sharp_) bodies.push_back(b.get());
  std::size_t n = 0;
  for (int c = 0; c < static_cast<int>(decoupled_.size()); ++c) {
    if (decoupled_[static_cast<std::size_t>(c)] && !(fluid_only && inside_sharp(bodies, c))) ++n;
  }
  return n;
}

}  // namespace partita::ns2d
