// SUNDIALS IDA on the first-order form (IdaIntegrator) against the exact solution that the
// generalized-alpha order test uses (test_dynamics.cpp): the one-mode bar
//   m q'' + c q' + k q = f,  q(0) = q'(0) = 0,
// error at t = 1.3 periods relative to the response range 2 f/k.
//
// IDA is adaptive: it has no time step to halve, its error follows the tolerance. With
// atol = 1e-4 m * rtol (the response range is 4e-4 m, so the relative part dominates) the
// global error should be about proportional to rtol. It is only roughly: IDA keeps the local
// error of each step at about tol, so over N steps the global error is at most ~N tol, and with
// N ~ tol^(-1/(q+1)) at order q that is tol^(q/(q+1)): 0.83 at q = 5, 0.67 at q = 2. On top,
// IDA changes the step in quanta (it only doubles it, or cuts it by 0.5..0.9), so neighbouring
// tolerances can run at almost the same step (241 and 249 steps at 1e-7 and 1e-8, order 5)
// with the same error, which moves the end points of the fit by up to a factor ~3 (+-0.1 on
// the slope over five decades). Bands on the error slope: [0.65, 1.1] (max_order 5, rtol
// 1e-4..1e-9) and [0.55, 1.1] (max_order 2, rtol 1e-4..1e-8); see kOrder5 / kOrder2.
// The bound at rtol = 1e-8 (`ErrorIsBelowTheAccumulatedLocalErrorBound`) is that accumulated
// local error: IDA accepts a step when the weighted RMS norm of its local error estimate, with
// weights 1/(rtol |y_i| + atol) over the 4 unknowns (u_2, u_4, v_2, v_4), is <= 1, so each
// component's local error is <= 2 (rtol |y_i| + atol), and its Newton stops at a weighted
// correction of 0.33 (factor 1.33). For the undamped mode the error propagator is a rotation
// in the energy norm |(e_q, e_v / omega)|, so after N steps
//   |e| <= N * 1.33 * 2 * sqrt((rtol q_max + atol)^2 + ((rtol v_max + atol)/omega)^2),
// q_max = 2 f/k, v_max = omega f/k.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "fem_test_util.hpp"
#include "partita/common/error.hpp"
#include "partita/fem/dynamic_solver.hpp"
#include "partita/fem/ida_integrator.hpp"
#include "sundials_ida.hpp"  // solid/fem/src, private to partita_fem

