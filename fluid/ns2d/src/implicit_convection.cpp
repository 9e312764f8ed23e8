// The linearized convection C(a), c(a) and the momentum systems of the semi-implicit step
// (implicit_convection.hpp).
#include "partita/ns2d/implicit_convection.hpp"

#include <algorithm>
#include <sstream>

#include <Eigen/IterativeLinearSolvers>

#include "padded.hpp"
#include "partita/common/error.hpp"

namespace partita::ns2d {

// Per free face visited by convection_terms (x-faces first, in its order): the four transported
// values of its fluxes as entries (position in the value array of cu_ or cv_, weight) and a
// constant (the ghosts' wall speeds), so that update() only weighs them with a_k / l.
struct LinearizedConvection::Stencils {
  std::vector<int> row;              // the face, per visit
  std::vector<std::size_t> offset;   // slot s = 4 visit + k: entries [offset[s], offset[s + 1])
  std::vector<Eigen::Index> position;
  std::vector<double> weight;
  std::vector<double> constant;      // per slot, m/s
};

namespace {

// The position of entry (r, c) in a compressed column-major matrix.
Eigen::Index position_of(const SpMat& a, int r, int c) {
  const auto* inner = a.innerIndexPtr();
  const auto* begin = inner + a.outerIndexPtr()[c];
  const auto* end = inner + a.outerIndexPtr()[c + 1];
  const auto* it = std::lower_bound(begin, end, r);
  if (it == end || *it != r) throw Error("ns2d: internal error, an entry outside its pattern");
  return it - inner;
}

}  // namespace

LinearizedConvection::LinearizedConvection(const MacLayout& layout)
    : layout_(layout), st_(std::make_unique<Stencils>()) {
  const auto& m = layout_;
  using detail::Affine;
  const auto QU = detail::pad_u<Affine>(m, [&](int i, int j) { return Affine::unknown(m.u_index(i, j)); });
  const auto QV = detail::pad_v<Affine>(m, [&](int i, int j) { return Affine::unknown(m.v_index(i, j)); });
  const auto AU = detail::pad_u<double>(m, [](int, int) { return 0.0; });
  const auto AV = detail::pad_v<double>(m, [](int, int) { return 0.0; });
  // First the transported values per slot, as (column, weight); then the pattern; then the
  // positions in it.
  std::vector<int> column;
  std::vector<Eigen::Triplet<double>> tu, tv;
  auto& st = *st_;
  st.offset.push_back(0);
  auto record = [&](std::vector<Eigen::Triplet<double>>& t) {
    return [&](int index, const detail::FluxTerms<Affine>& f) {
      st.row.push_back(index);
      for (const Affine& q : f.q) {
        for (int k = 0; k < q.terms(); ++k) {
          column.push_back(q.index(k));
          st.weight.push_back(q.weight(k));
          t.emplace_back(index, q.index(k), 0.0);
        }
        st.offset.push_back(st.weight.size());
        st.constant.push_back(q.constant());
      }
    };
  };
  detail::convection_terms(m, AU, AV, QU, QV, record(tu), record(tv));
  cu_.resize(m.n_u(), m.n_u());
  cv_.resize(m.n_v(), m.n_v());
  cu_.setFromTriplets(tu.begin(), tu.end());
  cv_.setFromTriplets(tv.begin(), tv.end());
  cu_.makeCompressed();
  cv_.makeCompressed();
  // The x-faces' visits come first: their entries are the first tu.size().
  const std::size_t entries_u = tu.size();
  st.position.resize(st.weight.size());
  for (std::size_t slot = 0; slot + 1 < st.offset.size(); ++slot) {
    const int row = st.row[slot / 4];
    for (std::size_t e = st.offset[slot]; e < st.offset[slot + 1]; ++e) {
      st.position[e] = position_of(e < entries_u ? cu_ : cv_, row, column[e]);
    }
  }
  wall_u_ = Vec::Zero(m.n_u());
  wall_v_ = Vec::Zero(m.n_v());
}

LinearizedConvection::~LinearizedConvection() = default;

void LinearizedConvection::update(const Vec& au, const Vec& av, double t) {
  const auto& m = layout_;
  Vec uu = au, vv = av;
  apply_dirichlet(m, t, uu, vv);
  const auto AU = detail::pad_u<double>(m, [&](int i, int j) { return uu[m.u_index(i, j)]; });
  const auto AV = detail::pad_v<double>(m, [&](int i, int j) { return vv[m.v_index(i, j)]; });
  std::fill(cu_.valuePtr(), cu_.valuePtr() + cu_.nonZeros(), 0.0);
  std::fill(cv_.valuePtr(), cv_.valuePtr() + cv_.nonZeros(), 0.0);
  wall_u_.setZero();
  wall_v_.setZero();
  const auto& st = *st_;
  std::size_t visit = 0;
  auto weigh = [&](SpMat& c, Vec& wall) {
    return [&](int index, const detail::FluxTerms<double>& f) {
      const double s[4] = {f.a[0] / f.lx, -f.a[1] / f.lx, f.a[2] / f.ly, -f.a[3] / f.ly};
      double* val = c.valuePtr();
      for (std::size_t k = 0; k < 4; ++k) {
        const std::size_t slot = 4 * visit + k;
        for (std::size_t e = st.offset[slot]; e < st.offset[slot + 1]; ++e) {
          val[st.position[e]] += s[k] * st.weight[e];
        }
        wall[index] += s[k] * st.constant[slot];
      }
      ++visit;
    };
  };
  detail::convection_terms(m, AU, AV, AU, AV, weigh(cu_, wall_u_), weigh(cv_, wall_v_));
}

struct ImplicitMomentum::Impl {
  Impl(const Operators& o, const std::vector<bool>& pu, const std::vector<bool>& pv, double tol)
      : op(o), prescribed_u(pu), prescribed_v(pv), tolerance(tol) {}
  const Operators& op;
  std::vector<bool> prescribed_u, prescribed_v;
  double tolerance;
  double a = -1.0;           // nu dt / 2 of base_u, base_v
  SpMat base_u, base_v;      // I - a L on free rows, the identity on prescribed ones
  SpMat mu, mv;              // base + dt/2 C, on the union of both patterns (fixed)
  // Positions in mu (mv) of each stored entry of base_u and of C (base_v, C_v), so that a step
  // only writes values (the sparse sum reallocated the matrix: 10 % of a step, measured).
  std::vector<Eigen::Index> base_at_u, base_at_v, c_at_u, c_at_v;
  Eigen::BiCGSTAB<SpMat, Eigen::DiagonalPreconditioner<double>> su, sv;
};

namespace {

SpMat helmholtz_base(const SpMat& lap, double a, const std::vector<bool>& prescribed) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(lap.nonZeros() + lap.rows()));
  for (Eigen::Index c = 0; c < lap.outerSize(); ++c) {
    for (SpMat::InnerIterator it(lap, c); it; ++it) {
      if (!prescribed[static_cast<std::size_t>(it.row())]) t.emplace_back(it.row(), c, -a * it.value());
    }
  }
  for (Eigen::Index r = 0; r < lap.rows(); ++r) t.emplace_back(r, r, 1.0);
  SpMat b(lap.rows(), lap.cols());
  b.setFromTriplets(t.begin(), t.end());
  return b;
}

}  // namespace

