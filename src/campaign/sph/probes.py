"""Wave probes: where the free surface is along a vertical line at each probe x (m).

Two methods (``SPHSettings.probe_method``):

- ``surface_heights``: kernel-sum ("colour") threshold (docs/solver.md 9), below.
- ``column_heights``: the column volume, level(x_p) = sum_j V_j w1(x_p - x_j) over the fluid and
  the side-wall mirror ghosts, w1 the kernel integrated along the vertical (kernels.line_kernel).
  It is the SPH estimate of the fluid volume per unit width above x_p, so it does not depend on how
  the particles are stacked in the column: it reads the volume that continuity conserves.
  On a square lattice it errs by at most 5e-4 of the depth (the lattice sum of w1 at h = 2 dr,
  depending on where x_p falls between columns).

The threshold method:

C(x_p, y) = sum_j W(|(x_p, y) - r_j|, h) V_j over fluid particles AND mirror ghosts (so a probe
2 dr from a wall sees a full kernel support). The surface is the highest y where C crosses the
threshold (0.5: the top row + dr/2 on a flat lattice) from above: sampled downwards from above
the highest particle near the line every ``step`` (m), then bisected to 1e-6 dr.
The probe reads eta = (y_surface - h) / L (dimensionless).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from campaign.sph.kernels import kernel_w, line_kernel

__all__ = ["colour", "surface_heights", "column_heights"]


@njit(cache=True)
def colour(px, py, X, Y, VOL, h):
    """C(px, py) = sum W V over the points X, Y (m) with volumes VOL (m^2)."""
    c = 0.0
    r2max = 4.0 * h * h
    for j in range(X.size):
        dx = X[j] - px
        dy = Y[j] - py
        r2 = dx * dx + dy * dy
        if r2 < r2max:
            c += kernel_w(np.sqrt(r2), h) * VOL[j]
    return c


@njit(cache=True)
def surface_heights(probe_x, X, Y, VOL, h, threshold, step, tol):
    """Surface height y (m) at each probe x (m); 0 where the column holds no fluid."""
    out = np.zeros(probe_x.size)
    support = 2.0 * h
    for k in range(probe_x.size):
        px = probe_x[k]
        sel = np.abs(X - px) < support
        xs = X[sel]
        ys = Y[sel]
        vs = VOL[sel]
        if xs.size == 0:
            continue
        top = ys.max() + support
        bottom = ys.min() - support
        y_hi = top
        found = False
        y = top
        while y > bottom:
            if colour(px, y, xs, ys, vs, h) >= threshold:
                found = True
                break
            y_hi = y
            y -= step
        if not found:
            continue
        lo = y
        hi = y_hi
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if colour(px, mid, xs, ys, vs, h) >= threshold:
                lo = mid
            else:
                hi = mid
        out[k] = 0.5 * (lo + hi)
    return out


@njit(cache=True)
def column_heights(probe_x, X, VOL, h, table):
    """Column-volume level (m) at each probe x (m): sum V_j w1(x_p - x_j) over the points X (m) with
    volumes VOL (m^2), which must be the fluid plus the mirror ghosts of the side walls only (a
    bottom or roof mirror would count the column twice)."""
    out = np.zeros(probe_x.size)
    for k in range(probe_x.size):
        px = probe_x[k]
        level = 0.0
        for j in range(X.size):
            level += line_kernel(X[j] - px, h, table) * VOL[j]
        out[k] = level
    return out
