"""Tank-frame body force and the ghost pressure it implies (docs/solver.md 1, 7.1).

In the frame moving with the tank the walls are at rest and the fluid feels
f(t) = (-x''(t), -g) (m/s^2), x'' the sway acceleration. A mirror ghost at r_g of fluid particle f
carries the hydrostatic-plus-inertial extension of the pressure (dp = rho f.dr, so dp/dn = rho f.n
at the wall). With the linear equation of state p = c0^2 (rho - rho0) this integrates exactly to
rho_g = rho_f exp(f.(r_g - r_f) / c0^2), p_g = c0^2 (rho_g - rho0); to first order
p_g = p_f + rho_f f.(r_g - r_f) (docs/solver.md 7.1). The exact form keeps the compressible
hydrostatic state rho = rho0 exp(g (h_s - y) / c0^2) of the initial lattice in discrete balance.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from numba import njit

from campaign.scene import Scene

__all__ = ["BodyForce", "ghost_density"]


class BodyForce:
    """f(t) for a scene: ``BodyForce(scene)(t) -> (fx, fy)``.

    ``tank_acceleration`` replaces the scene's sway acceleration x''(t) (m/s^2) when given (a steady
    lateral acceleration, for instance). The last few times' values are kept: a step asks for the
    force at the same three stage times from its evaluations, its energy budget and its frame
    work (nine calls of the scene's vectorised sway per RK4 step, 4.5 % of a step at N = 10).
    """

    CACHE_SIZE = 4
    """Times remembered (an RK4 step has three distinct stage times)."""

    def __init__(self, scene: Scene, tank_acceleration: Callable[[float], float] | None = None):
        self._accel = tank_acceleration or (lambda t: float(scene.tank_acceleration(t)))
        self.gravity = scene.gravity
        self._recent: dict[float, tuple[float, float]] = {}

    def __call__(self, t: float) -> tuple[float, float]:
        value = self._recent.get(t)
        if value is None:
            if len(self._recent) >= self.CACHE_SIZE:
                self._recent.clear()
            value = self._recent[t] = (-float(self._accel(t)), -self.gravity)
        return value


@njit(cache=True, inline="always")
def ghost_density(rho_f, fx, fy, dxg, dyg, c0):
    """rho_g = rho_f exp((fx dxg + fy dyg) / c0^2) (kg/m^3), (dxg, dyg) = r_g - r_f (m)."""
    return rho_f * math.exp((fx * dxg + fy * dyg) / (c0 * c0))