ImplicitMomentum::ImplicitMomentum(const Operators& op, const std::vector<bool>& prescribed_u,
                                   const std::vector<bool>& prescribed_v, double tolerance)
    : impl_(std::make_unique<Impl>(op, prescribed_u, prescribed_v, tolerance)) {}

ImplicitMomentum::~ImplicitMomentum() = default;

namespace {

// The position in `m` of each stored entry of `part`, whose pattern is contained in m's.
std::vector<Eigen::Index> positions_in(const SpMat& m, const SpMat& part) {
  std::vector<Eigen::Index> at;
  at.reserve(static_cast<std::size_t>(part.nonZeros()));
  for (Eigen::Index c = 0; c < part.outerSize(); ++c) {
    for (SpMat::InnerIterator it(part, c); it; ++it) {
      at.push_back(position_of(m, static_cast<int>(it.row()), static_cast<int>(c)));
    }
  }
  return at;
}

// m = base + s c by the position maps.
void fill(SpMat& m, const SpMat& base, const std::vector<Eigen::Index>& base_at, const SpMat& c,
          const std::vector<Eigen::Index>& c_at, double s) {
  double* val = m.valuePtr();
  std::fill(val, val + m.nonZeros(), 0.0);
  for (std::size_t k = 0; k < base_at.size(); ++k) val[base_at[k]] += base.valuePtr()[k];
  for (std::size_t k = 0; k < c_at.size(); ++k) val[c_at[k]] += s * c.valuePtr()[k];
}

}  // namespace

