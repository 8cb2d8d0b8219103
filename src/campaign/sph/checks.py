"""Failure detection after each step (issue 3, "Failing loudly"), as one numba scan.

Codes: 0 ok, 1 NaN or infinite value, 2 particle outside the tank, 3 density outside
[0.7, 1.3] rho0. The solver turns a non-zero code into campaign.errors.SolverDivergence with the
particle index; the time-step and compressibility checks are done by the solver itself.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["REASONS", "DENSITY_BOUNDS", "particle_code", "scan_state"]

DENSITY_BOUNDS = (0.7, 1.3)
"""Allowed rho / rho0."""

REASONS = {1: "NaN or infinite value", 2: "particle outside the tank", 3: "density outside [0.7, 1.3] rho0"}


@njit(cache=True, inline="always")
def particle_code(x, y, u, v, rho, length, height, rho0):
    """Failure code of one particle (0 ok, else a key of REASONS), tested in the order of REASONS;
    the CPU scan and the CUDA backend's per-step check (sph.cuda.kernels) share it."""
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(u) and math.isfinite(v) and math.isfinite(rho)):
        return 1
    if x < 0.0 or x > length or y < 0.0 or y > height:
        return 2
    ratio = rho / rho0
    if ratio < 0.7 or ratio > 1.3:
        return 3
    return 0


@njit(cache=True)
def scan_state(x, y, u, v, rho, length, height, rho0):
    """(code, first offending particle index, max |u|, max |rho/rho0 - 1|)."""
    umax = 0.0
    dmax = 0.0
    for i in range(x.size):
        code = particle_code(x[i], y[i], u[i], v[i], rho[i], length, height, rho0)
        if code:
            return code, i, umax, dmax
        s = u[i] * u[i] + v[i] * v[i]
        if s > umax:
            umax = s
        d = abs(rho[i] / rho0 - 1.0)
        if d > dmax:
            dmax = d
    return 0, -1, math.sqrt(umax), dmax
