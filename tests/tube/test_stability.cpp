// Stability of plain block Gauss-Seidel on the 1D tube against the closed form of
// docs/tube_stability.md: the discrete iteration matrix, a bisection for the stability
// boundary, measured contraction ratios, and the wall-inertia trend.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseLU>
#include <cmath>
#include <complex>
#include <iostream>

#include "monolithic.hpp"
#include "partita/common/error.hpp"
#include "partitioned.hpp"
#include "stability.hpp"

using namespace partita::tube;
using Eigen::VectorXd;

namespace {

constexpr double kDt = 0.01;  // s, the reference window

FluidOptions fluid_options(Outlet outlet, double wave_speed) {
  FluidOptions o;  // reference set: L = 10, N = 100, v_in = 10 + 3 sin(10 pi t)
  o.outlet = outlet;
  o.outlet_wave_speed = outlet == Outlet::non_reflecting ? wave_speed : 0.0;
  o.newton_tolerance = 1e-13;  // keeps Newton's error far below the GS residuals we measure
  return o;
}

TubeLawOptions law_with(double young_modulus) {
  TubeLawOptions o;
  o.young_modulus = young_modulus;
  return o;
}

// The Gauss-Seidel iteration matrix G = dS/dp * dF/dA, linearized at (area, x) with the fluid's
// committed state as old values: dF/dA = -P (d_x R)^{-1} d_A R (P picks the pressure rows),
// dS/dp = diag(slope).
Eigen::MatrixXd iteration_matrix(const TubeFluid& f, const VectorXd& area, const VectorXd& x,
                                 double dt, const VectorXd& slope) {
  VectorXd r;
  SparseMatrix jx, ja;
  f.assemble(area, x, dt, r, &jx, &ja);
  Eigen::SparseLU<SparseMatrix, Eigen::COLAMDOrdering<int>> lu(jx);
  const Eigen::MatrixXd dx_da = -lu.solve(Eigen::MatrixXd(ja));
  const int n = f.cells();
  return slope.asDiagonal() * dx_da.bottomRows(n);
}

std::complex<double> dominant_eigenvalue(const Eigen::MatrixXd& g) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(g, false);
  std::complex<double> best = 0;
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    if (std::abs(es.eigenvalues()[i]) > std::abs(best)) best = es.eigenvalues()[i];
  }
  return best;
}

// The dominant eigenvalue at the reference state (A0, v0, p = 0) for wall stiffness E.
std::complex<double> discrete_lambda(Outlet outlet, double young_modulus, double dt) {
  const TubeLawOptions law_opt = law_with(young_modulus);
  const TubeFluid f(fluid_options(outlet, std::sqrt(law_opt.wave_speed_squared())));
  const TubeLaw law(law_opt, f.cells());
  const VectorXd slope = VectorXd::Constant(f.cells(), law.slope_of(0.0));
  return dominant_eigenvalue(iteration_matrix(
      f, f.state().area, f.pack(f.state().velocity, f.state().pressure), dt, slope));
}

double closed_form_lambda1(Outlet outlet, double young_modulus, double dt) {
  const double c = std::sqrt(law_with(young_modulus).wave_speed_squared());
  const double kappa = c * dt / 10.0;
  const double z = outlet == Outlet::fixed_pressure ? stability::z_fixed_pressure(1)
                                                    : stability::z_non_reflecting(1, kappa);
  return stability::lambda(kappa, z);
}

// Plain GS (omega = 1) on the first window from the reference state, guess A^{n+1} = A^n;
// the mean ratio of successive residuals over iterations 4..19 (infinity when it blew up).
// A non-reflecting outlet uses the wall's own wave speed c = sqrt(E h / (2 rho r0)).
double measured_growth(double young_modulus, double dt, Outlet outlet = Outlet::fixed_pressure) {
  TubeFluid f(fluid_options(outlet, std::sqrt(law_with(young_modulus).wave_speed_squared())));
  TubeLaw law(law_with(young_modulus), f.cells());
  GaussSeidelOptions gs;
  gs.tolerance = 0.0;
  gs.max_iterations = 20;
  const WindowResult w = gauss_seidel_window(f, law, f.state().area, dt, gs);
  if (w.failed) return INFINITY;
  return w.ratio(4, 19);
}

