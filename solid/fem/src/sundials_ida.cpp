// SUNDIALS 6.x adapter: IDA + SUNSparseMatrix (CSC) + SUNLinSol_KLU, see sundials_ida.hpp.
#include "sundials_ida.hpp"

#include <ida/ida.h>
#include <ida/ida_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>
#include <type_traits>

#include "partita/common/error.hpp"
#include "partita/fem/kernel.hpp"

namespace partita::fem::detail {

namespace {

static_assert(sizeof(sunindextype) == sizeof(std::int64_t),
              "SUNDIALS built with 32-bit indices: adapt CscPattern");

// IDA's name for a return flag (IDAGetReturnFlagName allocates it with malloc).
std::string flag_name(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string s = name ? name : "flag " + std::to_string(flag);
  std::free(name);
  return s;
}

struct ContextDeleter {
  void operator()(SUNContext c) const { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix a) const { SUNMatDestroy(a); }
};
struct SolverDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct IdaDeleter {
  void operator()(void* mem) const { IDAFree(&mem); }
};
using Context = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using Vector = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using Matrix = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using Solver = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, SolverDeleter>;
using Memory = std::unique_ptr<void, IdaDeleter>;

}  // namespace

struct IdaDriver::Impl {
  IdaSystem& system;
  CscPattern pattern;
  // Declaration order = construction order; destroyed in reverse (IDA memory first).
  Context ctx;
  Vector y, yp;
  Matrix jac;
  Solver klu;
  Memory ida;
  std::exception_ptr callback_error;  // from the last callback, if it failed
  std::string recovered_message;      // last recoverable callback failure in this solve
  std::string ida_message;            // IDA's last error message

  Impl(IdaSystem& s, CscPattern p) : system(s), pattern(std::move(p)) {}

  void check(int flag, const char* call) const {
    if (flag >= 0) return;
    std::ostringstream msg;
    msg << "IDA: " << call << " failed with " << flag_name(flag);
    if (!ida_message.empty()) msg << " (" << ida_message << ")";
    throw NumericalError(msg.str());
  }

  // Runs a callback body; an exception is stored and becomes a return code.
  template <class F>
  int guarded(F&& body) noexcept {
    try {
      body();
      callback_error = nullptr;  // the last call decides what a failure reports
      return 0;
    } catch (const InvertedElementError& e) {
      callback_error = std::current_exception();
      recovered_message = e.what();
      return 1;  // recoverable: IDA retries with a smaller step
    } catch (...) {
      callback_error = std::current_exception();
      return -1;
    }
  }

  static int residual(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->guarded([&] {
      self->system.residual(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                            N_VGetArrayPointer(r));
    });
  }

  static int jacobian(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J,
                      void* data, N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    return self->guarded([&] {
      const CscPattern& p = self->pattern;
      const auto nnz = static_cast<sunindextype>(p.row_idx.size());
      if (SUNSparseMatrix_SparseType(J) != CSC_MAT || SUNSparseMatrix_NNZ(J) < nnz ||
          SUNSparseMatrix_Columns(J) != p.n)
        throw Error("internal: IDA Jacobian matrix does not match the CSC pattern");
      // IDA zeroes the matrix (pointers included) before each call: write the pattern anew.
      std::copy(p.col_ptr.begin(), p.col_ptr.end(), SUNSparseMatrix_IndexPointers(J));
      std::copy(p.row_idx.begin(), p.row_idx.end(), SUNSparseMatrix_IndexValues(J));
      self->system.jacobian(t, cj, N_VGetArrayPointer(y), N_VGetArrayPointer(yp),
                            SUNSparseMatrix_Data(J));
    });
  }

