"""Particle shifting (docs/solver.md 5): Sun et al. 2019 law with the free-surface rule.

du_i = -C_sh sum [1 + R_t (W_ij / W(dr))^n_t] grad_i W V_j, C_sh = 2h U_max (m^2/s), clipped to
|du| <= clip U_max. Free surface (Marrone lambda, flag from the scan test): lambda < 0.4 -> du = 0;
0.4 <= lambda <= 0.75 or flagged (the free-surface band) -> by the band rule, ``BAND_TANGENTIAL``:
the tangential part only (I - n n) du (Sun 2019), or ``BAND_NONE``: du = 0; otherwise unchanged.
The balanced law then removes the net sum(m du) from the particles no rule touched (``balance``).
The flow law scales C_sh and the clip by min(max|u|, U_max) / U_max (``flow_speed_ratio``).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["LAW_CODES", "LAW_OFF", "LAW_SUN2019", "LAW_BALANCED", "LAW_FLOW", "SHIFT_ZERO_LAMBDA",
           "SHIFT_PROJECT_LAMBDA", "BAND_OFF", "BAND_TANGENTIAL", "BAND_NONE", "RULE_CODES", "shift_weight",
           "in_band", "shift_rule", "band_rule", "balance", "tangential", "flow_speed_ratio", "speed_ratio"]

LAW_OFF, LAW_SUN2019, LAW_BALANCED, LAW_FLOW = 0, 1, 2, 3
"""Shifting laws (settings.SHIFTING_LAWS): none, Sun 2019, Sun 2019 balanced (``balance``), and
Sun 2019 with its velocity scale read from the flow (``flow_speed_ratio``)."""

LAW_CODES = {"none": LAW_OFF, "sun2019": LAW_SUN2019, "sun2019_balanced": LAW_BALANCED, "sun2019_flow": LAW_FLOW}
"""Law name -> code."""

SHIFT_ZERO_LAMBDA = 0.4
"""lambda below which a particle is not shifted at all (splash, isolated)."""

SHIFT_PROJECT_LAMBDA = 0.75
"""lambda up to which a particle is in the free-surface band."""

BAND_OFF, BAND_TANGENTIAL, BAND_NONE = 0, 1, 2
"""Free-surface band rules: no rule (free_surface_projection off), keep the tangential part,
no shift at all."""

RULE_CODES = {"full": BAND_OFF, "tangential": BAND_TANGENTIAL, "none": BAND_NONE}
"""Rule name (settings.SURFACE_SHIFTING, settings.VICINITY_SHIFTING) -> code; "full" leaves the
shift as it is."""


@njit(cache=True, inline="always")
def shift_weight(w_ij, w_dr, rt, nt):
    """1 + R_t (W_ij / W(dr))^n_t: the anti-clustering weight of one pair (integer n_t >= 1)."""
    t = w_ij / w_dr
    p = t
    for _ in range(nt - 1):
        p *= t
    return 1.0 + rt * p


@njit(cache=True, inline="always")
def in_band(lam, free_surface):
    """Whether a particle of Marrone lambda ``lam`` (flagged ``free_surface``) is in the
    free-surface band, where the band rule replaces its shift (lambda < 0.4 included: no shift)."""
    return lam <= SHIFT_PROJECT_LAMBDA or free_surface


@njit(cache=True, inline="always")
def shift_rule(dux, duy, clip_speed, lam, free_surface, nx, ny, band):
    """Clip, then apply the free-surface rule with band rule ``band`` (BAND_*); returns the
    shifting velocity (m/s)."""
    mag = math.sqrt(dux * dux + duy * duy)
    if mag > clip_speed and mag > 0.0:
        s = clip_speed / mag
        dux *= s
        duy *= s
    if band == BAND_OFF or not in_band(lam, free_surface):
        return dux, duy
    if lam < SHIFT_ZERO_LAMBDA:
        return 0.0, 0.0
    return band_rule(dux, duy, nx, ny, band)


@njit(cache=True, inline="always")
def band_rule(dux, duy, nx, ny, band):
    """The shift (m/s) of a particle in the free-surface band (or its vicinity) by rule ``band``."""
    if band == BAND_NONE:
        return 0.0, 0.0
    return tangential(dux, duy, nx, ny)


@njit(cache=True)
def balance(dux, duy, mass, free):
    """Subtract from the freely shifted particles (``free`` = 1) the shift's mass-weighted net,
    sum(m du) / sum_free(m), so that sum(m du) = 0 over all fluid particles (in place).

    Why: with fixed particle masses a shift carries mass; the free-surface band and its vicinity
    shift less than the bulk (or not at all, normal to the surface) and the walls do not shift, so
    the bulk's shift has a net. In still water that net lifts the column's centre of mass (and its
    potential energy) with no force doing work: docs/stability.md. The
    correction is uniform over the free particles: of the order of the band's imbalance over the
    fluid's mass, far below the shift itself.
    """
    sx = 0.0
    sy = 0.0
    ms = 0.0
    for i in range(dux.size):
        sx += mass[i] * dux[i]
        sy += mass[i] * duy[i]
        if free[i] != 0:
            ms += mass[i]
    if ms <= 0.0:
        return
    cx = sx / ms
    cy = sy / ms
    for i in range(dux.size):
        if free[i] != 0:
            dux[i] -= cx
            duy[i] -= cy


@njit(cache=True, inline="always")
def tangential(dux, duy, nx, ny):
    """(I - n n) du: the part of the shift along the surface of unit normal n (m/s)."""
    dn = dux * nx + duy * ny
    return dux - dn * nx, duy - dn * ny


@njit(cache=True)
def flow_speed_ratio(u, v, u_scale):
    """min(max_i |u_i|, U_max) / U_max over the fluid velocities ``u``, ``v`` (m/s): the factor by
    which the flow law scales the a-priori C_sh = 2h U_max and the clip (dimensionless, 0 ... 1).

    Why: Sun et al. 2019 write C_sh = Ma (2h) c0 with Ma = U_max / c0 the flow's Mach number.
    With the a-priori U_max (2 m/s by default, the c0 rule's) the shift in still water or in the
    linear scene (max|u| 0.02-0.07 m/s at T/T1 = 1.5, A/L = 0.01) is 30 to 80 times the flow law's, and it lifts
    the column (docs/stability.md). Read from the flow, the shift shrinks with
    the motion; capped at U_max it is never stronger than the a-priori law.
    """
    m2 = 0.0
    for i in range(u.size):
        s2 = u[i] * u[i] + v[i] * v[i]
        if s2 > m2:
            m2 = s2
    return speed_ratio(m2, u_scale)


@njit(cache=True, inline="always")
def speed_ratio(max_speed2, u_scale):
    """min(sqrt(max_speed2), U_max) / U_max from the largest squared speed (m^2/s^2): the flow law's
    factor once the maximum is known (the CUDA backend reduces it on the device)."""
    return min(math.sqrt(max_speed2), u_scale) / u_scale
