"""Wave probes: kernel-sum ("colour") threshold along a vertical line (sph-method.md 9, method A).

C(x_p, y) = sum_j W(|(x_p, y) - r_j|, h) V_j over fluid particles AND mirror ghosts (so a probe
2 dr from a wall sees a full kernel support). The surface is the highest y where C crosses the
threshold (0.5: the top row + dr/2 on a flat lattice) from above: sampled downwards from above
the highest particle near the line every ``step`` (m), then bisected to 1e-6 dr.
The probe reads eta = (y_surface - h) / L (dimensionless).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from campaign.sph.kernels import kernel_w

__all__ = ["colour", "surface_heights"]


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
