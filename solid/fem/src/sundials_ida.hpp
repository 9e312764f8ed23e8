#pragma once
// The one place that talks to SUNDIALS (private to partita_fem): IDA on a residual system
//   F(t, y, y') = 0,  y in R^n,
// with a user Jacobian dF/dy + cj dF/dy' in one fixed CSC pattern, solved by KLU. No SUNDIALS
// type appears here; sundials_ida.cpp owns the handles (context, vectors, matrix, linear
// solver, IDA memory) as RAII members.
//
// Errors: an exception thrown by IdaSystem never crosses the C callbacks. The callback catches
// it and returns a recoverable code (> 0) for InvertedElementError (IDA then cuts the step) or
// -1 otherwise; after IDASolve returns with a failure the stored exception is rethrown as is.
// A failure without one is a NumericalError naming the IDA flag, the time reached, IDA's own
// message and the last recoverable failure IDA got past by cutting the step (e.g. an element
// that inverts whatever the step: IDA then creeps towards that time until max_steps).
#include <cstdint>
#include <memory>
#include <vector>

namespace partita::fem::detail {

// Compressed sparse column pattern of the Jacobian: col_ptr has n + 1 entries; row_idx the
// row indices of each column (ascending). The system fills the values in this order.
struct CscPattern {
  std::int64_t n = 0;
  std::vector<std::int64_t> col_ptr, row_idx;
};

class IdaSystem {
 public:
  virtual ~IdaSystem() = default;
  // r = F(t, y, y'); all arrays of length n.
  virtual void residual(double t, const double* y, const double* yp, double* r) = 0;
  // values (length nnz, pattern order) = dF/dy + cj dF/dy' at (t, y, y').
  virtual void jacobian(double t, double cj, const double* y, const double* yp, double* values) = 0;
};

struct IdaSettings {
  double rtol = 1e-6;
  double atol = 1e-10;
  int max_order = 2;          // 1..5
  double initial_step = 0.0;  // 0: IDA's own estimate
  double max_step = 0.0;      // 0: unlimited
  long max_steps = 10000;     // per solve_to call
};

struct IdaStats {
  long steps = 0, residual_evals = 0, jacobian_evals = 0, linear_setups = 0,
       nonlinear_iterations = 0, nonlinear_failures = 0, error_test_failures = 0;
  int last_order = 0;
  double last_step = 0.0;  // s
};

class IdaDriver {
 public:
  // y0, yp0 (length pattern.n) must be consistent: F(t0, y0, yp0) = 0.
  IdaDriver(IdaSystem& system, CscPattern pattern, const IdaSettings& settings, double t0,
            const double* y0, const double* yp0);
  ~IdaDriver();
  IdaDriver(const IdaDriver&) = delete;
  IdaDriver& operator=(const IdaDriver&) = delete;

  // IDA never steps past t_stop (loads or coupling data change there).
  void set_stop_time(double t_stop);
  // Integrates to t_out (IDA_NORMAL; the state is IDA's interpolant there unless t_out is the
  // stop time); writes y and y' (length n) and returns the time reached.
  double solve_to(double t_out, double* y, double* yp);
  IdaStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace partita::fem::detail