// Contraction ratio of plain GS started at the window's fixed point (from the monolithic solve)
// plus a perturbation eps (1 + x/L): the linear regime even where |lambda| >> 1.
double measured_ratio_near_fixed_point(double young_modulus, double eps, int first, int last) {
  const FluidOptions fo = fluid_options(Outlet::fixed_pressure, 0.0);
  MonolithicTube mono(fo, law_with(young_modulus));
  mono.step(kDt);
  VectorXd guess = mono.state().area;
  const auto x = TubeFluid(fo).cell_centres();
  for (int i = 0; i < guess.size(); ++i)
    guess[i] += eps * (1.0 + x[static_cast<std::size_t>(i)] / 10.0);
  TubeFluid f(fo);
  TubeLaw law(law_with(young_modulus), f.cells());
  GaussSeidelOptions gs;
  gs.tolerance = 0.0;
  gs.max_iterations = last + 1;
  const WindowResult w = gauss_seidel_window(f, law, guess, kDt, gs);
  EXPECT_FALSE(w.failed);
  return w.ratio(first, last);
}

}  // namespace

// The reference set (E = 1e4, dt = 0.01, kappa_tau = 0.094): the discrete iteration matrix's
// dominant eigenvalue beside the closed form. The closed form neglects convection (v0/c = 0.11)
// and the grid (N = 100 resolves mode 1 to 1e-4); the tolerance 5% covers the convective terms,
// which enter at O(v0 dt z_1 / L) and O((v0/c)^2).
TEST(TubeStability, DiscreteDominantEigenvalueAtReferenceMatchesClosedForm) {
  for (Outlet outlet : {Outlet::fixed_pressure, Outlet::non_reflecting}) {
    const std::complex<double> d = discrete_lambda(outlet, 1e4, kDt);
    const double closed = closed_form_lambda1(outlet, 1e4, kDt);
    std::cout << (outlet == Outlet::fixed_pressure ? "fixed-pressure" : "non-reflecting")
              << ": discrete dominant eigenvalue " << d << ", closed form lambda_1 " << closed
              << ", constant relaxation bound 2/(1+|lambda|) = " << 2.0 / (1.0 + std::abs(d))
              << "\n";
    EXPECT_LT(std::abs(d.imag()), 1e-6 * std::abs(d));
    EXPECT_NEAR(d.real() / closed, 1.0, 0.05);
  }
}

// Bisection on E (fixed-pressure outlet, the closed form's z_1 = pi/2) for the stiffness where
// plain GS turns from growing to contracting; the closed form says E* = 2 rho r0 c*^2 / h with
// c* = 2 L / (pi dt). Asserted within 10% (the tolerance).
TEST(TubeStability, MeasuredStiffnessBoundaryMatchesClosedForm) {
  const TubeLawOptions ref;
  const double c_star = stability::critical_wave_speed_fixed_pressure(10.0, kDt);
  const double e_star = stability::young_modulus_for(c_star, ref.r0, ref.wall_thickness, 1.0);
  double lo = e_star / 4, hi = e_star * 4;  // grows at lo, contracts at hi
  ASSERT_GT(measured_growth(lo, kDt), 1.0);
  ASSERT_LT(measured_growth(hi, kDt), 1.0);
  for (int i = 0; i < 14; ++i) {
    const double mid = std::sqrt(lo * hi);
    (measured_growth(mid, kDt) > 1.0 ? lo : hi) = mid;
  }
  const double measured = std::sqrt(lo * hi);
  std::cout << "stiffness boundary: closed form E* = " << e_star << " Pa, measured " << measured
            << " Pa (ratio " << measured / e_star << ")\n";
  EXPECT_NEAR(measured / e_star, 1.0, 0.10);
}

