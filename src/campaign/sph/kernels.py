"""Wendland C2 kernel in 2D (docs/solver.md 2), as small inlined numba functions.

W(r, h) = alpha (1 - q/2)^4 (2q + 1) for q = r/h <= 2, alpha = 7 / (4 pi h^2) (1/m^2);
dW/dr = -(5 alpha / h) q (1 - q/2)^3 (1/m^3). The support radius is R = 2h.
``grad_factor`` returns (dW/dr)/r so that grad_i W_ij = grad_factor * (r_i - r_j).
``line_kernel`` is W integrated along a vertical line, w1(xi) = int W(sqrt(xi^2 + eta^2)) d eta
(1/m), tabulated once (``LINE_KERNEL_TABLE``): the column-volume probe's filter (probes.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["wendland_alpha", "kernel_w", "kernel_dwdr", "grad_factor", "kernel_w_and_factor", "kernel_w_vec",
           "line_kernel_table", "LINE_KERNEL_TABLE", "line_kernel"]


@njit(cache=True, inline="always")
def wendland_alpha(h):
    """Normalisation alpha_D = 7 / (4 pi h^2) (1/m^2)."""
    return 7.0 / (4.0 * math.pi * h * h)


@njit(cache=True, inline="always")
def kernel_w(r, h):
    """W(r, h) (1/m^2); zero beyond r = 2h."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return 7.0 / (4.0 * math.pi * h * h) * t2 * t2 * (2.0 * q + 1.0)


@njit(cache=True, inline="always")
def kernel_dwdr(r, h):
    """dW/dr (1/m^3); zero beyond r = 2h."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -35.0 / (4.0 * math.pi * h * h * h) * q * t * t * t


@njit(cache=True, inline="always")
def grad_factor(r, h):
    """(dW/dr) / r (1/m^4), finite at r -> 0: -(35 / (4 pi h^4)) (1 - q/2)^3."""
    q = r / h
    if q >= 2.0:
        return 0.0
    t = 1.0 - 0.5 * q
    return -35.0 / (4.0 * math.pi * h * h * h * h) * t * t * t


@njit(cache=True, inline="always")
def kernel_w_and_factor(r, h):
    """(W, (dW/dr)/r) sharing one evaluation of (1 - q/2): the fused form the sweeps use."""
    q = r / h
    if q >= 2.0:
        return 0.0, 0.0
    t = 1.0 - 0.5 * q
    t3 = t * t * t
    a = 7.0 / (4.0 * math.pi * h * h)
    return a * t3 * t * (2.0 * q + 1.0), -5.0 * a / (h * h) * t3


@njit(cache=True)
def kernel_w_vec(r, h):
    """W for an array of distances (tests and probes)."""
    out = r.copy()
    for k in range(r.size):
        out.flat[k] = kernel_w(r.flat[k], h)
    return out


def line_kernel_table(n: int = 4097, nodes: int = 64) -> np.ndarray:
    """h w1(s h) at s = xi/h = 0, 2/(n-1), ..., 2 (dimensionless): the kernel integrated along a
    line at distance xi, by Gauss-Legendre quadrature (``nodes`` points) over the chord
    |eta| <= sqrt(4 - s^2) h. int w1 d xi = 1 (checked in the tests to 1e-12)."""
    t_nodes, weights = np.polynomial.legendre.leggauss(nodes)
    s = np.linspace(0.0, 2.0, n)
    out = np.zeros(n)
    for k in range(n - 1):  # the last node, s = 2, is the edge of the support: 0
        half = math.sqrt(4.0 - s[k] * s[k])
        t = 0.5 * half * (t_nodes + 1.0)
        q = np.sqrt(s[k] * s[k] + t * t)
        f = (1.0 - 0.5 * q) ** 4 * (2.0 * q + 1.0)
        out[k] = 2.0 * 0.5 * half * float(np.sum(weights * f))
    return 7.0 / (4.0 * math.pi) * out


LINE_KERNEL_TABLE = line_kernel_table()
"""``line_kernel_table()``: 4097 nodes, so linear interpolation errs by about 1e-7 of w1(0)."""


@njit(cache=True, inline="always")
def line_kernel(xi, h, table):
    """w1(xi) = int W(sqrt(xi^2 + eta^2), h) d eta (1/m), interpolated in ``table``; 0 for |xi| >= 2h."""
    s = abs(xi) / h
    if s >= 2.0:
        return 0.0
    pos = s * (table.size - 1) / 2.0
    k = int(pos)
    frac = pos - k
    return ((1.0 - frac) * table[k] + frac * table[k + 1]) / h
