"""Sub-grid (LES) closures of delta-LES-SPH (docs/solver.md 4.2c, 4.3, 4.4); viscosities in m^2/s.

|D| = sqrt(2 D:D) with D = (grad u + grad u^T)/2 (1/s). Smagorinsky: nu_T = (Cs l f_vD)^2 |D| with
Cs = 0.18 and l the filter length (the kernel support). Dynamic density diffusion:
nu_delta = (C_delta l)^2 |D|. van Driest damping f_vD = 1 - exp(-y+/A+), A+ = 26, with the wall
friction velocity estimated from the particle's own tangential velocity over its wall distance
(u_tau^2 = nu |u_t| / y_w, the wall being at rest in the tank frame), so y+ = sqrt(y_w |u_t| / nu).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["strain_rate_norm", "van_driest", "eddy_viscosity"]


@njit(cache=True, inline="always")
def strain_rate_norm(gxx, gxy, gyx, gyy):
    """|D| = sqrt(2 D:D) (1/s) from the velocity gradient components g_ab = du_a/dx_b."""
    dxy = 0.5 * (gxy + gyx)
    return math.sqrt(2.0 * (gxx * gxx + gyy * gyy + 2.0 * dxy * dxy))


@njit(cache=True, inline="always")
def van_driest(wall_distance, tangential_speed, nu, a_plus):
    """f_vD = 1 - exp(-y+/A+) in [0, 1); 1 when nu = 0 (no damping without a viscous sublayer)."""
    if nu <= 0.0:
        return 1.0
    yplus = math.sqrt(wall_distance * abs(tangential_speed) / nu)
    return 1.0 - math.exp(-yplus / a_plus)


@njit(cache=True, inline="always")
def eddy_viscosity(coefficient, length, damping, strain_norm):
    """(C l f)^2 |D| (m^2/s): Smagorinsky (C = Cs, f = f_vD) or dynamic diffusion (C = C_delta, f = 1)."""
    c = coefficient * length * damping
    return c * c * strain_norm
