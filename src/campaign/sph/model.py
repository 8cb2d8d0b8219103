"""Derived numerical constants of one run: lattice, kernel sizes, sound speed, packed parameters.

From the scene (tank, gravity) and the settings: dr = h_fill / N (m), nx = round(L/dr) columns of
width L/nx, N rows of height dr; smoothing length h = (h/dr) dr, support R = 2h; c0 from the
weakly compressible rule c0 = factor * max(U_max, sqrt(g h_fill)) unless given; the time-step
length scale (R or h); the packed ``prm``/``sw`` arrays the numba sweeps read.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from campaign.scene import Scene
from campaign.sph import sweeps
from campaign.sph.kernels import kernel_w
from campaign.sph.settings import SPHSettings
from campaign.sph.terms.shifting import BAND_OFF, LAW_CODES, RULE_CODES

__all__ = ["Model", "sound_speed"]


def sound_speed(settings: SPHSettings, gravity: float, fill_depth: float) -> float:
    """c0 (m/s): ``settings.sound_speed`` if given, else the weakly compressible rule
    factor * max(U_max, sqrt(g h_fill)) (g in m/s^2, h_fill in m)."""
    return settings.sound_speed or settings.sound_speed_factor * max(settings.velocity_scale,
                                                                     math.sqrt(gravity * fill_depth))


@dataclass(frozen=True)
class Model:
    """Numbers derived once per run (SI units)."""

    dr: float
    nx: int
    ny: int
    dx: float
    dy: float
    h: float
    support: float
    sound_speed: float
    dt_length: float
    length: float
    height: float
    fill_depth: float
    gravity: float
    prm: np.ndarray
    sw: np.ndarray

    @classmethod
    def build(cls, scene: Scene, settings: SPHSettings) -> "Model":
        tank = scene.tank
        dr = tank.fill_depth / settings.resolution
        nx = max(int(round(tank.length / dr)), 2)
        h = settings.smoothing_ratio * dr
        support = 2.0 * h
        c0 = sound_speed(settings, scene.gravity, tank.fill_depth)
        prm = np.zeros(sweeps.N_PRM)
        prm[sweeps.P_H] = h
        prm[sweeps.P_R] = support
        prm[sweeps.P_RHO0] = settings.density
        prm[sweeps.P_C0] = c0
        prm[sweeps.P_NU] = settings.viscosity
        prm[sweeps.P_DELTA] = settings.delta
        prm[sweeps.P_CDELTA] = settings.c_delta
        prm[sweeps.P_CS] = settings.smagorinsky
        prm[sweeps.P_VDA] = settings.van_driest_a
        prm[sweeps.P_FILTER] = settings.filter_length_ratio * support
        prm[sweeps.P_ALPHA] = settings.artificial_viscosity
        prm[sweeps.P_RT] = settings.shifting_rt
        prm[sweeps.P_WDR] = kernel_w(dr, h)
        prm[sweeps.P_CSH] = 2.0 * h * settings.velocity_scale
        prm[sweeps.P_CLIP] = settings.shifting_clip * settings.velocity_scale
        prm[sweeps.P_LENGTH] = tank.length
        prm[sweeps.P_HEIGHT] = tank.height
        prm[sweeps.P_HS] = support / 3.0
        prm[sweeps.P_NUDCAP] = settings.c_delta_cap * h * c0
        prm[sweeps.P_USCALE] = settings.velocity_scale
        sw = np.zeros(sweeps.N_SW, np.int64)
        sw[sweeps.S_DIFF] = sweeps.DIFFUSION_CODES[settings.density_diffusion]
        sw[sweeps.S_LES] = int(settings.les)
        sw[sweeps.S_VD] = int(settings.van_driest)
        sw[sweeps.S_LWS] = int(settings.les_wall_strain == "free_slip")
        sw[sweeps.S_LWX] = int(settings.les_wall_stress == "laminar")
        sw[sweeps.S_TIC] = int(settings.tensile_correction)
        sw[sweeps.S_SHIFT] = LAW_CODES[settings.shifting]
        sw[sweeps.S_QL] = int(settings.quasi_lagrangian and settings.shifting != "none")
        sw[sweeps.S_MF] = int(settings.mass_flux and sw[sweeps.S_QL] != 0)
        sw[sweeps.S_FSP] = RULE_CODES[settings.surface_shifting] if settings.free_surface_projection else BAND_OFF
        sw[sweeps.S_VP] = RULE_CODES[settings.vicinity_shifting]
        sw[sweeps.S_NT] = settings.shifting_nt
        return cls(
            dr=dr,
            nx=nx,
            ny=settings.resolution,
            dx=tank.length / nx,
            dy=dr,
            h=h,
            support=support,
            sound_speed=c0,
            dt_length=support if settings.dt_length == "support" else h,
            length=tank.length,
            height=tank.height,
            fill_depth=tank.fill_depth,
            gravity=scene.gravity,
            prm=prm,
            sw=sw,
        )
