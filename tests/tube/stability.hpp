#pragma once
// Closed forms of docs/tube_stability.md: plain Gauss-Seidel on the 1D tube, linearized about
// (A0, v0, p = 0), backward Euler, fluid gets area / returns pressure. Mode k is multiplied by
//   lambda_k = -1 / (kappa_tau z_k)^2 * beta,   kappa_tau = c dt / L,
//   z_k = (2k - 1) pi / 2 (fixed-pressure outlet),  cot z_k = kappa_tau z_k (non-reflecting),
//   beta = 1 for the tube law; beta = 1 / (1 + rho_s h_s / (E h_s dt^2 / r0^2)) for the ring.
#include <cmath>
#include <numbers>

namespace partita::tube::stability {

inline double z_fixed_pressure(int k) { return (2 * k - 1) * std::numbers::pi / 2; }

// k-th root of cot z = kappa z, in ((k-1) pi, (k-1) pi + pi/2), by bisection.
inline double z_non_reflecting(int k, double kappa) {
  double lo = (k - 1) * std::numbers::pi + 1e-14,
         hi = (k - 1) * std::numbers::pi + std::numbers::pi / 2;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::cos(mid) / std::sin(mid) - kappa * mid > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

inline double lambda(double kappa, double z) { return -1.0 / (kappa * z * kappa * z); }

// Critical wave speed (|lambda_1| = 1) for window dt, tube length L: kappa z_1 = 1.
// Fixed pressure: c* = 2 L / (pi dt). Non-reflecting: cot z_1 = 1, z_1 = pi/4, c* = 4 L / (pi dt).
inline double critical_wave_speed_fixed_pressure(double length, double dt) {
  return length / (z_fixed_pressure(1) * dt);
}
inline double critical_wave_speed_non_reflecting(double length, double dt) {
  return 4.0 * length / (std::numbers::pi * dt);
}
// Tube law c^2 = E h / (2 rho r0)  =>  E* = 2 rho r0 c*^2 / h.
inline double young_modulus_for(double c, double r0, double h, double rho) {
  return 2.0 * rho * r0 * c * c / h;
}

}  // namespace partita::tube::stability

namespace partita::tube::stability {
// Ring with inertia, backward Euler: beta = (omega dt)^2 / (1 + (omega dt)^2), omega^2 = E/(rho_s
// r0^2).
inline double ring_factor(double young_modulus, double wall_density, double r0, double dt) {
  if (wall_density == 0.0) return 1.0;
  const double wdt2 = young_modulus * dt * dt / (wall_density * r0 * r0);
  return wdt2 / (1.0 + wdt2);
}
}  // namespace partita::tube::stability
