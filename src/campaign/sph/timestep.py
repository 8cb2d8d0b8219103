"""Adaptive time step (docs/solver.md 8.2): dt = min(dt_acoustic, dt_force, dt_viscous, dt_diffusion).

dt_acoustic = C_a l / (c0 + max|u|), dt_force = C_f sqrt(l / max|a|), dt_viscous = C_v l^2 / nu_max,
dt_diffusion = C_d l^2 / nu_delta_max, with l the length scale of the settings (kernel support R by
default, where the reference study's 0.6, 0.3 and 0.031 apply). nu_max is the momentum
diffusivity (physical + eddy viscosity, or the artificial one): the reference study's viscous
bound, eq. (5) of its method section, is written with mu_i alone. nu_delta_max is the density
diffusivity of the continuity equation (delta h c0, or the dynamic delta_ij of delta-LES-SPH),
which the reference study leaves out; it gets its own coefficient C_d because its stability limit
is a property of the SPH Laplacian and the integrator (``laplacian_stability_coefficient``), not
of the viscous model. Times in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from campaign.sph.kernels import grad_factor

__all__ = ["TimeStepBound", "time_step_bound", "laplacian_spectral_radius", "laplacian_stability_coefficient"]


@dataclass(frozen=True)
class TimeStepBound:
    """The four bounds (s) and the one that is active."""

    acoustic: float
    force: float
    viscous: float
    diffusion: float

    @property
    def dt(self) -> float:
        return min(self.acoustic, self.force, self.viscous, self.diffusion)

    @property
    def limiting(self) -> str:
        d = self.dt
        for name in ("acoustic", "force", "viscous"):
            if d == getattr(self, name):
                return name
        return "diffusion"


def time_step_bound(length_scale: float, sound_speed: float, max_speed: float, max_acceleration: float,
                    max_viscosity: float, max_density_diffusivity: float, cfl_acoustic: float, cfl_force: float,
                    cfl_viscous: float, cfl_diffusion: float) -> TimeStepBound:
    """Bounds for the current state; speeds in m/s, acceleration in m/s^2, diffusivities in m^2/s."""
    acoustic = cfl_acoustic * length_scale / (sound_speed + max_speed)
    force = cfl_force * math.sqrt(length_scale / max_acceleration) if max_acceleration > 0.0 else math.inf
    viscous = cfl_viscous * length_scale**2 / max_viscosity if max_viscosity > 0.0 else math.inf
    diffusion = cfl_diffusion * length_scale**2 / max_density_diffusivity if max_density_diffusivity > 0.0 else math.inf
    return TimeStepBound(acoustic, force, viscous, diffusion)


def laplacian_spectral_radius(smoothing_ratio: float) -> float:
    """Largest |eigenvalue| times h^2 of the SPH Laplacian 2 sum_j (f_j - f_i) (-W'(r)/r) V_j.

    On an infinite square lattice of spacing dr with h = smoothing_ratio dr and the Wendland C2
    kernel, a Fourier mode exp(i k.x) is an eigenvector with eigenvalue
    -2 sum_j (1 - cos k.r_j) (-W'(r_j)/r_j) dr^2; the largest magnitude is at k dr = (pi, pi)
    (the checkerboard mode), which is what is summed here. For h/dr = 2 it is 6.806 / h^2.
    """
    h = float(smoothing_ratio)
    reach = int(math.ceil(2.0 * h)) + 1
    i, j = np.meshgrid(np.arange(-reach, reach + 1), np.arange(-reach, reach + 1))
    x = i.ravel().astype(float)
    y = j.ravel().astype(float)
    r = np.hypot(x, y)
    keep = (r > 0.0) & (r < 2.0 * h)
    weight = -np.array([grad_factor(float(rk), h) for rk in r[keep]])  # -W'(r)/r of the solver's kernel, dr = 1
    radius = 2.0 * np.sum((1.0 - np.cos(math.pi * (x[keep] + y[keep]))) * weight)
    return float(radius * h * h)


def laplacian_stability_coefficient(smoothing_ratio: float, stability_interval: float, length: str = "support") -> float:
    """Largest C with dt = C l^2 / nu stable for du/dt = nu (SPH Laplacian) u on the lattice.

    ``stability_interval``: how far the integrator's stability region reaches along the negative
    real axis (RK4: 2.785, forward Euler and the 2-stage schemes: 2). ``length``: "support"
    (l = R = 2h) or "smoothing" (l = h). RK4 at h/dr = 2: 0.102 in R^2 (0.409 in h^2), so the
    reference study's 0.031 R^2 keeps a factor 3.3 from the limit.
    """
    c = stability_interval / laplacian_spectral_radius(smoothing_ratio)
    return c / 4.0 if length == "support" else c
