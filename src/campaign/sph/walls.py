"""Mirror ghost particles for the rectangular tank (docs/solver.md 7.1).

Walls at x = 0 (left), x = L (right), y = 0 (bottom) and y = H (roof), at rest in the tank frame.
Every fluid particle within ``reach`` of a wall gets its mirror image across that wall, and across
both walls near a corner (three ghosts there). A ghost is described by its parent index and its
mirror codes (mx: 0 none, 1 left, 2 right; my: 0 none, 1 bottom, 2 roof); its fields follow from
the parent's at every evaluation: position mirrored; free-slip velocity (normal component reversed)
for divergence, diffusion, shifting and free-surface detection; no-slip velocity -u for viscosity
and the velocity gradient; pressure corrected by the body force (terms.forcing.ghost_pressure),
density from the equation of state, the parent's mass. The ghost set is rebuilt with the neighbour
lists (a Verlet skin is added to ``reach``).

Wall crossings (``reflect_crossings``): the mirror wall is a symmetry line of the extended field,
and nothing but the pressure of a particle's own ghost holds the particle inside. That pair's
Wendland gradient peaks at the lattice distance (2 x dr/2 = h/2) and vanishes as the particle
reaches the wall, so a particle pushed at a wall by its fluid neighbours (a run-up tip, the
contact line) can drift through it at 0.05-0.1 m/s with p > 0 (A/L = 0.05, T/T1 = 0.5 at N = 10;
A/L = 0.01, T/T1 = 0.55 at N = 20 without vicinity shifting). Reflecting its position and its
normal velocity swaps the particle with its ghost: the same extended field, mass and kinetic
energy kept (docs/solver.md 7.1).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from campaign.sph.terms.forcing import ghost_density

__all__ = ["build_ghosts", "ghost_position", "fill_extended", "reflect_crossings", "REFLECT_DEPTH"]

REFLECT_DEPTH = 0.5
"""Deepest crossing (units of dr) that is reflected; a particle farther beyond a wall after one step
has not drifted through it but been thrown (a blown-up run), and stops the run as outside the tank."""


@njit(cache=True)
def build_ghosts(x, y, length, height, reach):
    """Ghost list (parent int64, mx int8, my int8) for the fluid positions ``x, y`` (m)."""
    n = x.size
    count = 0
    for i in range(n):
        nxm = (1 if x[i] < reach else 0) + (1 if x[i] > length - reach else 0)
        nym = (1 if y[i] < reach else 0) + (1 if y[i] > height - reach else 0)
        count += nxm + nym + nxm * nym
    parent = np.empty(count, np.int64)
    mx = np.empty(count, np.int8)
    my = np.empty(count, np.int8)
    k = 0
    for i in range(n):
        xs = (1, 2)
        for cx in xs:
            near_x = (cx == 1 and x[i] < reach) or (cx == 2 and x[i] > length - reach)
            if near_x:
                parent[k] = i
                mx[k] = cx
                my[k] = 0
                k += 1
        for cy in xs:
            near_y = (cy == 1 and y[i] < reach) or (cy == 2 and y[i] > height - reach)
            if near_y:
                parent[k] = i
                mx[k] = 0
                my[k] = cy
                k += 1
                for cx in xs:
                    near_x = (cx == 1 and x[i] < reach) or (cx == 2 and x[i] > length - reach)
                    if near_x:
                        parent[k] = i
                        mx[k] = cx
                        my[k] = cy
                        k += 1
    return parent, mx, my


@njit(cache=True, inline="always")
def ghost_position(xf, yf, mx, my, length, height):
    """Mirror image of (xf, yf) across the walls coded by mx, my."""
    xg = xf
    yg = yf
    if mx == 1:
        xg = -xf
    elif mx == 2:
        xg = 2.0 * length - xf
    if my == 1:
        yg = -yf
    elif my == 2:
        yg = 2.0 * height - yf
    return xg, yg


@njit(cache=True)
def fill_extended(x, y, u, v, rho, mass, parent, mx, my, length, height, fx, fy, c0, rho0,
                  X, Y, U, V, UN, VN, RHO, P, VOL):
    """Fill the fluid-then-ghost arrays of one evaluation (sizes n + n_ghosts).

    U, V: free-slip velocities; UN, VN: no-slip velocities (equal to U, V for fluid particles);
    RHO, P (Pa): the parent's extended by the body force for ghosts; VOL = m / rho (m^2) for fluid,
    the parent's for ghosts.
    """
    n = x.size
    c2 = c0 * c0
    for i in range(n):
        X[i] = x[i]
        Y[i] = y[i]
        U[i] = u[i]
        V[i] = v[i]
        UN[i] = u[i]
        VN[i] = v[i]
        RHO[i] = rho[i]
        P[i] = c2 * (rho[i] - rho0)
        VOL[i] = mass[i] / rho[i]
    for k in range(parent.size):
        i = parent[k]
        g = n + k
        xg, yg = ghost_position(x[i], y[i], mx[k], my[k], length, height)
        X[g] = xg
        Y[g] = yg
        U[g] = -u[i] if mx[k] != 0 else u[i]
        V[g] = -v[i] if my[k] != 0 else v[i]
        UN[g] = -u[i]
        VN[g] = -v[i]
        rg = ghost_density(rho[i], fx, fy, xg - x[i], yg - y[i], c0)
        RHO[g] = rg
        P[g] = c2 * (rg - rho0)
        VOL[g] = VOL[i]


@njit(cache=True, inline="always")
def _mirror_back(pos, vel, wall_end, depth):
    """(pos, vel, mirrored?) of one coordinate against the walls at 0 and ``wall_end`` (m): a
    position beyond a wall by at most ``depth`` is mirrored inside and its velocity reversed."""
    if -depth <= pos < 0.0:
        return -pos, -vel, True
    if wall_end < pos <= wall_end + depth:
        return 2.0 * wall_end - pos, -vel, True
    return pos, vel, False


@njit(cache=True)
def reflect_crossings(x, y, u, v, length, height, depth, flipped):
    """Mirror back, in place, every particle beyond a wall by at most ``depth`` (m): its position
    and its velocity normal to that wall (m/s). ``flipped`` (int8, per particle) gets 1 where x was
    mirrored, 2 where y was, 3 for both; returns the number of reflections. Particles deeper than
    ``depth`` are left where they are (the failure scan reports them)."""
    count = 0
    for i in range(x.size):
        x[i], u[i], fx = _mirror_back(x[i], u[i], length, depth)
        y[i], v[i], fy = _mirror_back(y[i], v[i], height, depth)
        flipped[i] = (1 if fx else 0) | (2 if fy else 0)
        if fx or fy:
            count += 1
    return count
