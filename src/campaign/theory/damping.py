"""Estimates of the modal damping ratio xi_n (docs/theory.md 2.4), to choose ``--damping`` from physics.

- ``laminar_damping``: Stokes boundary layers on the bottom and the two end walls of a 2D tank,
  xi_n = sqrt(nu / (2 sigma_n)) k_n E_n (L/2 - h + sinh(2 k_n h) / (2 k_n)) / (L sinh^2(k_n h));
- ``bulk_damping``: interior viscous dissipation of the potential flow, xi_n = 2 nu k_n^2 / sigma_n
  (what a free-slip SPH model with an effective viscosity nu_eff sees).

``nu`` is the kinematic viscosity (m^2/s; water 1e-6); lengths in m, g in m/s^2. A real 3D tank
adds side-wall layers (not included).
"""

from __future__ import annotations

import math

import numpy as np

from campaign.errors import InputError
from campaign.theory.coefficients import natural_frequencies

__all__ = ["laminar_damping", "bulk_damping"]


def _inputs(n_modes: int, nu: float, length: float, depth: float, gravity: float):
    if not (math.isfinite(nu) and nu > 0):
        raise InputError("nu", nu, "must be a kinematic viscosity > 0 m^2/s")
    sigma = natural_frequencies(n_modes, length, depth, gravity)
    k = np.arange(1, n_modes + 1) * math.pi / length
    return sigma, k


def laminar_damping(n_modes: int, nu: float = 1e-6, length: float = 1.0, depth: float = 0.35,
                    gravity: float = 9.81) -> np.ndarray:
    """Laminar boundary-layer damping ratios xi_n, n = 1 .. n_modes (dimensionless)."""
    sigma, k = _inputs(n_modes, nu, length, depth, gravity)
    e = np.tanh(k * depth)
    walls = length / 2 - depth + np.sinh(2 * k * depth) / (2 * k)
    return np.sqrt(nu / (2 * sigma)) * k * e * walls / (length * np.sinh(k * depth) ** 2)


def bulk_damping(n_modes: int, nu: float, length: float = 1.0, depth: float = 0.35, gravity: float = 9.81) -> np.ndarray:
    """Interior (bulk) viscous damping ratios xi_n = 2 nu k_n^2 / sigma_n, n = 1 .. n_modes."""
    sigma, k = _inputs(n_modes, nu, length, depth, gravity)
    return 2 * nu * k**2 / sigma
