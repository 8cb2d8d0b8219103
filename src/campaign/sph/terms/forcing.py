"""Tank-frame body force and the ghost pressure it implies (sph-method.md 1, 7.1).

In the frame moving with the tank the walls are at rest and the fluid feels
f(t) = (-x''(t), -g) (m/s^2), x'' the sway acceleration. A mirror ghost at r_g of fluid particle f
carries p_g = p_f + rho_f f.(r_g - r_f), the hydrostatic-plus-inertial extension of the pressure
(dp/dn = rho f.n at the wall), and rho_g = rho0 + p_g / c0^2 from the linear equation of state.
"""

from __future__ import annotations

from collections.abc import Callable

from numba import njit

from campaign.scene import Scene

__all__ = ["BodyForce", "ghost_pressure"]


class BodyForce:
    """f(t) for a scene: ``BodyForce(scene)(t) -> (fx, fy)``.

    ``tank_acceleration`` replaces the scene's sway acceleration x''(t) (m/s^2) when given (a steady
    lateral acceleration, for instance).
    """

    def __init__(self, scene: Scene, tank_acceleration: Callable[[float], float] | None = None):
        self._accel = tank_acceleration or (lambda t: float(scene.tank_acceleration(t)))
        self.gravity = scene.gravity

    def __call__(self, t: float) -> tuple[float, float]:
        return -float(self._accel(t)), -self.gravity


@njit(cache=True, inline="always")
def ghost_pressure(p_f, rho_f, fx, fy, dxg, dyg):
    """p_g = p_f + rho_f (fx dxg + fy dyg) (Pa), (dxg, dyg) = r_g - r_f."""
    return p_f + rho_f * (fx * dxg + fy * dyg)
