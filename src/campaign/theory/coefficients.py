"""Coefficients of the linear and nonlinear modal sloshing equations (docs/theory.md sections 1-4).

Everything the theory modules solve is built from the numbers computed here, for a tank of
breadth L (m), still depth h (m) under gravity g (m/s^2):

- ``sigma_n`` (rad/s): sigma_n^2 = g k_n tanh(k_n h), k_n = n pi / L;
- ``P_n`` (dimensionless): forcing coefficient of mode n by the sway acceleration x'',
  P_n = 4 tanh(k_n h) / (n pi) for odd n, 0 for even n;
- ``d1 .. d10`` (1/m or 1/m^2): the nonlinear coefficients of the three-mode Moiseev system
  (docs/theory.md 3.2, FRLT2000 structure, re-derived and checked against Tadjbakhsh-Keller);
- ``h0, h2`` (1/m) and the cubic coefficient ``m(sigma)`` (1/(m^2 s^2)) of the secular equation
  m a^3 + (sigma1^2 - sigma^2) a + P1 sigma^2 A = 0 (docs/theory.md 4.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from campaign.errors import InputError

__all__ = [
    "ModalCoefficients",
    "modal_coefficients",
    "natural_frequencies",
    "forcing_coefficients",
    "second_mode_coefficients",
    "cubic_coefficient",
    "critical_depth_ratio",
    "mode_shapes",
]


def _check_tank(length: float, depth: float, gravity: float) -> None:
    for name, value in (("length", length), ("depth", depth), ("gravity", gravity)):
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and value > 0):
            raise InputError(name, value, "must be a finite number > 0")


def natural_frequencies(n_modes: int, length: float, depth: float, gravity: float) -> np.ndarray:
    """sigma_n (rad/s) for n = 1 .. n_modes, as an array of length ``n_modes``."""
    _check_tank(length, depth, gravity)
    if not (isinstance(n_modes, (int, np.integer)) and n_modes >= 1):
        raise InputError("n_modes", n_modes, "must be an integer >= 1")
    k = np.arange(1, n_modes + 1) * math.pi / length
    return np.sqrt(gravity * k * np.tanh(k * depth))


def forcing_coefficients(n_modes: int, length: float, depth: float) -> np.ndarray:
    """P_n for n = 1 .. n_modes (dimensionless): 4 tanh(k_n h)/(n pi) for odd n, 0 for even n."""
    n = np.arange(1, n_modes + 1)
    p = 4.0 * np.tanh(n * math.pi * depth / length) / (n * math.pi)
    return np.where(n % 2 == 1, p, 0.0)


def mode_shapes(n_modes: int, positions, length: float) -> np.ndarray:
    """f_n(s) = cos(n pi s / L) for n = 1 .. n_modes at ``positions`` s (m): shape (n_pos, n_modes).

    zeta(s, t) = sum_n beta_n(t) f_n(s), so eta at the probes is ``mode_shapes(...) @ beta / L``.
    """
    s = np.atleast_1d(np.asarray(positions, dtype=float))
    n = np.arange(1, n_modes + 1)
    return np.cos(np.outer(s, n) * math.pi / length)


@dataclass(frozen=True)
class ModalCoefficients:
    """The coefficients of docs/theory.md 3.2 for one tank (SI units).

    ``sigma`` and ``P`` hold modes 1 .. n_modes (index 0 is mode 1); ``d`` holds d1 .. d10
    (``d[0]`` is d1).
    """

    length: float
    depth: float
    gravity: float
    sigma: np.ndarray
    P: np.ndarray
    d: tuple[float, ...]

    @property
    def n_modes(self) -> int:
        return int(self.sigma.size)


def modal_coefficients(length: float = 1.0, depth: float = 0.35, gravity: float = 9.81,
                       n_modes: int = 3) -> ModalCoefficients:
    """sigma_n, P_n (n = 1 .. max(n_modes, 3)) and d1 .. d10 of docs/theory.md 3.2.

    With p = pi/L and E_i = tanh(i pi h / L).
    """
    _check_tank(length, depth, gravity)
    n_modes = max(int(n_modes), 3)
    p = math.pi / length
    e1, e2, e3 = (math.tanh(i * math.pi * depth / length) for i in (1, 2, 3))
    d = (
        p * (1 + e1**2) / (2 * e1),
        p**2 * (2 - e1 * e2) / (4 * e1 * e2),
        p * (e1 * e2 - 1) / (2 * e2),
        p * (e1 * e2 - 1) / e1,
        p * (e1**2 * e2 - 2 * e1 - e2) / (2 * e1**2),
        3 * p * (e1 * e3 - 1) / (2 * e1),
        3 * p**2 * (4 - e1 * e2 - 3 * e2 * e3) / (8 * e1 * e2),
        3 * p**2 * (4 * e1 + 2 * e3 - e1**2 * e2 - 4 * e1 * e2 * e3) / (4 * e1**2 * e2),
        3 * p * (e2 * e3 - 1) / (2 * e2),
        3 * p * (e1 * e2 * e3 - e1 - e2 - e3) / (2 * e1 * e2),
    )
    return ModalCoefficients(
        length=float(length),
        depth=float(depth),
        gravity=float(gravity),
        sigma=natural_frequencies(n_modes, length, depth, gravity),
        P=forcing_coefficients(n_modes, length, depth),
        d=tuple(float(v) for v in d),
    )


def second_mode_coefficients(sigma, coeffs: ModalCoefficients) -> tuple[np.ndarray, np.ndarray]:
    """h0 and h2 (1/m) of beta2 = a^2 (h0 + h2 cos 2 theta) at forcing frequency ``sigma`` (rad/s).

    h0 = sigma^2 (d4 - d5) / (2 sigma2^2), h2 = sigma^2 (d4 + d5) / (2 (sigma2^2 - 4 sigma^2));
    h2 is singular at 2 sigma = sigma2 (T = 2 T2).
    """
    sigma = np.asarray(sigma, dtype=float)
    d4, d5 = coeffs.d[3], coeffs.d[4]
    s2 = coeffs.sigma[1] ** 2
    h0 = sigma**2 * (d4 - d5) / (2.0 * s2)
    h2 = sigma**2 * (d4 + d5) / (2.0 * (s2 - 4.0 * sigma**2))
    return h0, h2


def cubic_coefficient(sigma, coeffs: ModalCoefficients) -> np.ndarray:
    """m(sigma) = sigma^2 [d1 (h2/2 - h0) - d2/2 - 2 d3 h2] (1/(m^2 s^2)), docs/theory.md 4.1.

    m < 0 is a soft spring (the resonance bends to T > T1), m > 0 a hard one.
    """
    sigma = np.asarray(sigma, dtype=float)
    d1, d2, d3 = coeffs.d[:3]
    h0, h2 = second_mode_coefficients(sigma, coeffs)
    return sigma**2 * (d1 * (h2 / 2.0 - h0) - d2 / 2.0 - 2.0 * d3 * h2)


def critical_depth_ratio(m_at_ratio: float = 1.0) -> float:
    """h/L at which the first-mode cubic coefficient m changes sign (hard below, soft above).

    Root finding (Brent) on ``cubic_coefficient`` evaluated at sigma = ``m_at_ratio`` * sigma1
    (1.0: at the natural frequency, the classical Duffing/Tadjbakhsh-Keller reading, 0.33680).
    The result is independent of L and g: m/sigma1^2 depends on h/L only, times 1/L^2.
    """
    if not (math.isfinite(m_at_ratio) and 0.5 < m_at_ratio < 1.5):
        raise InputError("m_at_ratio", m_at_ratio, "must be a frequency ratio sigma/sigma1 in (0.5, 1.5)")

    def m_scaled(ratio: float) -> float:
        k = modal_coefficients(1.0, ratio, 1.0)
        sigma = m_at_ratio * k.sigma[0]
        return float(cubic_coefficient(sigma, k)) / sigma**2

    return float(brentq(m_scaled, 0.2, 0.6, xtol=1e-14, rtol=1e-14))
