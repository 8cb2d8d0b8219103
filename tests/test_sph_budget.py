"""The term-resolved energy budget (campaign.sph.budget, docs/solver.md 14): the terms are the rates
the solver integrates, the reversible pressure exchange cancels, and over a closed case (free decay
of mode 1) the change of E_k + E_p + E_c is the sum of the terms' work up to a small remainder."""

import numpy as np
import pytest

from campaign.analysis.energy import window_budget
from campaign.errors import InputError
from campaign.scene import Scene, Sway, Tank
from campaign.sph import Simulation, SPHSettings
from campaign.sph.budget import (BUDGET_TERMS, C_WALL_DIVERGENCE, M_EDDY, M_PRESSURE, M_WALL_EDDY,
                                 N_MOMENTUM_TERMS, raw_power)
from campaign.sph.model import Model
from campaign.sph.neighbours import NeighbourLists
from campaign.sph.rates import Rates
from campaign.sph.state import lattice
from campaign.sph.sweeps import MODE_ALL, evaluate

pytestmark = pytest.mark.usefixtures("one_numba_thread")

STILL = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.265))


def evaluate_with_budget(model, x, y, u, v, rho, mass, fx=0.0, fy=-9.81):
    """One full evaluation (fresh lists, no skin) with the budget's term arrays."""
    nl = NeighbourLists(1.0, 1.0, model.support, 0.0)
    nl.rebuild(x, y)
    out = Rates.empty(x.size, budget=True)
    evaluate(x, y, u, v, rho, mass, nl.parent, nl.mx, nl.my, nl.start, nl.nbr, fx, fy, model.prm, model.sw, MODE_ALL,
             out.dx, out.dy, out.du, out.dv, out.drho, out.lam, out.surface, out.acc2, out.numax, out.nudmax, out.dm,
             out.tu, out.tv, out.trho)
    return out


def moving_lattice(settings, seed=3):
    """The lattice of ``settings`` with a smooth sloshing-like velocity, jittered positions and
    densities (every term active: shifting, LES, diffusion, ghosts), and its evaluation with the
    budget's term arrays."""
    model = Model.build(STILL, settings)
    st = lattice(model, 1000.0)
    rng = np.random.default_rng(seed)
    x = st.x + 0.05 * model.dr * rng.standard_normal(st.x.size)
    y = st.y + 0.05 * model.dr * rng.standard_normal(st.x.size)
    x = np.clip(x, 0.3 * model.dr, 1.0 - 0.3 * model.dr)
    y = np.clip(y, 0.3 * model.dr, None)
    u = 0.3 * np.sin(np.pi * x) * np.cosh(np.pi * y) / np.cosh(np.pi * 0.35)
    v = -0.3 * np.cos(np.pi * x) * np.sinh(np.pi * y) / np.cosh(np.pi * 0.35)
    rho = st.rho * (1.0 + 1e-3 * rng.standard_normal(st.x.size))
    out = evaluate_with_budget(model, x, y, u, v, rho, st.mass)
    return model, st.mass, (x, y, u, v, rho), out


@pytest.mark.parametrize("changes", [{}, {"integrator": "verlet", "density_diffusion": "antuono"},
                                     {"artificial_viscosity": 0.02, "les": False, "shifting": "sun2019_flow"},
                                     {"les_wall_stress": "laminar"}])
def test_terms_add_up_to_the_rates_the_solver_integrates(changes):
    """sum of the momentum rows + f = du/dt and sum of the continuity rows = drho/dt, particle by
    particle, to round-off (1e-12 of the largest term)."""
    settings = SPHSettings.preset("reference", resolution=8, **changes)
    _, _, _, out = moving_lattice(settings)
    scale_u = np.abs(out.tu).max()
    scale_rho = np.abs(out.trho).max()
    assert scale_u > 0 and scale_rho > 0
    np.testing.assert_allclose(out.tu.sum(axis=0) - 0.0, out.du, rtol=0, atol=1e-12 * scale_u)
    np.testing.assert_allclose(out.tv.sum(axis=0) - 9.81, out.dv, rtol=0, atol=1e-12 * scale_u)
    np.testing.assert_allclose(out.trho.sum(axis=0), out.drho, rtol=0, atol=1e-12 * scale_rho)