namespace partita::fem {
namespace {

constexpr double kMu = 5e5;  // Pa; lambda = 0 (nu = 0), density 1000 kg/m^3

struct Bar {
  std::unique_ptr<Model> model;
  Eigen::VectorXd f;  // N/m, all DOFs
  double k = 0, m = 0, fq = 20.0, omega = 0, period = 0, zeta = 0;
};

// eta: Kelvin-Voigt viscosity (Pa s); with lambda = 0 the damping is c = (eta/mu) k.
Bar make_bar(double eta, bool nonlinear = false, double force = 10.0) {
  Bar b;
  b.model = std::make_unique<Model>(test::bar_mesh());
  b.model->add_region(
      "body", nonlinear ? make_saint_venant_kirchhoff(0.0, kMu) : make_linear_elastic(0.0, kMu),
      1000.0, eta);
  b.model->constrain("clamp", {true, false, false}, {0, 0, 0});
  b.model->constrain("all", {false, true, false}, {0, 0, 0});
  b.model->finalize();
  b.f = Eigen::VectorXd::Zero(8);
  b.f(2) = b.f(4) = force;
  b.fq = 2 * force;
  Eigen::VectorXd fint;
  SparseMatrix K;
  b.model->assemble(Eigen::VectorXd::Zero(8), fint, &K);
  const SparseMatrix M = b.model->mass();
  const Eigen::Vector2d one(1.0, 1.0);
  b.k = one.dot(K * one);
  b.m = one.dot(M * one);
  b.omega = std::sqrt(b.k / b.m);
  b.period = 2 * M_PI / b.omega;
  b.zeta = (eta / kMu) * b.k / (2 * b.m * b.omega);
  return b;
}

// q(t) and q'(t) of the damped step response (zeta = 0: (f/k)(1 - cos wt), (f/k) w sin wt).
double exact(const Bar& b, double t) {
  const double wd = b.omega * std::sqrt(1 - b.zeta * b.zeta);
  return (b.fq / b.k) * (1 - std::exp(-b.zeta * b.omega * t) *
                                 (std::cos(wd * t) + b.zeta * b.omega / wd * std::sin(wd * t)));
}
double exact_velocity(const Bar& b, double t) {
  const double wd = b.omega * std::sqrt(1 - b.zeta * b.zeta);
  return (b.fq / b.k) * b.omega * b.omega / wd * std::exp(-b.zeta * b.omega * t) * std::sin(wd * t);
}

struct IdaRun {
  // Energy-norm error |(e_q, e_v / omega)| / (2 f/k) at t = 1.3 periods: the global error
  // vector turns with the oscillation, so its q component alone (displacement_error) depends
  // on where it happens to point at the end (it scatters by 10x between tolerances).
  double error = 0.0;
  double displacement_error = 0.0;  // |e_q| / (2 f/k), the generalized-alpha test's measure
  IdaStatistics stats;
};

IdaRun run_ida(const Bar& b, double rtol, int max_order) {
  IdaOptions opt;
  opt.rtol = rtol;
  opt.atol = 1e-4 * rtol;
  opt.max_order = max_order;
  IdaIntegrator ida(*b.model, b.f, opt);
  ida.start(Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8));
  const double t_end = 1.3 * b.period;
  ida.set_stop_time(t_end);
  ida.advance_to(t_end);
  EXPECT_DOUBLE_EQ(ida.time(), t_end);
  // The antisymmetric mode (u_2 - u_4) is excited by round-off only; IDA's Newton leaves it
  // within a fraction of the tolerance.
  const double q_max = 2 * b.fq / b.k;
  EXPECT_NEAR(ida.u()(2), ida.u()(4), rtol * q_max);
  EXPECT_EQ(ida.u()(0), 0.0);  // prescribed DOFs stay out of the system
  EXPECT_EQ(ida.v()(1), 0.0);
  const double eq = ida.u()(2) - exact(b, t_end);
  const double ev = ida.v()(2) - exact_velocity(b, t_end);
  return {std::hypot(eq, ev / b.omega) / q_max, std::abs(eq) / q_max, ida.stats()};
}

// Least-squares slope of log y against log x.
double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

struct StudyBands {
  double slope_min, slope_max, step_slope_min, step_slope_max;
};

void tolerance_study(double eta, int max_order, const StudyBands& band, const char* label) {
  const Bar b = make_bar(eta);
  // Order 2 needs ~5000 steps at 1e-8 (steps ~ rtol^(-1/3)): it stops there.
  std::vector<double> rtols = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8};
  if (max_order > 2) rtols.push_back(1e-9);
  std::vector<double> errors, steps;
  for (double rtol : rtols) {
    const IdaRun r = run_ida(b, rtol, max_order);
    errors.push_back(r.error);
    steps.push_back(static_cast<double>(r.stats.steps));
    std::cout << label << " rtol " << rtol << ": error " << r.error << " (u only "
              << r.displacement_error << "), steps " << r.stats.steps << " (" << r.stats.steps / 1.3
              << " per period), last order " << r.stats.last_order << ", residual evals "
              << r.stats.residual_evals << ", Jacobians " << r.stats.jacobian_evals
              << ", Newton iterations " << r.stats.nonlinear_iterations << ", error-test failures "
              << r.stats.error_test_failures << "\n";
    EXPECT_EQ(r.stats.nonlinear_failures, 0) << "rtol " << rtol;
  }
  const double slope = loglog_slope(rtols, errors), step_slope = loglog_slope(rtols, steps);
  // Two decades tighter is always more accurate; one decade need not be (step quantization).
  for (std::size_t i = 0; i + 2 < rtols.size(); ++i)
    EXPECT_LT(errors[i + 2], errors[i]) << label << ": error must fall as rtol is tightened";
  std::cout << label << ": slope of log(error) vs log(rtol) " << slope
            << ", of log(steps) vs log(rtol) " << step_slope
            << " (= -1/(q+1) for q + 1 = " << -1.0 / step_slope << ")\n";
  EXPECT_GT(slope, band.slope_min) << label;
  EXPECT_LT(slope, band.slope_max) << label;
  EXPECT_GT(step_slope, band.step_slope_min) << label;
  EXPECT_LT(step_slope, band.step_slope_max) << label;
}

