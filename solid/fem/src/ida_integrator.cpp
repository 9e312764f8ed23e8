#include "partita/fem/ida_integrator.hpp"

#include <optional>

#include "partita/common/error.hpp"
#include "partita/fem/linear_solver.hpp"
#include "sundials_ida.hpp"

namespace partita::fem {

// The first-order system over the free DOFs, y = (u_f, v_f) (see ida_integrator.hpp).
struct IdaIntegrator::Impl final : detail::IdaSystem {
  const Model& model;
  Eigen::VectorXd f_ext;  // free DOFs
  IdaOptions opt;
  Eigen::Index n;                  // free DOFs
  SparseMatrix M;                  // free DOFs, the pattern of K and C too
  Eigen::VectorXd u_base, v_base;  // all DOFs: prescribed / non-element values, 0 on free
  Eigen::VectorXd u_full, v_full, f_int;
  SparseMatrix K, K1;
  std::optional<detail::IdaDriver> driver;
  Eigen::VectorXd y, yp;  // 2n

  Impl(const Model& m, Eigen::VectorXd f, const IdaOptions& o)
      : model(m),
        f_ext(std::move(f)),
        opt(o),
        n(static_cast<Eigen::Index>(m.num_free())),
        M(m.mass()) {
    M.makeCompressed();
  }

  // J = [cj I, -I; K, C + cj M] in CSC: column j (u_j): row j, then rows n + rows of K(:, j);
  // column n + j (v_j): row j, then rows n + rows of M(:, j). Rows ascend (Eigen's are sorted).
  detail::CscPattern jacobian_pattern() const {
    detail::CscPattern p;
    p.n = 2 * n;
    p.col_ptr.reserve(static_cast<std::size_t>(2 * n + 1));
    p.col_ptr.push_back(0);
    const int* outer = M.outerIndexPtr();
    const int* inner = M.innerIndexPtr();
    for (int block = 0; block < 2; ++block) {
      for (Eigen::Index j = 0; j < n; ++j) {
        p.row_idx.push_back(j);
        for (int k = outer[j]; k < outer[j + 1]; ++k) p.row_idx.push_back(n + inner[k]);
        p.col_ptr.push_back(static_cast<std::int64_t>(p.row_idx.size()));
      }
    }
    return p;
  }

  void set_state(const double* yy) {
    const Eigen::Map<const Eigen::VectorXd> ys(yy, 2 * n);
    u_full = u_base;
    model.add_free(ys.head(n), 1.0, u_full);
    v_full = v_base;
    model.add_free(ys.tail(n), 1.0, v_full);
  }

  void residual(double, const double* yy, const double* ypp, double* rr) override {
    set_state(yy);
    model.assemble(u_full, f_int, nullptr, 1.0, model.viscous() ? &v_full : nullptr);
    const Eigen::Map<const Eigen::VectorXd> ys(yy, 2 * n), yps(ypp, 2 * n);
    Eigen::Map<Eigen::VectorXd> r(rr, 2 * n);
    r.head(n) = yps.head(n) - ys.tail(n);
    r.tail(n) = M * yps.tail(n) + model.restrict_free(f_int) - f_ext;
  }

  void jacobian(double, double cj, const double* yy, const double*, double* values) override {
    set_state(yy);
    // K = df_int/du at fixed v (dv_du = 0); with viscosity, K + C from dv_du = 1.
    model.assemble(u_full, f_int, &K, 1.0, model.viscous() ? &v_full : nullptr, 0.0);
    if (model.viscous()) model.assemble(u_full, f_int, &K1, 1.0, &v_full, 1.0);
    if (K.nonZeros() != M.nonZeros() || (model.viscous() && K1.nonZeros() != M.nonZeros()))
      throw Error("internal: tangent and mass patterns differ");
    const int* outer = M.outerIndexPtr();
    const double* k = K.valuePtr();
    const double* k1 = model.viscous() ? K1.valuePtr() : nullptr;
    const double* m = M.valuePtr();
    std::size_t pos = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      values[pos++] = cj;
      for (int e = outer[j]; e < outer[j + 1]; ++e) values[pos++] = k[e];
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      values[pos++] = -1.0;
      for (int e = outer[j]; e < outer[j + 1]; ++e)
        values[pos++] = (k1 ? k1[e] - k[e] : 0.0) + cj * m[e];
    }
  }
};

