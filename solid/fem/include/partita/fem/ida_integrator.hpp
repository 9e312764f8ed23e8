#pragma once
// Transient dynamics by SUNDIALS IDA (variable-order, variable-step BDF, orders 1..5; Hindmarsh
// et al., ACM TOMS 31 (2005) 363, doi:10.1145/1089014.1089020) on the first-order form
//   y = (u_f, v_f),   F(t, y, y') = [ u_f' - v_f ;  M v_f' + f_int(u, v)_f - f_ext,f ] = 0
// over the free DOFs (Dirichlet by elimination as everywhere in partita_fem: prescribed DOFs
// keep u = model.prescribed(), v = 0 and are not unknowns). The Jacobian
//   dF/dy + cj dF/dy' = [ cj I   -I        ]     K = df_int/du (at fixed v),
//                       [ K      C + cj M  ]     C = df_int/dv (Kelvin-Voigt; 0 without)
// is assembled into one CSC pattern (2n + 2 nnz(K)) built once and factorized by KLU.
// Consistent initial values: u' = v0, v' = a0 from M a0 = f_ext - f_int(u0, v0).
// The step and order are chosen by IDA to keep the local error estimate below
// rtol |y_i| + atol (weighted RMS norm over u and v), so the error follows the tolerance, not a
// time step (docs/solid_fem.md, "SUNDIALS IDA").
//
// Usage: IdaIntegrator ida(model, f_ext, options); ida.start(u0, v0); ida.set_stop_time(T);
//        for (t : output times) ida.advance_to(t);   // ida.u(), ida.v(), ida.a(), stats()
#include <Eigen/Core>
#include <memory>

#include "partita/fem/model.hpp"

namespace partita::fem {

struct IdaOptions {
  double rtol = 1e-6;   // relative tolerance
  double atol = 1e-10;  // absolute tolerance (m for u, m/s for v)
  // BDF order limit, 1..5. 2 by default: BDF2 is the only A-stable BDF; orders 3-5 are
  // unstable on part of the imaginary axis, and the undamped high-frequency modes of a mesh
  // (excited by a sudden load) then force tiny steps (CSM3: 1e-6 s instead of 5e-5 s).
  int max_order = 2;
  double initial_step = 0.0;  // s; 0: IDA's estimate
  double max_step = 0.0;      // s; 0: unlimited
  long max_steps = 10000;     // internal steps per advance_to call
};

struct IdaStatistics {
  long steps = 0, residual_evals = 0, jacobian_evals = 0, linear_setups = 0,
       nonlinear_iterations = 0, nonlinear_failures = 0, error_test_failures = 0;
  int last_order = 0;
  double last_step = 0.0;  // s
};

class IdaIntegrator {
 public:
  // f_ext: constant external force (all DOFs).
  IdaIntegrator(const Model& model, Eigen::VectorXd f_ext, const IdaOptions& options);
  ~IdaIntegrator();
  IdaIntegrator(const IdaIntegrator&) = delete;
  IdaIntegrator& operator=(const IdaIntegrator&) = delete;

  // Initial state (all DOFs) at t = 0; the acceleration solves M a0 = f_ext - f_int(u0, v0).
  void start(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0);
  // IDA does not step past t_stop (without it, it may step beyond an output time and
  // interpolate back).
  void set_stop_time(double t_stop);
  // Integrates to t_out; u, v, a are then IDA's solution (interpolant) at t_out. Throws
  // NumericalError (IDA flag name and time) or the assembly's own error on failure.
  void advance_to(double t_out);

  double time() const { return t_; }
  const Eigen::VectorXd& u() const { return u_; }
  const Eigen::VectorXd& v() const { return v_; }
  const Eigen::VectorXd& a() const { return a_; }
  IdaStatistics stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double t_ = 0.0;
  Eigen::VectorXd u_, v_, a_;  // all DOFs
};

}  // namespace partita::fem