// Order 5: error slope q/(q+1) = 0.83 to 1, steps ~ rtol^(-1/6), quantized by IDA's step-size
// changes (measured slopes 0.78 / -0.136 undamped, 0.85 / -0.147 damped).
constexpr StudyBands kOrder5{0.65, 1.1, -0.22, -0.11};
// Order 2: error slope q/(q+1) = 0.67 to 1, steps ~ rtol^(-1/3).
// (measured 0.67 / -0.330 undamped, 0.68 / -0.331 damped).
constexpr StudyBands kOrder2{0.55, 1.1, -0.42, -0.25};

TEST(Ida, ErrorProportionalToToleranceOnExactSolution) {
  tolerance_study(0.0, 5, kOrder5, "undamped, max_order 5");
  tolerance_study(0.0, 2, kOrder2, "undamped, max_order 2");
}

TEST(Ida, ErrorProportionalToToleranceWithKelvinVoigtDamping) {
  // zeta = 0.11 as in GeneralizedAlpha.SecondOrderWithKelvinVoigtDamping: exercises C = df/dv.
  tolerance_study(2000.0, 5, kOrder5, "damped, max_order 5");
  tolerance_study(2000.0, 2, kOrder2, "damped, max_order 2");
}

TEST(Ida, ErrorIsBelowTheAccumulatedLocalErrorBound) {
  const Bar b = make_bar(0.0);
  const double rtol = 1e-8, atol = 1e-4 * rtol;
  const IdaRun r = run_ida(b, rtol, 5);
  const double q_max = 2 * b.fq / b.k, v_max = b.omega * b.fq / b.k;
  // 1.33: IDA's Newton stops at a weighted correction norm of 0.33 (its epsNewt), on top of
  // the error test's 1.
  const double local = 1.33 * 2 * std::hypot(rtol * q_max + atol, (rtol * v_max + atol) / b.omega);
  const double bound = static_cast<double>(r.stats.steps) * local / q_max;
  std::cout << "rtol 1e-8: error " << r.error << " (u only " << r.displacement_error
            << "), bound N * local " << bound << " (N = " << r.stats.steps << ")\n";
  EXPECT_LT(r.error, bound);       // measured 2.2e-7 against 8.9e-6 (N = 249)
  EXPECT_LT(r.stats.steps, 1000);  // measured 249: the bound stays below 3.6e-5
}

TEST(Ida, LinearProblemNeedsAboutOneNewtonIterationPerStep) {
  // With the exact Jacobian [cj I, -I; K, C + cj M] a linear problem converges in one Newton
  // iteration whenever cj is current; IDA reuses the Jacobian while cj changes by < 25 %, so
  // somewhat more than one on average. A wrong block (e.g. C left out) shows as many more.
  for (double eta : {0.0, 2000.0}) {
    const IdaRun r = run_ida(make_bar(eta), 1e-7, 5);
    const double per_step =
        static_cast<double>(r.stats.nonlinear_iterations) / static_cast<double>(r.stats.steps);
    std::cout << "eta " << eta << ": " << per_step << " Newton iterations per step\n";
    EXPECT_LT(per_step, 2.0) << "eta " << eta;
    EXPECT_EQ(r.stats.nonlinear_failures, 0);
  }
}

TEST(Ida, AgreesWithGeneralizedAlphaOnANonlinearBar) {
  // Saint Venant-Kirchhoff, end load 1e4 N/m per node: stretch up to 28 %, so the tangent
  // changes along the path. Reference: generalized-alpha (second order) at T/800 and T/1600,
  // Richardson-extrapolated.
  const Bar b = make_bar(0.0, true, 1e4);
  const double t_end = 1.3 * b.period;
  auto ga_at = [&](int steps) {
    DynamicOptions opt;
    opt.time_step = t_end / steps;
    opt.tolerance = 1e-12;
    GeneralizedAlpha ga(*b.model, b.f, opt);
    ga.start(Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8));
    for (int n = 0; n < steps; ++n) ga.step();
    return ga.u()(2);
  };
  const double g1 = ga_at(1040), g2 = ga_at(2080);
  const double reference = (4 * g2 - g1) / 3;
  IdaOptions opt;
  opt.rtol = 1e-8;
  opt.atol = 1e-12;
  opt.max_order = 5;
  IdaIntegrator ida(*b.model, b.f, opt);
  ida.start(Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8));
  ida.set_stop_time(t_end);
  ida.advance_to(t_end);
  const double scale = std::abs(reference);
  std::cout << "nonlinear bar: u(T) GA " << g1 << " / " << g2 << ", extrapolated " << reference
            << ", IDA " << ida.u()(2) << " (" << ida.stats().steps << " steps); GA difference "
            << std::abs(g2 - g1) / scale << ", IDA - reference "
            << std::abs(ida.u()(2) - reference) / scale << "\n";
  EXPECT_LT(std::abs(ida.u()(2) - reference), 1e-5 * scale);
}