// The non-reflecting outlet moves the boundary: cot z_1 = kappa z_1 = 1 gives z_1 = pi/4 and
// c* = 4 L / (pi dt), four times the fixed-pressure E*. Same bisection, same 10%.
TEST(TubeStability, MeasuredStiffnessBoundaryNonReflectingOutlet) {
  const TubeLawOptions ref;
  const double c_star = stability::critical_wave_speed_non_reflecting(10.0, kDt);
  const double e_star = stability::young_modulus_for(c_star, ref.r0, ref.wall_thickness, 1.0);
  double lo = e_star / 4, hi = e_star * 4;
  ASSERT_GT(measured_growth(lo, kDt, Outlet::non_reflecting), 1.0);
  ASSERT_LT(measured_growth(hi, kDt, Outlet::non_reflecting), 1.0);
  for (int i = 0; i < 14; ++i) {
    const double mid = std::sqrt(lo * hi);
    (measured_growth(mid, kDt, Outlet::non_reflecting) > 1.0 ? lo : hi) = mid;
  }
  const double measured = std::sqrt(lo * hi);
  std::cout << "stiffness boundary (non-reflecting): closed form E* = " << e_star
            << " Pa, measured " << measured << " Pa (ratio " << measured / e_star << ")\n";
  EXPECT_NEAR(measured / e_star, 1.0, 0.10);
}

// The same boundary crossed in window size at the reference stiffness: dt* = 2 L / (pi c).
TEST(TubeStability, MeasuredWindowBoundaryMatchesClosedForm) {
  const double c = std::sqrt(TubeLawOptions{}.wave_speed_squared());
  const double dt_star = 2.0 * 10.0 / (std::numbers::pi * c);
  double lo = dt_star / 4, hi = dt_star * 4;  // grows at small dt, contracts at large dt
  ASSERT_GT(measured_growth(1e4, lo), 1.0);
  ASSERT_LT(measured_growth(1e4, hi), 1.0);
  for (int i = 0; i < 14; ++i) {
    const double mid = std::sqrt(lo * hi);
    (measured_growth(1e4, mid) > 1.0 ? lo : hi) = mid;
  }
  const double measured = std::sqrt(lo * hi);
  std::cout << "window boundary: closed form dt* = " << dt_star << " s, measured " << measured
            << " s (ratio " << measured / dt_star << ")\n";
  EXPECT_NEAR(measured / dt_star, 1.0, 0.10);
}

// Measured ratios of successive GS residuals against |lambda_1| at three stiffnesses: half and
// twice the critical one, and the reference E = 1e4 (|lambda_1| = 45.7). Tolerance 5%: the
// residual also carries mode 2 (|lambda_2| = |lambda_1|/9), decayed by 9^-first relative to
// mode 1, and the convective terms the closed form omits.
TEST(TubeStability, MeasuredContractionMatchesClosedForm) {
  const TubeLawOptions ref;
  const double e_star = stability::young_modulus_for(
      stability::critical_wave_speed_fixed_pressure(10.0, kDt), ref.r0, ref.wall_thickness, 1.0);
  struct Point {
    double young_modulus, eps;
    int first, last;
  };
  for (const Point& pt :
       {Point{2 * e_star, 1e-8, 3, 12}, Point{e_star / 2, 1e-9, 3, 12}, Point{1e4, 1e-13, 2, 5}}) {
    const double measured =
        measured_ratio_near_fixed_point(pt.young_modulus, pt.eps, pt.first, pt.last);
    const double closed =
        std::abs(closed_form_lambda1(Outlet::fixed_pressure, pt.young_modulus, kDt));
    std::cout << "E = " << pt.young_modulus << ": measured ratio " << measured << ", |lambda_1| "
              << closed << "\n";
    EXPECT_NEAR(measured / closed, 1.0, 0.05) << "E = " << pt.young_modulus;
  }
}

