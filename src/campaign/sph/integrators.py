"""Time integrators, in a registry (``INTEGRATORS``: name -> class) that the settings validate against.

An integrator advances the state (x, y, u, v, rho) by one step through ``system.rates(state, t)``
(one right-hand-side evaluation, returning a Rates object; an optional mode asks for the
continuity or the momentum part only) and ``system.choose_dt(rates, state)`` (the adaptive step
from the rates and state at the start of the step). ``extra_state``/``restore`` carry whatever
the scheme keeps between steps, so a restart continues bit for bit; ``permute(order)`` reorders it
when the solver re-sorts the particles in memory (``sort_interval``).

With the energy budget on (sph.budget), ``step`` also integrates the terms' powers over the step
with the scheme's own quadrature: ``system.power(rates, u, v, rho, t, momentum, continuity)`` is
the raw power vector of one evaluation at the velocities and densities the quadrature pairs it
with, and the step returns its integral (J/m), or None without the budget.

- ``rk4``: classical 4-stage Runge-Kutta (the reference study's scheme), 4 evaluations per step.
- ``verlet``: kick-drift-kick Stoermer-Verlet, partitioned between velocity and (position, density),
  2 evaluations per step: u_half = u + dt/2 a(n); (x, rho) advance with the rates at
  (x_n, u_half, rho_n); a(n+1) at (x_n+1, u_half, rho_n+1) closes the step and opens the next one
  (first same as last). It is symplectic for the acoustic system, stable up to omega dt < 2.
"""

from __future__ import annotations

import numpy as np

from campaign.sph.rates import Rates
from campaign.sph.sweeps import MODE_CONTINUITY, MODE_MOMENTUM

__all__ = ["INTEGRATORS", "RK4", "Verlet"]


def _axpy(state, rates, scale):
    return (
        state[0] + scale * rates.dx,
        state[1] + scale * rates.dy,
        state[2] + scale * rates.du,
        state[3] + scale * rates.dv,
        state[4] + scale * rates.drho,
    )


class RK4:
    """Classical fourth-order Runge-Kutta."""

    name = "rk4"
    evaluations_per_step = 4
    description = "classical 4-stage Runge-Kutta (reference)"

    def step(self, system, state, t):
        """Advance ``state`` (tuple of 5 arrays) from ``t``; returns (new state, dt, rates at t,
        the step's mass rate dm/dt: the stages' with RK4's weights, the budget's integral over the
        step: each stage's power at its own state, with RK4's weights)."""
        k1 = system.rates(state, t)
        dt = system.choose_dt(k1, state)
        s2 = _axpy(state, k1, 0.5 * dt)
        k2 = system.rates(s2, t + 0.5 * dt)
        s3 = _axpy(state, k2, 0.5 * dt)
        k3 = system.rates(s3, t + 0.5 * dt)
        s4 = _axpy(state, k3, dt)
        k4 = system.rates(s4, t + dt)
        w = dt / 6.0
        new = tuple(
            s + w * (getattr(k1, f) + 2.0 * getattr(k2, f) + 2.0 * getattr(k3, f) + getattr(k4, f))
            for s, f in zip(state, ("dx", "dy", "du", "dv", "drho"))
        )
        mass_rate = (k1.dm + 2.0 * k2.dm + 2.0 * k3.dm + k4.dm) / 6.0
        energy = None
        if k1.has_budget:
            stages = ((k1, state, t, 1.0), (k2, s2, t + 0.5 * dt, 2.0), (k3, s3, t + 0.5 * dt, 2.0),
                      (k4, s4, t + dt, 1.0))
            energy = w * sum(weight * system.power(k, st[2], st[3], st[4], tk) for k, st, tk, weight in stages)
        return new, dt, k1, mass_rate, energy

    def extra_state(self) -> dict:
        return {}

    def restore(self, extra: dict) -> None:
        pass

    def permute(self, order) -> None:
        """Nothing carries over between RK4 steps."""

    def mirror(self, flipped) -> None:
        """Nothing carries over between RK4 steps."""


class Verlet:
    """Kick-drift-kick Stoermer-Verlet with a first-same-as-last acceleration."""

    name = "verlet"
    evaluations_per_step = 2
    description = "2-stage kick-drift-kick Stoermer-Verlet (symplectic, FSAL)"

    def __init__(self):
        self._last = None

    def step(self, system, state, t):
        x, y, u, v, rho = state
        if self._last is None:
            self._last = system.rates(state, t)
        a = self._last
        dt = system.choose_dt(a, state)
        uh = u + 0.5 * dt * a.du
        vh = v + 0.5 * dt * a.dv
        mid = system.rates((x, y, uh, vh, rho), t + 0.5 * dt, MODE_CONTINUITY)
        x1 = x + dt * mid.dx
        y1 = y + dt * mid.dy
        rho1 = rho + dt * mid.drho
        end = system.rates((x1, y1, uh, vh, rho1), t + dt, MODE_MOMENTUM)
        self._last = end
        energy = None
        if a.has_budget and end.has_budget:
            # both kicks' powers at u_half (|u1|^2 - |u0|^2 = dt u_half.(a0 + a1) + O(dt^2) exactly
            # so); the drift's continuity at the mean density (midpoint rule for e(rho))
            kicks = (system.power(a, uh, vh, rho, t, continuity=False)
                     + system.power(end, uh, vh, rho1, t + dt, continuity=False))
            drift = system.power(mid, uh, vh, 0.5 * (rho + rho1), t + 0.5 * dt, momentum=False)
            energy = dt * (0.5 * kicks + drift)
        return (x1, y1, uh + 0.5 * dt * end.du, vh + 0.5 * dt * end.dv, rho1), dt, a, mid.dm, energy

    def extra_state(self) -> dict:
        if self._last is None:
            return {}
        return {f"verlet_{k}": np.array(val, copy=True) for k, val in self._last.as_dict().items()}

    def restore(self, extra: dict) -> None:
        keys = {k[len("verlet_"):]: val for k, val in extra.items() if k.startswith("verlet_")}
        self._last = Rates.from_dict(keys) if keys else None

    def permute(self, order) -> None:
        """Reorder the carried end-of-step rates with the particles (``order``: index permutation)."""
        if self._last is not None:
            self._last = self._last.permuted(order)

    def mirror(self, flipped) -> None:
        """Mirror the carried rates of particles reflected at a wall (``flipped``: 1 x, 2 y, 3 both)."""
        if self._last is not None:
            self._last = self._last.mirrored(flipped)


INTEGRATORS = {cls.name: cls for cls in (RK4, Verlet)}
"""Integrator registry: name -> class (``evaluations_per_step``, ``description``)."""
