"""Every registered integrator against an exact solution: convergence order on an oscillator.

The mock system has the solver's interface (rates, choose_dt): x' = u, u' = -omega^2 x per
particle and rho' = -u, so rho + x is invariant; the order follows from the error ratio at dt and
dt/2.
"""

import math

import numpy as np
import pytest

from campaign.sph.integrators import INTEGRATORS
from campaign.sph.rates import Rates

OMEGA = 2.0


class Oscillator:
    """x' = u, u' = -omega^2 x per particle (both directions), rho' = -u."""

    def __init__(self, dt):
        self.dt = dt

    def rates(self, state, t, mode=0):
        x, y, u, v, rho = state
        r = Rates.empty(x.size)
        r.dx[:] = u
        r.dy[:] = v
        r.du[:] = -OMEGA**2 * x
        r.dv[:] = -OMEGA**2 * y
        r.drho[:] = -u  # rho + x stays constant
        return r

    def choose_dt(self, rates, state):
        return self.dt


def run(name, dt, t_end=2.0):
    integ = INTEGRATORS[name]()
    system = Oscillator(dt)
    state = (np.array([1.0]), np.array([0.0]), np.array([0.0]), np.array([OMEGA]), np.array([5.0]))
    t = 0.0
    for _ in range(int(round(t_end / dt))):
        state, used, _, _, _ = integ.step(system, state, t)
        t += used
    exact = (math.cos(OMEGA * t), math.sin(OMEGA * t), -OMEGA * math.sin(OMEGA * t), OMEGA * math.cos(OMEGA * t))
    err = max(abs(state[k][0] - exact[k]) for k in range(4))
    return err, state[4][0] + state[0][0]


@pytest.mark.parametrize("name, order", [("rk4", 4), ("verlet", 2)])
def test_convergence_order(name, order):
    assert set(INTEGRATORS) == {"rk4", "verlet"}
    e1, _ = run(name, 0.02)
    e2, _ = run(name, 0.01)
    assert math.log2(e1 / e2) == pytest.approx(order, abs=0.3)


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_density_follows_the_rates(name):
    _, invariant = run(name, 0.01)
    assert invariant == pytest.approx(6.0, abs=1e-4)


def test_verlet_is_stable_below_omega_dt_2_and_rk4_below_2p8():
    """Acoustic stability limits on the imaginary axis (docs/solver.md 8.1): omega dt < 2 for the
    symplectic Verlet, 2 sqrt 2 for RK4; just above them the solution grows."""
    def amplitude(name, z):
        integ = INTEGRATORS[name]()
        system = Oscillator(z / OMEGA)
        state = (np.array([1.0]), np.array([0.0]), np.array([0.0]), np.array([0.0]), np.array([0.0]))
        for _ in range(300):
            state, _, _, _, _ = integ.step(system, state, 0.0)
        return abs(state[0][0]) + abs(state[2][0]) / OMEGA

    assert amplitude("verlet", 1.95) < 3.0 and amplitude("verlet", 2.05) > 1e3
    assert amplitude("rk4", 2.75) < 3.0 and amplitude("rk4", 2.9) > 1e3


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_mirroring_a_particle_mid_run_mirrors_the_rest_of_its_path(name):
    """The oscillator is odd in x: a run whose particle 0 is mirrored in x (state and carried
    rates, integrator.mirror) after 7 steps continues as the exact mirror image of the unmirrored
    run, which needs the carried rates mirrored too (Verlet's first-same-as-last acceleration)."""
    system = Oscillator(0.05)
    start = (np.array([1.0, 0.3]), np.array([0.2, -0.1]), np.array([0.1, 0.4]), np.array([OMEGA, 0.0]),
             np.array([5.0, 5.0]))
    plain, mirrored = INTEGRATORS[name](), INTEGRATORS[name]()
    a = tuple(s.copy() for s in start)
    b = tuple(s.copy() for s in start)
    t = 0.0
    for k in range(20):
        if k == 7:
            b[0][0], b[2][0] = -b[0][0], -b[2][0]
            mirrored.mirror(np.array([1, 0], np.int8))
        a, dt, _, _, _ = plain.step(system, a, t)
        b, _, _, _, _ = mirrored.step(system, b, t)
        t += dt
    assert b[0][0] == -a[0][0] and b[2][0] == -a[2][0]
    assert b[1][0] == a[1][0] and b[3][0] == a[3][0]
    for k in range(4):
        assert b[k][1] == a[k][1]


class MassOscillator(Oscillator):
    """The oscillator whose masses change at dm/dt = -u, so that m + x is invariant."""

    def rates(self, state, t, mode=0):
        r = super().rates(state, t, mode)
        r.dm[:] = -state[2]
        return r


@pytest.mark.parametrize("name", sorted(INTEGRATORS))
def test_the_step_mass_rate_has_the_weights_of_the_positions(name):
    """The mass rate a step returns advances the masses as the scheme advances x (RK4's stage
    weights, Verlet's drift rate): with dm/dt = -dx/dt, m + x keeps its start value."""
    integ = INTEGRATORS[name]()
    system = MassOscillator(0.01)
    state = (np.array([1.0]), np.array([0.0]), np.array([0.0]), np.array([OMEGA]), np.array([5.0]))
    mass = np.array([3.0])
    t = 0.0
    for _ in range(200):
        state, dt, _, mass_rate, _ = integ.step(system, state, t)
        mass = mass + dt * mass_rate
        t += dt
    assert abs(state[0][0] - 1.0) > 0.1  # it moved
    assert mass[0] + state[0][0] == pytest.approx(4.0, abs=1e-12)
