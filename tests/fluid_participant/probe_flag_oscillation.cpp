// Diagnostic (not a test; cases/turek_hron_fsi1/README.md, "The D/40 instability"): a coupled
// fluid case alone (a `participants.fluid.settings` table as `fsi run` writes it to
// <run>/fluid.settings.toml), its coupled flag moved across by d_y = a phi(x) m(t), phi 0 at the
// clamp (x <= 0.249 m) and 1 from 4 cm downstream, window-end values as the solid would send
// them. Prints per window the stress-traction lift, the work sum_k t_k (d_{n+1} - d_n)_k w_k and
// its sum (`energy`), and `ga_energy`: the work of the load generalized-alpha applies,
// (1 - af) t_{n+1} + af t_n, on the mode's increments. A fluid that damps the motion gives
// negative energy. `forcinglift` is the lift of the forcing estimate (`force()`: the delta
// forcing plus the inertia of the fluid inside the outline), beside the stress traction's.
//   probe_flag_oscillation <settings.toml> <freq> <amp m> <rest windows> <windows> [W] [rho_inf]
//                          [bend]
// freq > 0: m(t) = sin(2 pi freq t) sampled exactly (Hz); freq < 0: the generalized-alpha
// discrete mode of -freq rad per window, d_n = Re(e^{i theta n}), v_n = Re(R e^{i theta n}),
// R the Newmark ratio (rho_inf, default 0.8). W defaults to 0.01 s.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "partita/common/config.hpp"
#include "partita/ns2d/case.hpp"
#include "partita/ns2d/participant.hpp"
#include "partita/ns2d/stress.hpp"

using namespace partita;
using namespace partita::ns2d;

