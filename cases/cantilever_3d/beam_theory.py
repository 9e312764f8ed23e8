#!/usr/bin/env python3
"""Beam-theory references for cases/cantilever_3d (L = 1 m, square b = 0.1 m, E = 1e6 Pa,
nu = 0.3, rho = 1000 kg/m^3, end shear load P = 2.5 Pa x b^2 = 0.025 N).

Static tip deflection:
  Euler-Bernoulli  d_EB = P L^3 / (3 E I),                I = b^4 / 12
  Timoshenko       d_T  = d_EB + P L / (kappa G A),        kappa = 10 (1 + nu) / (12 + 11 nu)
                   (Cowper 1966, doi:10.1115/1.3625046, rectangular section)
First bending frequency:
  Euler-Bernoulli  f_EB = (beta1 L)^2 / (2 pi L^2) sqrt(E I / (rho A)), beta1 L = 1.87510407
  Timoshenko       f_T: lowest eigenvalue of a Timoshenko beam (shear deformation and rotary
                   inertia), 1D finite elements (linear, one-point shear integration, consistent
                   mass) at 400 and 800 elements, Richardson-extrapolated (O(h^2)).
Run: python3 cases/cantilever_3d/beam_theory.py
"""
import numpy as np
import scipy.linalg

L, b, E, nu, rho = 1.0, 0.1, 1.0e6, 0.3, 1000.0
P = 2.5 * b * b  # N: traction 2.5 Pa on the tip face
A, I = b * b, b**4 / 12.0
G = E / (2.0 * (1.0 + nu))
kappa = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)


def timoshenko_frequency(n, shear=True):
    """Lowest frequency (Hz) of a clamped-free Timoshenko beam with n linear elements."""
    le = L / n
    dofs = 2 * (n + 1)  # (w, theta) per node
    K = np.zeros((dofs, dofs))
    M = np.zeros((dofs, dofs))
    kGA = kappa * G * A if shear else 1e4 * kappa * G * A
    for e in range(n):
        idx = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3]  # w1, t1, w2, t2
        # bending: EI (t2 - t1)^2 / le; shear (one point): kGA le (dw/le - (t1 + t2)/2)^2
        Bb = np.array([0, -1, 0, 1]) / le
        Bs = np.array([-1 / le, -0.5, 1 / le, -0.5])
        Ke = E * I * le * np.outer(Bb, Bb) + kGA * le * np.outer(Bs, Bs)
        m2 = le / 6.0 * np.array([[2, 1], [1, 2]])
        Me = np.zeros((4, 4))
        Me[np.ix_([0, 2], [0, 2])] = rho * A * m2
        if shear:  # rotary inertia
            Me[np.ix_([1, 3], [1, 3])] = rho * I * m2
        else:
            Me[np.ix_([1, 3], [1, 3])] = 1e-4 * rho * I * m2
        K[np.ix_(idx, idx)] += Ke
        M[np.ix_(idx, idx)] += Me
    free = list(range(2, dofs))  # clamp w = theta = 0 at x = 0
    w2 = scipy.linalg.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True,
                           subset_by_index=[0, 0])[0]
    return np.sqrt(w2) / (2.0 * np.pi)


def extrapolated(shear=True):
    f1, f2 = timoshenko_frequency(400, shear), timoshenko_frequency(800, shear)
    return (4.0 * f2 - f1) / 3.0


d_eb = P * L**3 / (3.0 * E * I)
d_t = d_eb + P * L / (kappa * G * A)
f_eb = 1.87510407**2 / (2.0 * np.pi * L**2) * np.sqrt(E * I / (rho * A))
f_t = extrapolated(True)
print(f"kappa = {kappa:.6f}, G = {G:.6g} Pa, P = {P:.6g} N")
print(f"static tip deflection: Euler-Bernoulli {d_eb:.6e} m, Timoshenko {d_t:.6e} m "
      f"(shear adds {100 * (d_t / d_eb - 1):.3f} %)")
print(f"first bending frequency: Euler-Bernoulli {f_eb:.6f} Hz "
      f"(check: the 1D FE with 1e4 x the shear stiffness, 1e-4 x the rotary inertia gives {extrapolated(False):.6f} Hz), "
      f"Timoshenko {f_t:.6f} Hz ({100 * (f_t / f_eb - 1):.3f} %)")