TEST(Ida, FailureNamesTheIdaFlagAndTime) {
  const Bar b = make_bar(0.0);
  IdaOptions opt;
  opt.rtol = 1e-10;
  opt.atol = 1e-14;
  opt.max_steps = 20;
  IdaIntegrator ida(*b.model, b.f, opt);
  ida.start(Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8));
  try {
    ida.advance_to(b.period);
    FAIL() << "expected IDA_TOO_MUCH_WORK";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("IDA_TOO_MUCH_WORK"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at t = "), std::string::npos) << msg;
  }
}

TEST(Ida, InvertedElementIsReportedWhenIdaCannotStepPastIt) {
  // A compressive end load far beyond the SVK limit load (E/(3 sqrt 3) per unit area in 1D)
  // crushes the bar through det F = 0. The residual throws InvertedElementError inside IDA's C
  // callback; the callback returns "recoverable", IDA cuts the step and creeps towards the
  // inversion time until max_steps. The error names the flag and the inverted element.
  const Bar b = make_bar(0.0, true, -1e5);
  IdaOptions opt;
  opt.rtol = 1e-6;
  opt.atol = 1e-10;
  opt.max_steps = 2000;
  IdaIntegrator ida(*b.model, b.f, opt);
  ida.start(Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8));
  try {
    ida.advance_to(10 * b.period);
    FAIL() << "expected an error";
  } catch (const NumericalError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("IDA_TOO_MUCH_WORK"), std::string::npos) << msg;
    EXPECT_NE(msg.find("element 1 inverted"), std::string::npos) << msg;
    std::cout << msg << "\n";
  }
}

// The adapter itself (private header, solid/fem/src/sundials_ida.hpp) on y1' = y2, y2' = -y1.
class Oscillator : public detail::IdaSystem {
 public:
  double throw_after = 1e300;  // s
  void residual(double t, const double* y, const double* yp, double* r) override {
    if (t > throw_after) throw std::runtime_error("residual failed on purpose");
    r[0] = yp[0] - y[1];
    r[1] = yp[1] + y[0];
  }
  void jacobian(double, double cj, const double*, const double*, double* v) override {
    v[0] = cj;    // (0, 0)
    v[1] = 1.0;   // (1, 0)
    v[2] = -1.0;  // (0, 1)
    v[3] = cj;    // (1, 1)
  }
};

detail::CscPattern full_2x2() { return {2, {0, 2, 4}, {0, 1, 0, 1}}; }

TEST(IdaAdapter, IntegratesAnOscillator) {
  Oscillator sys;
  const double y0[2] = {1.0, 0.0}, yp0[2] = {0.0, -1.0};
  detail::IdaSettings s;
  s.rtol = 1e-10;
  s.atol = 1e-12;
  s.max_order = 5;
  detail::IdaDriver ida(sys, full_2x2(), s, 0.0, y0, yp0);
  ida.set_stop_time(M_PI);
  double y[2], yp[2];
  EXPECT_DOUBLE_EQ(ida.solve_to(M_PI, y, yp), M_PI);
  EXPECT_NEAR(y[0], -1.0, 1e-7);
  EXPECT_NEAR(y[1], 0.0, 1e-7);
  EXPECT_GT(ida.stats().jacobian_evals, 0);
}

TEST(IdaAdapter, CallbackExceptionIsRethrownAfterIdaSolve) {
  Oscillator sys;
  sys.throw_after = 0.5;
  const double y0[2] = {1.0, 0.0}, yp0[2] = {0.0, -1.0};
  detail::IdaDriver ida(sys, full_2x2(), {}, 0.0, y0, yp0);
  double y[2], yp[2];
  try {
    ida.solve_to(1.0, y, yp);
    FAIL() << "expected the callback's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "residual failed on purpose");
  }
}

TEST(IdaAdapter, BadSettingsAreRefused) {
  Oscillator sys;
  const double y0[2] = {1.0, 0.0}, yp0[2] = {0.0, -1.0};
  detail::IdaSettings s;
  s.max_order = 6;
  EXPECT_THROW(detail::IdaDriver(sys, full_2x2(), s, 0.0, y0, yp0), Error);
}

}  // namespace
}  // namespace partita::fem
