// The Turek-Hron FSI1 flag's fluid (cases/turek_hron_fsi1, participants.fluid.settings) at D/40
// against the motion partita-solid sends for a mode near the window's Nyquist frequency: the
// fluid must take energy out of it (cases/turek_hron_fsi1/README.md, "The D/40 instability").
//
// The coupled FSI1 at D/40 with the roma3 kernel on the flag grew a transverse oscillation of
// the whole flag from t = 0.4 s (lift +-1, 6, 40, 100, 760 N/m at 0.59 ... 1.14 s, an element
// inverted at 1.2 s) at about 0.36 cycles per window (2.26 rad per window, W = 0.01 s), every
// window converged. The solid's generalized-alpha mode at theta rad per window has
// d_n = Re(D e^{i theta n}), v_n = Re(R D e^{i theta n}) with the Newmark ratio
//     R = (z - 1) / (W [1 + (z - 1)((1/2 - beta) + beta z) / ((1 - gamma) + gamma z)]),
// z = e^{i theta}; the fluid gets those window-end values (linear within the window) and
// returns the window-average stress traction, which the solid applies at t_{n+1-alpha_f},
// (1 - af) t_{n+1} + af t_n. The work of that load on the flag's displacement increments over
// the windows is the energy the fluid gives the mode: negative for a fluid that damps it.
// Measured by this test (25 windows of the mode after 20 windows of start-up flow, amplitude
// 1e-4 m): D/40 roma3 +0.0139 J/m (the fluid feeds the mode: the coupled run grows), D/40
// peskin4 -0.0278 J/m (the coupled run to 2 s stays bounded).
// The test runs the case's own flag settings, so it fails if the case goes back to roma3.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <regex>
#include <vector>

#include "integration/run_support.hpp"
#include "partita/common/config.hpp"
#include "partita/ns2d/case.hpp"
#include "partita/ns2d/participant.hpp"

namespace partita::ns2d {
namespace {

using partita::testing::source;

// The case's fluid settings with the grid spacing replaced by `h`.
Config fsi1_fluid(double h) {
  const Config root = Config::load(source("cases/turek_hron_fsi1/case.toml"));
  std::string text = root.table("participants").table("fluid").table("settings").to_toml();
  const std::regex spacing(R"((^|\n)spacing = [^\n]*)");
  EXPECT_TRUE(std::regex_search(text, spacing)) << "[grid] spacing not found in\n" << text;
  text = std::regex_replace(text, spacing, "$1spacing = " + std::to_string(h));
  return Config::parse(text, "turek_hron_fsi1 fluid settings");
}

// Energy (J/m) the fluid's stress traction gives a generalized-alpha flag mode of `theta` rad
// per window, amplitude `amp`, after `rest` windows of start-up flow, over `windows` windows.
double mode_energy(const Config& settings, double theta, double rho_inf, double amp, int rest,
                   int windows) {
  const CaseSpec spec = read_case(settings, true);
  CoupledFluid f(spec, read_participant_settings(settings));
  const double W = 0.01;  // the case's window
  const double am = (2 * rho_inf - 1) / (rho_inf + 1), af = rho_inf / (rho_inf + 1);
  const double gm = 0.5 - am + af, bt = 0.25 * (1 - am + af) * (1 - am + af);
  const std::complex<double> z = std::polar(1.0, theta);
  const std::complex<double> R =
      (z - 1.0) / (W * (1.0 + (z - 1.0) * ((0.5 - bt) + bt * z) / ((1.0 - gm) + gm * z)));
  const std::size_t n = f.points();
  const auto& ref = f.reference_coordinates();
  // The mode's shape along the flag: 0 at the clamp (x <= 0.249 m, inside the cylinder), 1 from
  // 4 cm downstream (the measured growing mode moved the flag almost rigidly beyond its root).
  std::vector<double> phi(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double s = std::clamp((ref[2 * k] - 0.249) / 0.04, 0.0, 1.0);
    phi[k] = s * s * (3.0 - 2.0 * s);
  }
  std::vector<double> u(2 * n, 0.0), d(2 * n, 0.0);
  double energy = 0.0, load_prev = 0.0, d_prev = 0.0;
  for (int w = 0; w < rest + windows; ++w) {
    const int m = w - rest;  // the mode's window index (0: still at rest)
    const std::complex<double> e = std::polar(amp, theta * m);
    const double dm = m > 0 ? e.real() : 0.0, vm = m > 0 ? (R * e).real() : 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      d[2 * k + 1] = phi[k] * dm;
      u[2 * k + 1] = phi[k] * vm;
    }
    f.solve_window(W, u, d, {});
    const auto& t = f.stress_traction();
    const auto wt = f.current_weights();
    double load = 0.0;  // the traction's generalized force on the mode shape, N/m
    for (std::size_t k = 0; k < n; ++k) load += t[2 * k + 1] * phi[k] * wt[k];
    if (m > 0) energy += ((1.0 - af) * load + af * load_prev) * (dm - d_prev);
    load_prev = load;
    d_prev = dm;
  }
  return energy;
}

TEST(TurekHronFlagFluid, TakesEnergyOutOfANearNyquistSolidModeAtDOver40) {
  // rho_inf as in the case ([participants.solid.settings.dynamic]).
  const Config root = Config::load(source("cases/turek_hron_fsi1/case.toml"));
  const double rho_inf = root.table("participants")
                             .table("solid")
                             .table("settings")
                             .table("dynamic")
                             .number("rho_inf");
  const double e = mode_energy(fsi1_fluid(0.0025), 2.26, rho_inf, 1e-4, 20, 25);
  std::cout << "D/40: energy given to the mode at 2.26 rad/window: " << e << " J/m\n";
  // Measured -0.0278 J/m with peskin4 and +0.0139 with roma3 (the coupled run unstable); the
  // sign is the criterion, with a margin of a quarter of the peskin4 value.
  EXPECT_LT(e, -0.007);
}

}  // namespace
}  // namespace partita::ns2d