int main(int argc, char** argv) {
  if (argc < 6) return 2;
  const Config root = Config::load(argv[1]);
  const CaseSpec spec = read_case(root, true);
  const ParticipantSettings ps = read_participant_settings(root);
  const double freq = std::atof(argv[2]), amp = std::atof(argv[3]);
  const int rest = std::atoi(argv[4]), windows = std::atoi(argv[5]);
  const double W = argc > 6 ? std::atof(argv[6]) : 0.01;
  CoupledFluid f(spec, ps);
  const std::size_t n = f.points();
  const auto& ref = f.reference_coordinates();
  std::vector<double> phi(n);
  // argv[8] = "bend": phi = 1 - cos(pi s / 2), s from 0 at the clamp to 1 at the tip (x = 0.6),
  // a cantilever's first mode roughly; otherwise a smooth step to 1 within 4 cm (a translation).
  const bool bend = argc > 8 && std::string(argv[8]) == "bend";
  const auto shape = [bend](double x) {
    const double s = std::clamp((x - 0.249) / (bend ? 0.351 : 0.04), 0.0, 1.0);
    return bend ? 1.0 - std::cos(0.5 * std::numbers::pi * s) : s * s * (3.0 - 2.0 * s);
  };
  for (std::size_t k = 0; k < n; ++k) phi[k] = shape(ref[2 * k]);
  const double om = 2.0 * std::numbers::pi * freq;
  // freq < 0: a generalized-alpha discrete mode of -freq rad per window (rho_inf = argv[7]):
  // d_n = a cos(theta n), v_n = Re(R a e^{i theta n}) with the Newmark ratio R = V/D.
  const bool ga = freq < 0;
  const double theta = -freq, rho = argc > 7 ? std::atof(argv[7]) : 0.8;
  const double am = (2 * rho - 1) / (rho + 1), af = rho / (rho + 1), gm = 0.5 - am + af,
               bt = 0.25 * (1 - am + af) * (1 - am + af);
  const std::complex<double> z = std::polar(1.0, theta);
  const std::complex<double> R =
      (z - 1.0) / (W * (1.0 + (z - 1.0) * ((0.5 - bt) + bt * z) / ((1.0 - gm) + gm * z)));
  if (ga) std::printf("# theta %g R = %g + %g i (exact would be i %g)\n", theta, R.real(), R.imag(), theta / W);
  double lift_prev = 0.0, ga_energy = 0.0;
  std::vector<double> u(2 * n, 0.0), d(2 * n, 0.0), dprev(2 * n, 0.0);
  double energy = 0.0;
  const double t0 = rest * W;
  for (int w = 0; w < rest + windows; ++w) {
    const double t = (w + 1) * W;
    dprev = d;
    for (std::size_t k = 0; k < n; ++k) {
      const double tau = t - t0;
      if (ga) {
        const double nn = std::round(tau / W);
        const std::complex<double> e = std::polar(1.0, theta * nn);
        d[2 * k + 1] = tau > 0 ? amp * phi[k] * e.real() : 0.0;
        u[2 * k + 1] = tau > 0 ? amp * phi[k] * (R * e).real() : 0.0;
        if (tau > 0 && nn < 0.5) d[2 * k + 1] = 0.0, u[2 * k + 1] = 0.0;
      } else {
        d[2 * k + 1] = tau > 0 ? amp * phi[k] * std::sin(om * tau) : 0.0;
        u[2 * k + 1] = tau > 0 ? amp * phi[k] * om * std::cos(om * tau) : 0.0;
      }
    }
    f.solve_window(W, u, d, {});
    const auto& tr = f.stress_traction();
    const auto wt = f.current_weights();
    double lift = 0.0, work = 0.0, forcing_work = 0.0, forcing_lift = 0.0;
    const auto& fo = f.force();
    for (std::size_t k = 0; k < n; ++k) {
      lift += tr[2 * k + 1] * wt[k];
      work += tr[2 * k + 1] * (d[2 * k + 1] - dprev[2 * k + 1]) * wt[k];
      forcing_work += fo[2 * k + 1] * (d[2 * k + 1] - dprev[2 * k + 1]);
      forcing_lift += fo[2 * k + 1];
    }
    energy += work;
    // The load generalized-alpha applies, (1 - af) F_{n+1} + af F_n, on the window's increment:
    // per point, with the lift's shape (phi) the same on every point, use the totals.
    double dd = 0.0, wsum = 0.0;
    for (std::size_t k = 0; k < n; ++k) { dd += (d[2 * k + 1] - dprev[2 * k + 1]) * phi[k] * wt[k]; wsum += phi[k] * phi[k] * wt[k]; }
    double lift_phi = 0.0;
    for (std::size_t k = 0; k < n; ++k) lift_phi += tr[2 * k + 1] * phi[k] * wt[k];
    ga_energy += ((1 - af) * lift_phi + af * lift_prev) * dd / wsum;
    lift_prev = lift_phi;
    std::printf("  ga_energy %.5g\n", ga_energy);
    // The fluid's momentum inside the flag (x 0.249-0.6 m, y 0.19-0.21 m, moved by the window's
    // d_y = amp phi(x) m(t)): the Eulerian velocity sampled on 70 x 4 midpoints (`interior`),
    // and the same with the flag's own velocity (`rigid`, what the forcing estimate assumes).
    const StressSampler sampler(f.solver().layout());
    double interior = 0.0, rigid = 0.0;
    {
      const int nx = 70, ny = 4;
      const double dx = 0.351 / nx, dy = 0.02 / ny;
      // the displacement and velocity shapes at x from the nearest Lagrangian point's ratio
      const double dref = amp != 0.0 ? 1.0 / amp : 0.0;
      double mt = 0.0, vt = 0.0;  // m(t) and its rate from a point with phi = 1
      for (std::size_t k = 0; k < n; ++k)
        if (phi[k] > 0.999) { mt = d[2 * k + 1] * dref; vt = u[2 * k + 1] * dref; break; }
      for (int i = 0; i < nx; ++i) {
        const double x = 0.249 + (i + 0.5) * dx;
        const double ph = shape(x);
        for (int j = 0; j < ny; ++j) {
          const double y = 0.19 + (j + 0.5) * dy + amp * ph * mt;
          interior += 1000.0 * sampler.velocity_v(f.solver().v(), x, y) * dx * dy;
          rigid += 1000.0 * amp * ph * vt * dx * dy;
        }
      }
    }
    std::printf("%d %.4f lift %.5g work %.5g energy %.5g forcingwork %.5g slip %.3g sub %d "
                "forcinglift %.5g interior %.6g rigid %.6g\n", w, t, lift, work, energy,
                forcing_work, f.slip(), f.substeps(), forcing_lift, interior, rigid);
    std::fflush(stdout);
  }
  return 0;
}