void ImplicitMomentum::set(double nu, double dt, const LinearizedConvection& lc) {
  auto& d = *impl_;
  const double a = 0.5 * nu * dt;
  if (a != d.a) {
    d.base_u = helmholtz_base(d.op.lap_u, a, d.prescribed_u);
    d.base_v = helmholtz_base(d.op.lap_v, a, d.prescribed_v);
    d.base_u.makeCompressed();
    d.base_v.makeCompressed();
    // The union pattern (C's pattern does not change; its values may be zero anywhere).
    SpMat cu_pattern = lc.cu(), cv_pattern = lc.cv();
    std::fill(cu_pattern.valuePtr(), cu_pattern.valuePtr() + cu_pattern.nonZeros(), 1.0);
    std::fill(cv_pattern.valuePtr(), cv_pattern.valuePtr() + cv_pattern.nonZeros(), 1.0);
    d.mu = d.base_u + cu_pattern;
    d.mv = d.base_v + cv_pattern;
    d.mu.makeCompressed();
    d.mv.makeCompressed();
    d.base_at_u = positions_in(d.mu, d.base_u);
    d.base_at_v = positions_in(d.mv, d.base_v);
    d.c_at_u = positions_in(d.mu, lc.cu());
    d.c_at_v = positions_in(d.mv, lc.cv());
    d.a = a;
  }
  fill(d.mu, d.base_u, d.base_at_u, lc.cu(), d.c_at_u, 0.5 * dt);
  fill(d.mv, d.base_v, d.base_at_v, lc.cv(), d.c_at_v, 0.5 * dt);
  for (auto* s : {&d.su, &d.sv}) {
    s->setTolerance(d.tolerance);
    s->setMaxIterations(500);
  }
  d.su.compute(d.mu);
  d.sv.compute(d.mv);
}

void ImplicitMomentum::solve(const Vec& ru, const Vec& rv, Vec& us, Vec& vs) {
  auto& d = *impl_;
  auto one = [&](Eigen::BiCGSTAB<SpMat, Eigen::DiagonalPreconditioner<double>>& s, const Vec& r,
                 Vec& x, const char* name) {
    const Vec guess = x.size() == r.size() ? x : Vec(r);
    x = s.solveWithGuess(r, guess);
    if (s.info() != Eigen::Success || !x.allFinite()) {
      std::ostringstream os;
      os << "ns2d semi-implicit convection: BiCGSTAB on the " << name
         << " momentum system did not converge (" << s.iterations() << " iterations, residual "
         << s.error() << " against " << d.tolerance
         << "); the step is probably far beyond the flow's time scale: reduce time.cfl";
      throw NumericalError(os.str());
    }
    return static_cast<int>(s.iterations());
  };
  iterations_ = {one(d.su, ru, us, "x"), one(d.sv, rv, vs, "y")};
}

}  // namespace partita::ns2d
