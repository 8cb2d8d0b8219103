"""Failure detection after each step (issue 3, "Failing loudly"), as one numba scan.

Codes: 0 ok, 1 NaN or infinite value, 2 particle outside the tank, 3 density outside
[0.7, 1.3] rho0. The solver turns a non-zero code into campaign.errors.SolverDivergence with the
particle index; the time-step and compressibility checks are done by the solver itself.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["REASONS", "DENSITY_BOUNDS", "scan_state"]

DENSITY_BOUNDS = (0.7, 1.3)
"""Allowed rho / rho0."""

REASONS = {1: "NaN or infinite value", 2: "particle outside the tank", 3: "density outside [0.7, 1.3] rho0"}


@njit(cache=True)
def scan_state(x, y, u, v, rho, length, height, rho0):
    """(code, first offending particle index, max |u|, max |rho/rho0 - 1|)."""
    umax = 0.0
    dmax = 0.0
    for i in range(x.size):
        if not (math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(u[i])
                and math.isfinite(v[i]) and math.isfinite(rho[i])):
            return 1, i, umax, dmax
        if x[i] < 0.0 or x[i] > length or y[i] < 0.0 or y[i] > height:
            return 2, i, umax, dmax
        ratio = rho[i] / rho0
        if ratio < 0.7 or ratio > 1.3:
            return 3, i, umax, dmax
        s = u[i] * u[i] + v[i] * v[i]
        if s > umax:
            umax = s
        d = abs(ratio - 1.0)
        if d > dmax:
            dmax = d
    return 0, -1, math.sqrt(umax), dmax
