"""Continuity equation terms (docs/solver.md 4.1, 4.2), per pair i-j with j a fluid or ghost neighbour.

Notation: d = r_j - r_i (m), F = (dW/dr)/r (1/m^4), grad_i W_ij = -F d, V_j = m_j/rho_j (m^2).
drho_i/dt = -rho_i sum (uh_j - uh_i).grad_i W V_j + sum (rho_j du_j + rho_i du_i).grad_i W V_j + D_i
with uh = u + du (shifted transport velocity). Rates in kg/m^3/s.
"""

from __future__ import annotations

from numba import njit

__all__ = [
    "mass_pair",
    "ql_mass_pair",
    "diffusion_molteni_pair",
    "diffusion_antuono_pair",
    "harmonic_mean",
]


@njit(cache=True, inline="always")
def mass_pair(rho_i, uhx_ji, uhy_ji, gx, gy, vol_j):
    """-rho_i (uh_j - uh_i).grad_i W V_j: the divergence of the transport velocity."""
    return -rho_i * (uhx_ji * gx + uhy_ji * gy) * vol_j


@njit(cache=True, inline="always")
def ql_mass_pair(rho_i, rho_j, dux_i, duy_i, dux_j, duy_j, gx, gy, vol_j):
    """(rho_j du_j + rho_i du_i).grad_i W V_j: the quasi-Lagrangian flux div(rho du)."""
    return ((rho_j * dux_j + rho_i * dux_i) * gx + (rho_j * duy_j + rho_i * duy_i) * gy) * vol_j


@njit(cache=True, inline="always")
def diffusion_molteni_pair(rho_i, rho_j, f, vol_j):
    """psi^MC_ij.grad_i W V_j = 2 (rho_j - rho_i) (d.grad_i W)/|d|^2 V_j = -2 (rho_j - rho_i) F V_j.

    Multiplied by delta h c0 (m^2/s) it is the Molteni-Colagrossi diffusion (a Laplacian of rho).
    """
    return -2.0 * (rho_j - rho_i) * f * vol_j


@njit(cache=True, inline="always")
def diffusion_antuono_pair(rho_i, rho_j, grx_i, gry_i, grx_j, gry_j, dx, dy, f, vol_j):
    """psi_ij.grad_i W V_j with the renormalised-gradient correction (Antuono et al. 2010):

    psi_ij = 2 [(rho_j - rho_i) - (<grad rho>_i + <grad rho>_j).d / 2] d / |d|^2. The correction makes
    the term vanish for a linear (hydrostatic) density field.
    """
    jump = (rho_j - rho_i) - 0.5 * ((grx_i + grx_j) * dx + (gry_i + gry_j) * dy)
    return -2.0 * jump * f * vol_j


@njit(cache=True, inline="always")
def harmonic_mean(a, b):
    """2ab/(a+b), 0 when either is 0: the pairwise dynamic diffusion coefficient delta_ij."""
    s = a + b
    if s <= 0.0:
        return 0.0
    return 2.0 * a * b / s