def test_the_pressure_exchange_over_fluid_pairs_is_reversible():
    """The pressure force's power and the compressible energy the divergence of u stores cancel
    over fluid pairs (antisymmetric kernel gradient, V = m/rho): their sum is round-off against
    either (1e-9), while the ghost pairs' pressure work is not (it is the wall's term)."""
    settings = SPHSettings.preset("reference", resolution=8)
    model, mass, (x, y, u, v, rho), out = moving_lattice(settings)
    raw = raw_power(out, mass, u, v, rho, model.sound_speed, 1000.0, 9.81, 0.0)
    force = raw[M_PRESSURE]
    assert abs(force) > 1e-3
    assert abs(force + raw[N_MOMENTUM_TERMS + 0]) < 1e-9 * abs(force)
    wall = raw[1] + raw[N_MOMENTUM_TERMS + C_WALL_DIVERGENCE]
    assert abs(wall) > 1e-6 * abs(force)


def test_laminar_wall_stress_leaves_the_eddy_viscosity_out_of_the_ghost_pairs_only():
    ghost = moving_lattice(SPHSettings.preset("reference", resolution=8))[3]
    laminar = moving_lattice(SPHSettings.preset("reference", resolution=8, les_wall_stress="laminar"))[3]
    assert np.abs(ghost.tu[M_WALL_EDDY]).max() > 0
    # the eddy parts come by difference from the full viscous sums: zero to round-off
    assert np.abs(laminar.tu[M_WALL_EDDY]).max() < 1e-12 * np.abs(ghost.tu[M_WALL_EDDY]).max()
    np.testing.assert_allclose(laminar.tu[M_EDDY], ghost.tu[M_EDDY], rtol=0,
                               atol=1e-12 * np.abs(ghost.tu[M_EDDY]).max())


def free_decay(resolution, duration, **changes):
    """Mode 1 released from eta = 0.05 cos(pi x / L) in a still tank, with the budget."""
    sim = Simulation(STILL, SPHSettings.preset("reference", resolution=resolution, **changes), 0.05,
                     initial_elevation=lambda x: 0.05 * np.cos(np.pi * x))
    sim.advance(duration)
    return sim.diagnostics()


@pytest.mark.parametrize("resolution, changes", [(8, {}), (12, {}), (8, {"integrator": "verlet"})])
def test_free_decay_budget_closes(resolution, changes):
    """Over 0.6 s of free decay E(t) - E(0) = sum of the terms' work + remainder with |remainder|
    below 1 % of the energy lost (measured: 2.6e-5 at N = 10 and 2.0e-4 at N = 20 with RK4 over
    2.6 s at a = 0.1 m); dissipative terms take energy out, the frame (no sway) feeds none. With
    RK4 every stage pairs the pressure force and the divergence at one state, so their exchange
    cancels to round-off; Verlet's kicks and drift see different states, so it does not (-0.17 J/m
    of -0.89 here): that term then is the scheme's own, and the budget still closes."""
    d = free_decay(resolution, 0.6, **changes)
    assert set(BUDGET_TERMS) == {k[len("energy_"):] for k in d if k.startswith("energy_")}
    b = window_budget(d, 0.0, 0.6)
    assert b.energy_change < 0
    assert abs(b.remainder) < 0.01 * abs(b.energy_change)
    assert b.work["frame"] == 0.0
    assert b.work["eddy_viscosity"] < 0 and b.work["laminar_viscosity"] < 0 and b.work["wall_eddy_viscosity"] < 0
    if "integrator" not in changes:
        assert abs(b.work["pressure"]) < 1e-9 * abs(b.energy_change)
    shares = b.shares()
    assert sum(v for k, v in shares.items() if k != "frame") == pytest.approx(-1.0, abs=1e-9)


def test_forced_run_budget_closes_and_the_frame_feeds_it():
    """A swayed tank: the frame's work (the stage quadrature) is what comes in, and the budget
    still closes (remainder below 1 % of the frame's work over the first period)."""
    scene = Scene.from_ratios(0.01, 1.044)
    sim = Simulation(scene, SPHSettings.preset("reference", resolution=8), scene.sway.period / 20)
    sim.advance(scene.sway.period)
    b = window_budget(sim.diagnostics(), 0.0, scene.sway.period)
    assert b.frame_work > 0
    assert abs(b.remainder) < 0.01 * b.frame_work


def test_a_run_without_the_budget_has_none_to_read():
    sim = Simulation(STILL, SPHSettings.preset("reference", resolution=6), 0.05, energy_budget=False)
    sim.advance(0.1)
    d = sim.diagnostics()
    assert np.isnan(d["energy_frame"]).all()
    with pytest.raises(InputError, match="energy budget"):
        window_budget(d, 0.0, 0.1)
    with pytest.raises(InputError, match="no energy_"):
        window_budget({"time": d["time"]}, 0.0, 0.1)
    with pytest.raises(InputError, match="window"):
        window_budget(d, 0.1, 0.0)
