"""Adaptive time step (sph-method.md 8.2): dt = min(dt_acoustic, dt_force, dt_viscous).

dt_acoustic = C_a l / (c0 + max|u|), dt_force = C_f sqrt(l / max|a|), dt_viscous = C_v l^2 / nu_max,
with l the length scale of the settings (kernel support R by default, where the reference study's
0.6, 0.3 and 0.031 apply) and nu_max the largest diffusivity (physical + eddy viscosity, the
density diffusion coefficient, the artificial viscosity). Times in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["TimeStepBound", "time_step_bound"]


@dataclass(frozen=True)
class TimeStepBound:
    """The three bounds (s) and the one that is active."""

    acoustic: float
    force: float
    viscous: float

    @property
    def dt(self) -> float:
        return min(self.acoustic, self.force, self.viscous)

    @property
    def limiting(self) -> str:
        d = self.dt
        return "acoustic" if d == self.acoustic else ("force" if d == self.force else "viscous")


def time_step_bound(length_scale: float, sound_speed: float, max_speed: float, max_acceleration: float,
                    max_diffusivity: float, cfl_acoustic: float, cfl_force: float, cfl_viscous: float) -> TimeStepBound:
    """Bounds for the current state; speeds in m/s, acceleration in m/s^2, diffusivity in m^2/s."""
    acoustic = cfl_acoustic * length_scale / (sound_speed + max_speed)
    force = cfl_force * math.sqrt(length_scale / max_acceleration) if max_acceleration > 0.0 else math.inf
    viscous = cfl_viscous * length_scale**2 / max_diffusivity if max_diffusivity > 0.0 else math.inf
    return TimeStepBound(acoustic, force, viscous)