// Wall inertia: the ring's backward-Euler inertia rho_s h_s / dt^2 adds to its stiffness in the
// iteration, lambda_k = beta lambda_k(tube law), beta = (omega dt)^2 / (1 + (omega dt)^2).
// Heavier walls contract more; measured over iterations 3..12 from the reference state.
TEST(TubeStability, HeavierWallsMakeGaussSeidelContractMore) {
  std::vector<double> ratios;
  for (double rho_s : {100.0, 200.0, 400.0}) {
    TubeFluid f(fluid_options(Outlet::fixed_pressure, 0.0));
    RingOptions ro;
    ro.wall_density = rho_s;
    Ring ring(ro, f.cells());
    GaussSeidelOptions gs;
    gs.tolerance = 0.0;
    gs.max_iterations = 13;
    const WindowResult w = gauss_seidel_window(f, ring, f.state().area, kDt, gs);
    ASSERT_FALSE(w.failed);
    ratios.push_back(w.ratio(3, 12));
    const double closed = std::abs(closed_form_lambda1(Outlet::fixed_pressure, 1e4, kDt)) *
                          stability::ring_factor(1e4, rho_s, ro.r0, kDt);
    std::cout << "rho_s/rho_f = " << rho_s << ": measured ratio " << ratios.back()
              << ", closed form " << closed << "\n";
    EXPECT_NEAR(ratios.back() / closed, 1.0, 0.05) << "rho_s = " << rho_s;
  }
  EXPECT_GT(ratios[0], ratios[1]);
  EXPECT_GT(ratios[1], ratios[2]);
  EXPECT_GT(ratios[0], 1.0);  // rho_s/rho_f = 100 still diverges at dt = 0.01
  EXPECT_LT(ratios[1], 1.0);
}

namespace {
// Explicit (one pass per window, solid first) coupling from the steady reference state (steady
// inlet, so (A0, v0, 0) is an exact solution) after a pressure kick of 1 m^2/s^2 (1 + x/L):
// the mean growth of ||A^{n+1} - A^n|| over windows 30..59 (infinity when it blew up).
double explicit_growth(double young_modulus) {
  FluidOptions fo = fluid_options(Outlet::fixed_pressure, 0.0);
  fo.inlet.amplitude = 0.0;
  TubeFluid f(fo);
  TubeLaw law(law_with(young_modulus), f.cells());
  const auto x = f.cell_centres();
  VectorXd p = f.state().pressure;
  for (int i = 0; i < p.size(); ++i) p[i] += 1.0 + x[static_cast<std::size_t>(i)] / fo.length;
  VectorXd a_prev = f.state().area;
  std::vector<double> change;
  try {
    for (int n = 0; n < 60; ++n) {
      const VectorXd a = law.solve_window(p, kDt);
      law.commit();
      p = f.solve_window(a, kDt);
      f.commit();
      change.push_back((a - a_prev).norm());
      a_prev = a;
    }
  } catch (const partita::NumericalError&) {
    return INFINITY;
  }
  return std::pow(change[59] / change[29], 1.0 / 30.0);
}
}  // namespace

// Explicit coupling, fixed-pressure outlet: the lagged wall turns the window recurrence into
// (kappa z)^2 g^3 + g^2 - 2 g + 1 = 0 (docs/tube_stability.md, section 7), stable iff
// (kappa z_1)^2 > 4, i.e. |lambda_1| < 1/4: E*_explicit = 4 E*_GS at fixed dt. Bisection on the
// growth of the window-to-window change, asserted within 10%.
TEST(TubeStability, ExplicitCouplingBoundaryIsAQuarterOfTheGaussSeidelOne) {
  const TubeLawOptions ref;
  const double e_gs = stability::young_modulus_for(
      stability::critical_wave_speed_fixed_pressure(10.0, kDt), ref.r0, ref.wall_thickness, 1.0);
  const double e_star = 4.0 * e_gs;
  double lo = e_star / 4, hi = e_star * 4;
  ASSERT_GT(explicit_growth(lo), 1.0);
  ASSERT_LT(explicit_growth(hi), 1.0);
  for (int i = 0; i < 14; ++i) {
    const double mid = std::sqrt(lo * hi);
    (explicit_growth(mid) > 1.0 ? lo : hi) = mid;
  }
  const double measured = std::sqrt(lo * hi);
  std::cout << "explicit coupling boundary: closed form E* = " << e_star << " Pa, measured "
            << measured << " Pa (ratio " << measured / e_star << ")\n";
  EXPECT_NEAR(measured / e_star, 1.0, 0.10);
}
