"""Free-surface detection (Marrone et al. 2010; docs/solver.md 6).

lambda_i = smallest eigenvalue of M_i = sum (r_j - r_i) (x) grad_i W V_j (ghosts included; M is
symmetric for a radial kernel). lambda <= 0.2: free surface; lambda > 0.75: interior; in between
the scan ("umbrella") test decides: with the outward normal n_i = -L_i sum grad_i W V_j / |...|,
T = r_i + h_s n_i and tau = n_i turned by 90 degrees, particle i is NOT on the surface when some
neighbour j has |r_ji| >= sqrt(2) h_s and |r_j - T| < h_s, or |r_ji| < sqrt(2) h_s and
|n.(r_j - T)| + |tau.(r_j - T)| < h_s. h_s = R/3 (an interpretation for Wendland C2 with R = 2h,
verified on a flat lattice: exactly one row is flagged).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["LAMBDA_SURFACE", "LAMBDA_INTERIOR", "min_eigenvalue_sym", "inverse_2x2", "scan_covers"]

LAMBDA_SURFACE = 0.2
"""At or below: free surface without the scan test."""

LAMBDA_INTERIOR = 0.75
"""Above: interior without the scan test."""


@njit(cache=True, inline="always")
def min_eigenvalue_sym(mxx, mxy, myy):
    """Smallest eigenvalue of the symmetric 2x2 matrix [[mxx, mxy], [mxy, myy]]."""
    half_tr = 0.5 * (mxx + myy)
    diff = 0.5 * (mxx - myy)
    return half_tr - math.sqrt(diff * diff + mxy * mxy)


@njit(cache=True, inline="always")
def inverse_2x2(mxx, mxy, myx, myy):
    """Inverse of a 2x2 matrix; the identity when it is (nearly) singular (isolated particles)."""
    det = mxx * myy - mxy * myx
    if abs(det) < 1e-6:
        return 1.0, 0.0, 0.0, 1.0
    inv = 1.0 / det
    return myy * inv, -mxy * inv, -myx * inv, mxx * inv


@njit(cache=True, inline="always")
def scan_covers(dx, dy, nx, ny, hs):
    """True when the neighbour at d = r_j - r_i lies in the scan region of i (so i is not surface)."""
    r = math.sqrt(dx * dx + dy * dy)
    tx = dx - hs * nx
    ty = dy - hs * ny
    if r >= math.sqrt(2.0) * hs:
        return tx * tx + ty * ty < hs * hs
    return abs(nx * tx + ny * ty) + abs(-ny * tx + nx * ty) < hs