IdaIntegrator::IdaIntegrator(const Model& model, Eigen::VectorXd f_ext, const IdaOptions& options)
    : impl_(std::make_unique<Impl>(model, model.restrict_free(f_ext), options)) {
  if (!(options.rtol > 0.0) || !(options.atol > 0.0)) throw Error("ida: rtol and atol must be > 0");
  if (options.max_order < 1 || options.max_order > 5) throw Error("ida: max_order must be in 1..5");
  if (model.num_free() == 0) throw Error("ida: the model has no free DOFs");
}

IdaIntegrator::~IdaIntegrator() = default;

void IdaIntegrator::start(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0) {
  Impl& m = *impl_;
  const Model& model = m.model;
  const Eigen::Index n = m.n;
  m.u_base = u0;
  m.v_base = v0;
  const auto& fixed = model.is_prescribed();
  const auto& free = model.free_index();
  for (Eigen::Index i = 0; i < u0.size(); ++i) {
    const auto s = static_cast<std::size_t>(i);
    if (fixed[s]) {
      m.u_base(i) = model.prescribed()(i);
      m.v_base(i) = 0.0;
    } else if (free[s] >= 0) {
      m.u_base(i) = m.v_base(i) = 0.0;
    }
  }
  m.y.resize(2 * n);
  m.yp.resize(2 * n);
  m.y.head(n) = model.restrict_free(u0);
  m.y.tail(n) = model.restrict_free(v0);
  // Consistent start: u' = v0 and M a0 = f_ext - f_int(u0, v0).
  m.set_state(m.y.data());
  model.assemble(m.u_full, m.f_int, nullptr, 1.0, model.viscous() ? &m.v_full : nullptr);
  SparseDirectSolver mass_solver(LinearSolverKind::automatic);
  mass_solver.factorize(m.M);
  m.yp.head(n) = m.y.tail(n);
  m.yp.tail(n) = mass_solver.solve(m.f_ext - model.restrict_free(m.f_int));
  detail::IdaSettings s;
  s.rtol = m.opt.rtol;
  s.atol = m.opt.atol;
  s.max_order = m.opt.max_order;
  s.initial_step = m.opt.initial_step;
  s.max_step = m.opt.max_step;
  s.max_steps = m.opt.max_steps;
  m.driver.reset();
  m.driver.emplace(m, m.jacobian_pattern(), s, 0.0, m.y.data(), m.yp.data());
  t_ = 0.0;
  u_ = m.u_full;
  v_ = m.v_full;
  a_ = Eigen::VectorXd::Zero(u0.size());
  model.add_free(m.yp.tail(n), 1.0, a_);
}

void IdaIntegrator::set_stop_time(double t_stop) {
  if (!impl_->driver) throw Error("internal: IdaIntegrator::set_stop_time before start");
  impl_->driver->set_stop_time(t_stop);
}

void IdaIntegrator::advance_to(double t_out) {
  Impl& m = *impl_;
  if (!m.driver) throw Error("internal: IdaIntegrator::advance_to before start");
  t_ = m.driver->solve_to(t_out, m.y.data(), m.yp.data());
  m.set_state(m.y.data());
  u_ = m.u_full;
  v_ = m.v_full;
  a_.setZero(u_.size());
  m.model.add_free(m.yp.tail(m.n), 1.0, a_);
}

IdaStatistics IdaIntegrator::stats() const {
  IdaStatistics out;
  if (!impl_->driver) return out;
  const detail::IdaStats s = impl_->driver->stats();
  out.steps = s.steps;
  out.residual_evals = s.residual_evals;
  out.jacobian_evals = s.jacobian_evals;
  out.linear_setups = s.linear_setups;
  out.nonlinear_iterations = s.nonlinear_iterations;
  out.nonlinear_failures = s.nonlinear_failures;
  out.error_test_failures = s.error_test_failures;
  out.last_order = s.last_order;
  out.last_step = s.last_step;
  return out;
}

}  // namespace partita::fem
