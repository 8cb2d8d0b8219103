"""Steady-state secular (Duffing-like) response of the first mode (docs/theory.md 4).

For x = A cos(theta), theta = sigma t, beta1 = Re(a e^{i theta}) solves

    undamped:  m a^3 + (sigma1^2 - sigma^2) a + P1 sigma^2 A = 0             (a real)
    damped:    u [(c + m u)^2 + delta^2] = Q^2,  u = |a|^2,                  (cubic in u)
               a = -Q / (c + m u + i delta),  c = sigma1^2 - sigma^2,  Q = P1 sigma^2 A,
               delta = 2 xi sigma1 sigma,

with the cubic coefficient m evaluated at the forcing frequency (``m_at = "forcing"``, what the
harmonic balance of the ODEs gives) or at sigma1 (``"natural"``, the classical Duffing form).
Every root is a steady branch; its stability is that of the averaged (slow-flow) equations with
m frozen: stable iff (c + m u)(c + 3 m u) + delta^2 > 0 (the middle root of an S-curve is the
saddle). Branches are "upper", "lower" (stable) and "unstable" (see ``secular_branches``). Folds (jump periods) are where the number of roots changes through a
double root. ``branch_eta_extrema`` rebuilds one period of eta at the probes for a branch
(docs/theory.md 4.4). Use only for 0.8 <= T/T1 <= ~1.24: m is singular at T = 2 T2.

The cubic keeps damping on mode 1 only; the ODEs damp mode 2 as well, whose lagging 2-theta
response adds an O(xi a^2) damping-like term: at exact resonance (A/L = 0.001, xi = 0.01) the ODE's
|a| is 2% below the cubic's, 0.03% at T/T1 = 0.97 and 1.03 (tests/test_theory_modal.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from campaign.errors import InputError
from campaign.theory.coefficients import ModalCoefficients, cubic_coefficient, mode_shapes
from campaign.theory.linear import check_damping

__all__ = [
    "M_AT",
    "BRANCHES",
    "SecularBranches",
    "secular_branches",
    "fold_period_ratios",
    "branch_eta_extrema",
]

M_AT = ("forcing", "natural")
"""Where the cubic coefficient m(sigma) is evaluated: at the forcing or at the natural frequency."""

BRANCHES = ("upper", "lower", "unstable")
"""Branch labels, in the order of the ``branch`` axis."""


def _check_m_at(m_at: str) -> str:
    if m_at not in M_AT:
        raise InputError("m_at", m_at, f"must be one of {', '.join(M_AT)}")
    return m_at


def _cubic_terms(coeffs: ModalCoefficients, ratio, amplitude: float, damping: float, m_at: str):
    """sigma, c, Q, delta and m (SI) at forcing period ratios T/T1 ``ratio``."""
    s1 = coeffs.sigma[0]
    sigma = s1 / np.asarray(ratio, dtype=float)
    m = cubic_coefficient(sigma if m_at == "forcing" else np.full_like(sigma, s1), coeffs)
    return sigma, s1**2 - sigma**2, coeffs.P[0] * sigma**2 * amplitude, 2.0 * damping * s1 * sigma, m


def _roots_one(c: float, q: float, delta: float, m: float) -> tuple[np.ndarray, np.ndarray]:
    """Complex fundamental amplitudes a (m) of every steady branch at one frequency, and c + m |a|^2.

    Undamped, the real cubic in a is solved directly and c + m a^2 = -Q/a exactly (robust where
    two roots nearly coincide on the backbone); damped, the cubic in u = |a|^2.
    """
    if delta == 0.0:
        a = np.roots([m, 0.0, c, q])
        tol = 1e-9 * np.abs(a).max(initial=1.0)
        a = np.sort(a[np.abs(a.imag) <= tol].real)
        return a.astype(complex), -q / a
    u = np.roots([m * m, 2.0 * c * m, c * c + delta * delta, -q * q])
    tol = 1e-9 * np.abs(u).max(initial=1.0)
    u = np.sort(u[(np.abs(u.imag) <= tol) & (u.real > 0)].real)
    return -q / (c + m * u + 1j * delta), c + m * u


@dataclass(frozen=True)
class SecularBranches:
    """Steady branches over ``period_ratio`` (T/T1) at one A/L.

    ``a`` (n_periods, 3) complex fundamental amplitude of beta1 (m) per branch of ``BRANCHES``,
    NaN where the branch does not exist; ``stable`` (n_periods, 3) bool; ``m`` (n_periods,) the
    cubic coefficient used (1/(m^2 s^2)); settings ``damping`` and ``m_at``.
    """

    period_ratio: np.ndarray
    a: np.ndarray
    stable: np.ndarray
    m: np.ndarray
    damping: float
    m_at: str


def _label_point(roots, stable, c, m, previous):
    """Branch index of each root at one period, given the labelled roots of the previous one."""
    labels = [2 if not st else -1 for st in stable]
    good = [i for i, st in enumerate(stable) if st]
    if len(good) == 2:
        lo, hi = sorted(good, key=lambda i: abs(roots[i]))
        labels[lo], labels[hi] = 1, 0
    elif len(good) == 1:
        i = good[0]
        known = {j: r for j, r in previous.items() if j < 2}
        if len(known) == 2:
            labels[i] = min(known, key=lambda j: abs(roots[i] - known[j]))
        elif len(known) == 1:
            labels[i] = next(iter(known))
        else:
            labels[i] = 0 if m * (c + m * abs(roots[i]) ** 2) > 0 else 1
    elif len(good) > 2 or labels.count(2) > 1:
        raise ArithmeticError(f"unexpected secular root structure: {len(good)} stable of {len(roots)}")
    return labels


def secular_branches(coeffs: ModalCoefficients, amplitude_ratio: float, period_ratio,
                     damping: float = 0.0, m_at: str = "forcing", scan_step: float = 5e-4) -> SecularBranches:
    """Solve the secular cubic at every T/T1 of ``period_ratio`` for A/L = ``amplitude_ratio``.

    Labels: where three roots coexist, the stable ones with the largest and smallest |a| are
    "upper" and "lower", the middle one "unstable"; a lone root keeps the label of the branch it
    continues (followed on a scan of step ``scan_step`` in T/T1 between the requested points).
    Where no fold exists the response is one branch, labelled "upper" when it starts on the
    resonant side of the backbone (m (c + m |a|^2) > 0) and "lower" otherwise.
    """
    damping = check_damping(damping)
    _check_m_at(m_at)
    ratio = np.atleast_1d(np.asarray(period_ratio, dtype=float))
    if ratio.size == 0:
        raise InputError("period_ratio", period_ratio, "must hold at least one T/T1")
    fine = np.union1d(ratio, np.arange(ratio.min(), ratio.max(), scan_step))
    sigma, c, q, delta, m = _cubic_terms(coeffs, fine, amplitude_ratio * coeffs.length, damping, m_at)
    a = np.full((fine.size, len(BRANCHES)), np.nan + 0j)
    stable = np.zeros((fine.size, len(BRANCHES)), dtype=bool)
    previous: dict[int, complex] = {}
    for i in range(fine.size):
        if not np.isfinite(m[i]):  # exactly at 2 sigma = sigma2 the cubic does not exist
            previous = {}
            continue
        if q[i] == 0.0:
            roots, cmu = np.zeros(1, dtype=complex), np.full(1, c[i])
        else:
            roots, cmu = _roots_one(c[i], q[i], delta[i], m[i])
        st = [k * (3 * k - 2 * c[i]) + delta[i] ** 2 > 0 for k in cmu]
        labels = _label_point(list(roots), st, c[i], m[i], previous)
        previous = {}
        for r, s_, j in zip(roots, st, labels):
            a[i, j], stable[i, j] = r, s_
            previous[j] = r
    pick = np.searchsorted(fine, ratio)
    return SecularBranches(ratio, a[pick], stable[pick], m[pick], damping, m_at)


def _fold_function(coeffs, amplitude, damping, m_at):
    """Discriminant of the cubic in u = |a|^2 over m^2, and c m, at period ratios (vectorised).

    Three positive roots (an S-curve) exist iff g > 0 and c m < 0 (Descartes' rule of signs);
    g = 0 at a double root (a fold). Dividing by m^2 removes the spurious zero where m = 0.
    """

    def g(ratio):
        _, c, q, delta, m = _cubic_terms(coeffs, ratio, amplitude, damping, m_at)
        value = (-4 * delta**2 * (c * c + delta**2) ** 2 - 4 * m * c * q * q * (c * c + 9 * delta**2)
                 - 27 * m * m * q**4)
        return value, c * m

    return g


def fold_period_ratios(coeffs: ModalCoefficients, amplitude_ratio: float, damping: float = 0.0,
                       m_at: str = "forcing", lo: float = 0.8, hi: float = 1.24, n_scan: int = 8801) -> np.ndarray:
    """T/T1 of the folds (turning and jump points) in [lo, hi], sorted.

    The number of branches (1 or 3) is scanned on ``n_scan`` points; each change bracketed by a
    sign change of the discriminant is refined with Brent's method (a branch escaping to infinity
    where m crosses 0 is not a fold and is not returned).
    """
    damping = check_damping(damping)
    _check_m_at(m_at)
    grid = np.linspace(lo, hi, n_scan)
    g = _fold_function(coeffs, amplitude_ratio * coeffs.length, damping, m_at)
    value, cm = g(grid)
    three = (value > 0) & (cm < 0)
    folds = []
    for i in np.nonzero(np.diff(three.astype(int)))[0]:
        if value[i] * value[i + 1] < 0:
            folds.append(brentq(lambda r: float(g(r)[0]), grid[i], grid[i + 1], xtol=1e-12))
    return np.array(folds)


def _harmonic_solve(rhs: np.ndarray, sigma: np.ndarray, sigma_n: float, damping: float) -> np.ndarray:
    """Steady response (rfft coefficients) of beta'' + 2 xi sigma_n beta' + sigma_n^2 beta = rhs(theta)."""
    spec = np.fft.rfft(rhs, axis=-1)
    j = np.arange(spec.shape[-1])
    w = j * sigma[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):  # exact resonance: inf, flagged by validity
        return spec / (sigma_n**2 - w**2 + 2j * damping * sigma_n * w)


