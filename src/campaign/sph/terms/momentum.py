"""Momentum equation terms (docs/solver.md 4.3), per pair i-j; accelerations in m/s^2.

du_i/dt = -(1/rho_i) sum F^p_ij grad_i W V_j + f(t) + (1/rho_i) sum K mu_ij pi_ij grad_i W V_j
          + (rho0/rho_i) [sum (u_j (du_j.grad W) + u_i (du_i.grad W)) V_j - u_i sum (du_j - du_i).grad W V_j]

K convention (tested on a lattice): K = 2(n+2) = 8 multiplies ONE mean viscosity
mu_ij = mu + rho0 (nu_T,i + nu_T,j)/2. This equals the reference study's K sum (mu_i + mu_j) with
K = n + 2; with K = 2(n+2) on the sum the viscosity would be doubled. 8 sum pi_ij grad W V_j
approximates lap(u) + 2 grad(div u).
"""

from __future__ import annotations

from numba import njit

__all__ = ["VISCOUS_K", "pressure_pair", "viscous_pair", "ql_momentum_pair"]

VISCOUS_K = 8.0
"""K = 2(n+2) for n = 2 space dimensions, applied to the mean pair viscosity."""


@njit(cache=True, inline="always")
def pressure_pair(p_i, p_j, tensile_correction):
    """F^p_ij (Pa): p_j + p_i, or p_j - p_i where p_i < 0 with the tensile switch (Sun et al. 2018)."""
    if tensile_correction and p_i < 0.0:
        return p_j - p_i
    return p_j + p_i


@njit(cache=True, inline="always")
def viscous_pair(kmu_ij, ux_ji, uy_ji, dx, dy, r2):
    """K mu_ij pi_ij with pi_ij = (u_j - u_i).(r_j - r_i)/|r_j - r_i|^2 (Pa s / m... times grad W V_j)."""
    return kmu_ij * (ux_ji * dx + uy_ji * dy) / r2


@njit(cache=True, inline="always")
def ql_momentum_pair(ux_i, uy_i, ux_j, uy_j, dux_i, duy_i, dux_j, duy_j, gx, gy, vol_j):
    """Quasi-Lagrangian pair term (both components, before the factor rho0/rho_i):

    (u_j (du_j.grad W) + u_i (du_i.grad W)) V_j - u_i ((du_j - du_i).grad W) V_j.
    """
    dj = dux_j * gx + duy_j * gy
    di = dux_i * gx + duy_i * gy
    return (ux_j * dj + ux_i * di - ux_i * (dj - di)) * vol_j, (uy_j * dj + uy_i * di - uy_i * (dj - di)) * vol_j