  static void error_handler(int code, const char*, const char* function, char* msg, void* data) {
    if (code == IDA_WARNING) return;
    auto* self = static_cast<Impl*>(data);
    std::string text = msg ? msg : "";
    while (!text.empty() && (text.back() == '.' || text.back() == ' ')) text.pop_back();
    self->ida_message = std::string(function ? function : "IDA") + ": " + text;
  }
};

IdaDriver::IdaDriver(IdaSystem& system, CscPattern pattern, const IdaSettings& s, double t0,
                     const double* y0, const double* yp0)
    : impl_(std::make_unique<Impl>(system, std::move(pattern))) {
  Impl& m = *impl_;
  const sunindextype n = m.pattern.n;
  if (n <= 0 || m.pattern.col_ptr.size() != static_cast<std::size_t>(n) + 1 ||
      m.pattern.col_ptr.back() != static_cast<sunindextype>(m.pattern.row_idx.size()))
    throw Error("internal: IdaDriver got an inconsistent CSC pattern");
  if (!(s.rtol > 0.0) || !(s.atol > 0.0)) throw Error("IDA: rtol and atol must be > 0");
  if (s.max_order < 1 || s.max_order > 5) throw Error("IDA: max_order must be in 1..5");

  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || !ctx)
    throw NumericalError("IDA: SUNContext_Create failed");
  m.ctx.reset(ctx);
  m.y.reset(N_VNew_Serial(n, ctx));
  m.yp.reset(N_VNew_Serial(n, ctx));
  if (!m.y || !m.yp) throw NumericalError("IDA: N_VNew_Serial failed (out of memory?)");
  std::copy(y0, y0 + n, N_VGetArrayPointer(m.y.get()));
  std::copy(yp0, yp0 + n, N_VGetArrayPointer(m.yp.get()));
  m.jac.reset(
      SUNSparseMatrix(n, n, static_cast<sunindextype>(m.pattern.row_idx.size()), CSC_MAT, ctx));
  if (!m.jac) throw NumericalError("IDA: SUNSparseMatrix failed (out of memory?)");
  m.klu.reset(SUNLinSol_KLU(m.y.get(), m.jac.get(), ctx));
  if (!m.klu) throw NumericalError("IDA: SUNLinSol_KLU failed");
  m.ida.reset(IDACreate(ctx));
  if (!m.ida) throw NumericalError("IDA: IDACreate failed");
  void* ida = m.ida.get();
  m.check(IDASetErrHandlerFn(ida, &Impl::error_handler, &m), "IDASetErrHandlerFn");
  m.check(IDAInit(ida, &Impl::residual, t0, m.y.get(), m.yp.get()), "IDAInit");
  m.check(IDASetUserData(ida, &m), "IDASetUserData");
  m.check(IDASStolerances(ida, s.rtol, s.atol), "IDASStolerances");
  m.check(IDASetLinearSolver(ida, m.klu.get(), m.jac.get()), "IDASetLinearSolver");
  m.check(IDASetJacFn(ida, &Impl::jacobian), "IDASetJacFn");
  m.check(IDASetMaxOrd(ida, s.max_order), "IDASetMaxOrd");
  m.check(IDASetMaxNumSteps(ida, s.max_steps), "IDASetMaxNumSteps");
  if (s.initial_step > 0.0) m.check(IDASetInitStep(ida, s.initial_step), "IDASetInitStep");
  if (s.max_step > 0.0) m.check(IDASetMaxStep(ida, s.max_step), "IDASetMaxStep");
}

IdaDriver::~IdaDriver() = default;

void IdaDriver::set_stop_time(double t_stop) {
  impl_->check(IDASetStopTime(impl_->ida.get(), t_stop), "IDASetStopTime");
}

double IdaDriver::solve_to(double t_out, double* y, double* yp) {
  Impl& m = *impl_;
  m.callback_error = nullptr;
  m.recovered_message.clear();
  m.ida_message.clear();
  realtype t = 0.0;
  const int flag = IDASolve(m.ida.get(), t_out, &t, m.y.get(), m.yp.get(), IDA_NORMAL);
  if (flag < 0) {
    if (m.callback_error) std::rethrow_exception(m.callback_error);
    realtype t_reached = t;
    IDAGetCurrentTime(m.ida.get(), &t_reached);
    std::ostringstream msg;
    msg << "IDA: IDASolve failed with " << flag_name(flag) << " at t = " << t_reached
        << " s (integrating to " << t_out << " s)";
    if (!m.ida_message.empty()) msg << ": " << m.ida_message;
    if (!m.recovered_message.empty())
      msg << ". IDA had cut steps after recoverable failures, the last: " << m.recovered_message;
    msg << ". Likely causes: tolerances too tight for the nonlinearity or round-off (raise "
           "rtol/atol), or an unstable structure";
    throw NumericalError(msg.str());
  }
  m.callback_error = nullptr;
  const auto n = static_cast<std::size_t>(m.pattern.n);
  std::copy(N_VGetArrayPointer(m.y.get()), N_VGetArrayPointer(m.y.get()) + n, y);
  std::copy(N_VGetArrayPointer(m.yp.get()), N_VGetArrayPointer(m.yp.get()) + n, yp);
  return t;
}

IdaStats IdaDriver::stats() const {
  void* ida = impl_->ida.get();
  IdaStats st;
  IDAGetNumSteps(ida, &st.steps);
  IDAGetNumResEvals(ida, &st.residual_evals);
  IDAGetNumJacEvals(ida, &st.jacobian_evals);
  IDAGetNumLinSolvSetups(ida, &st.linear_setups);
  IDAGetNumNonlinSolvIters(ida, &st.nonlinear_iterations);
  IDAGetNumNonlinSolvConvFails(ida, &st.nonlinear_failures);
  IDAGetNumErrTestFails(ida, &st.error_test_failures);
  IDAGetLastOrder(ida, &st.last_order);
  IDAGetLastStep(ida, &st.last_step);
  return st;
}

}  // namespace partita::fem::detail