def _derivatives(spec: np.ndarray, sigma: np.ndarray, n: int):
    """Signal, first and second time derivatives from rfft coefficients (theta = sigma t)."""
    iw = 1j * np.arange(spec.shape[-1]) * sigma[:, None]
    return (np.fft.irfft(spec, n, axis=-1), np.fft.irfft(iw * spec, n, axis=-1),
            np.fft.irfft(iw * iw * spec, n, axis=-1))


def branch_eta_extrema(coeffs: ModalCoefficients, amplitude_ratio: float, period_ratio, a, probe_x,
                       damping: float = 0.0, n_theta: int = 128):
    """Max and min over one period of eta at the probes, and max |beta1| (m), for branches ``a``.

    ``period_ratio`` and ``a`` (complex beta1 fundamentals, m) have the same shape (N,); NaN
    entries give NaN. Modes 1..3 follow docs/theory.md 4.4 (beta2 and beta3 from their equations,
    beta1's higher harmonics in one pass); modes 4..coeffs.n_modes are linear. Returns
    (eta_max (N, n_probes), eta_min (N, n_probes), beta1_max (N,)).
    """
    d = coeffs.d
    sig_n = coeffs.sigma
    A = amplitude_ratio * coeffs.length
    ratio = np.asarray(period_ratio, dtype=float).ravel()
    a = np.asarray(a, dtype=complex).ravel()
    sigma = sig_n[0] / ratio
    theta = 2 * math.pi * np.arange(n_theta) / n_theta
    phase = np.exp(1j * theta)[None, :]
    b1 = np.real(a[:, None] * phase)
    v1 = sigma[:, None] * np.real(1j * a[:, None] * phase)
    acc1 = -sigma[:, None] ** 2 * b1
    xdd = -A * sigma[:, None] ** 2 * np.cos(theta)[None, :]
    b2, v2, acc2 = _derivatives(_harmonic_solve(-d[3] * acc1 * b1 - d[4] * v1 * v1, sigma, sig_n[1], damping),
                                sigma, n_theta)
    rhs3 = (coeffs.P[2] * xdd - d[5] * acc1 * b2 - d[6] * acc1 * b1**2 - d[7] * v1 * v1 * b1
            - d[8] * acc2 * b1 - d[9] * v1 * v2)
    b3 = np.fft.irfft(_harmonic_solve(rhs3, sigma, sig_n[2], damping), n_theta, axis=-1)
    rhs1 = (coeffs.P[0] * xdd - d[0] * (acc1 * b2 + v1 * v2) - d[1] * (acc1 * b1**2 + v1 * v1 * b1)
            - d[2] * acc2 * b1)
    spec1 = _harmonic_solve(rhs1, sigma, sig_n[0], damping)
    spec1[:, 1] = np.fft.rfft(b1, axis=-1)[:, 1]
    b1 = np.fft.irfft(spec1, n_theta, axis=-1)
    beta = np.stack([b1, b2, b3], axis=1)
    if coeffs.n_modes > 3:
        s, P = sig_n[3:], coeffs.P[3:]
        with np.errstate(divide="ignore", invalid="ignore"):
            B = P * A * sigma[:, None] ** 2 / (sigma[:, None] ** 2 - s**2 - 2j * damping * s * sigma[:, None])
        lin = np.real(B[:, :, None] * phase[:, None, :])
        beta = np.concatenate([beta, lin], axis=1)
    shapes = mode_shapes(coeffs.n_modes, probe_x, coeffs.length)
    eta = np.einsum("pn,knt->kpt", shapes, beta) / coeffs.length
    return eta.max(axis=-1), eta.min(axis=-1), np.abs(b1).max(axis=-1)
