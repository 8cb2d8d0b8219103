"""Term-resolved mechanical energy budget of an SPH run (docs/solver.md 14).

The fluid's mechanical energy in the tank frame is E = E_k + E_p + E_c: kinetic sum m |u|^2 / 2,
potential sum m g y and compressible sum m e(rho), e(rho) = c0^2 (ln(rho/rho0) + rho0/rho - 1) the
internal energy of the linear equation of state p = c0^2 (rho - rho0), whose derivative is
de/drho = p / rho^2. With fixed masses the discrete equations the solver integrates give

    dE/dt = sum_i m_i u_i . (du_i/dt - f)  +  sum_i m_i (p_i / rho_i^2) drho_i/dt
            + g sum_i m_i (dy_i/dt - v_i)  +  f_x(t) sum_i m_i u_i,

each rate split into the terms of sph.sweeps (``evaluate`` writes every term's acceleration and
density rate per particle when asked to). The momentum and continuity halves of each physical term
are paired (Antuono, Marrone, Colagrossi, Bouscasse 2015, "Energy balance in the delta-SPH
scheme", CMAME 289, derive the same split for delta-SPH):

- ``pressure``: the pressure force's power plus the compressible energy that the divergence of u
  stores, over fluid-fluid pairs. With p_i + p_j in momentum and -rho_i (u_j - u_i).grad W V_j in
  continuity the pair sums cancel exactly (antisymmetric kernel gradient, V = m / rho), so this
  term is round-off: the reversible exchange between kinetic and elastic energy.
- ``wall_pressure``: the same two halves over the pairs with mirror ghosts (the wall's pressure
  does no work in the continuum; here it is what the ghosts' pressure extension leaves).
- ``laminar_viscosity``, ``eddy_viscosity``, ``artificial_viscosity``: the viscous force's power over
  fluid pairs with mu, rho0 nu_T (LES) and the Monaghan-type rho0 alpha h c0 in the pair coefficient.
- ``wall_viscosity``, ``wall_eddy_viscosity``: the same over ghost pairs (no-slip ghosts -u: the
  wall's shear stress; laminar plus artificial, and eddy).
- ``density_diffusion``: sum m p / rho^2 D_i, the compressible energy the diffusive density flux
  adds or removes (Antuono et al. 2015's P_delta).
- ``shifting``: what particle shifting does: the quasi-Lagrangian momentum term's power, the
  compressible energy of the shift's divergence and of the quasi-Lagrangian flux, and the
  potential energy of the transport error g sum m (dy/dt - v) (shifted particles move with u + du).
- ``mass_flux``: with sph mass_flux, the energy the changing masses carry, sum dm (|u|^2/2 + g y + e).
- ``frame``: the tank-frame force's power f_x sum m u (the sway's work on the fluid, the input).

Gravity's power -g sum m v and the potential's rate g sum m v cancel term by term. Each term is
integrated in time with the integrator's own quadrature of its stages (integrators.py), so
E(t) - E(0) = sum of the terms' integrals + remainder, the remainder being the time integration's
truncation error and the wall reflections' potential energy (walls.reflect_crossings); a closed
test (free decay, two resolutions) checks that it is small. Units: W per metre of breadth for
powers, J per metre for their integrals.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "BUDGET_TERMS", "MOMENTUM_TERMS", "CONTINUITY_TERMS", "N_MOMENTUM_TERMS", "N_CONTINUITY_TERMS",
    "N_RAW", "raw_power", "named_powers",
    "M_PRESSURE", "M_WALL_PRESSURE", "M_LAMINAR", "M_WALL_LAMINAR", "M_EDDY", "M_WALL_EDDY",
    "M_ARTIFICIAL", "M_WALL_ARTIFICIAL", "M_SHIFTING",
    "C_DIVERGENCE", "C_WALL_DIVERGENCE", "C_SHIFT_DIVERGENCE", "C_SHIFT_FLUX", "C_DIFFUSION",
]

# per-particle momentum terms (accelerations, m/s^2) that sweeps.evaluate writes
M_PRESSURE, M_WALL_PRESSURE, M_LAMINAR, M_WALL_LAMINAR, M_EDDY, M_WALL_EDDY = 0, 1, 2, 3, 4, 5
M_ARTIFICIAL, M_WALL_ARTIFICIAL, M_SHIFTING = 6, 7, 8
N_MOMENTUM_TERMS = 9
MOMENTUM_TERMS = ("pressure", "wall pressure", "laminar viscosity", "wall laminar viscosity", "eddy viscosity",
                  "wall eddy viscosity", "artificial viscosity", "wall artificial viscosity",
                  "quasi-Lagrangian momentum")
"""What each row of the momentum term arrays holds; their sum plus the body force is du/dt."""

# per-particle continuity terms (density rates, kg/m^3/s)
C_DIVERGENCE, C_WALL_DIVERGENCE, C_SHIFT_DIVERGENCE, C_SHIFT_FLUX, C_DIFFUSION = 0, 1, 2, 3, 4
N_CONTINUITY_TERMS = 5
CONTINUITY_TERMS = ("divergence of u (fluid pairs)", "divergence of u (ghost pairs)", "divergence of the shift",
                    "quasi-Lagrangian flux", "density diffusion")
"""What each row of the continuity term arrays holds; their sum is drho/dt."""

# raw power vector: the momentum rows, the continuity rows, transport, frame
R_TRANSPORT = N_MOMENTUM_TERMS + N_CONTINUITY_TERMS
R_FRAME = R_TRANSPORT + 1
N_RAW = R_FRAME + 1

BUDGET_TERMS = ("pressure", "wall_pressure", "laminar_viscosity", "eddy_viscosity", "artificial_viscosity",
                "wall_viscosity", "wall_eddy_viscosity", "density_diffusion", "shifting", "mass_flux", "frame")
"""Named terms of the budget, in the order ``named_powers`` returns them (module docstring)."""


@njit(cache=True)
def _raw_power(tu, tv, trho, mass, u, v, rho, dy, p_coef, rho0, gravity, fx, momentum, continuity, out):
    """Fill ``out`` (N_RAW) with sum_i m_i u_i . a_k,i per momentum row k (when ``momentum``), sum_i m_i
    p_i / rho_i^2 drho_k,i per continuity row (when ``continuity``, p = p_coef (rho - rho0)), the
    transport power g sum m (dy - v) (with ``continuity``) and the frame power fx sum m u (with
    ``momentum``). Serial sums: the same result on any number of threads."""
    out[:] = 0.0
    n = mass.size
    nm = tu.shape[0]
    nc = trho.shape[0]
    frame = 0.0
    transport = 0.0
    for i in range(n):  # one pass over the particles, every term at once
        mi = mass[i]
        if momentum:
            mu_ = mi * u[i]
            mv_ = mi * v[i]
            for k in range(nm):
                out[k] += mu_ * tu[k, i] + mv_ * tv[k, i]
            frame += mu_
        if continuity:
            w = mi * p_coef * (rho[i] - rho0) / (rho[i] * rho[i])
            for k in range(nc):
                out[N_MOMENTUM_TERMS + k] += w * trho[k, i]
            transport += mi * (dy[i] - v[i])
    if momentum:
        out[R_FRAME] = fx * frame
    if continuity:
        out[R_TRANSPORT] = gravity * transport


def raw_power(rates, mass, u, v, rho, c0: float, rho0: float, gravity: float, fx: float,
              momentum: bool = True, continuity: bool = True) -> np.ndarray:
    """Raw power vector (N_RAW, W/m) of one evaluation's term arrays (``rates.tu, tv, trho``) at the
    velocities ``u, v`` (m/s) and densities ``rho`` the quadrature asks for (integrators.py), with
    the frame force ``fx`` (m/s^2) at that stage's time."""
    out = np.zeros(N_RAW)
    _raw_power(rates.tu, rates.tv, rates.trho, mass, u, v, rho, rates.dy, c0 * c0, rho0, gravity, fx,
               momentum, continuity, out)
    return out


def named_powers(raw: np.ndarray, mass_flux_power: float = 0.0) -> np.ndarray:
    """The BUDGET_TERMS (W/m) from a raw power vector (or its time integral, J/m)."""
    m = raw[:N_MOMENTUM_TERMS]
    c = raw[N_MOMENTUM_TERMS:R_TRANSPORT]
    return np.array([
        m[M_PRESSURE] + c[C_DIVERGENCE],
        m[M_WALL_PRESSURE] + c[C_WALL_DIVERGENCE],
        m[M_LAMINAR],
        m[M_EDDY],
        m[M_ARTIFICIAL],
        m[M_WALL_LAMINAR] + m[M_WALL_ARTIFICIAL],
        m[M_WALL_EDDY],
        c[C_DIFFUSION],
        m[M_SHIFTING] + c[C_SHIFT_DIVERGENCE] + c[C_SHIFT_FLUX] + raw[R_TRANSPORT],
        mass_flux_power,
        raw[R_FRAME],
    ])
