"""Simulation: hydrostatic tank at rest (coarse N), conservation, restart bit for bit, thread
independence, the failure modes, the start-up choices and the simulate() helper."""

import math
import os
import subprocess
import sys

import numba
import numpy as np
import pytest

from campaign.errors import InputError, SolverDivergence
from campaign.scene import Scene, Sway, Tank
from campaign.sph import Simulation, SPHSettings, simulate
from campaign.sph.neighbours import strip_order

N = 10


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def rest_scene():
    return Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))


N_HYDRO = 20


def _hydrostatic_run(t_end: float):
    """The reference model at rest at N = 20 until ``t_end`` (s), pressure errors against
    rho0 g (h - y) / (rho0 g h) sampled every 5 ms over the last 0.5 s, on one numba thread (a
    module fixture runs before the function-scoped one_numba_thread), the thread count restored."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        sim = Simulation(rest_scene(), SPHSettings.preset("reference", resolution=N_HYDRO), 0.005)
        start = sim.particles()
        errors = []
        for t in np.arange(t_end - 0.495, t_end + 1e-9, 0.005):
            sim.advance(t)
            p = sim.particles()
            errors.append((p["p"] - 1000.0 * 9.81 * (0.35 - p["y"])) / (1000.0 * 9.81 * 0.35))
    finally:
        numba.set_num_threads(before)
    return sim, start, np.array(errors)


@pytest.fixture(scope="module")
def hydrostatic():
    """Reference model at rest, N = 20, 1 s (> 20 h/c0 = 0.35 s); pressure sampled every 5 ms."""
    return _hydrostatic_run(1.0)


def test_hydrostatic_pressure_level_and_drift(hydrostatic):
    """The short version of docs/solver.md 12.2 (1 s at N = 20; the method's 10 s run is the slow
    test_hydrostatic_tank_for_ten_seconds_at_n20 in test_sph_slow.py). delta-LES has no diffusion
    at rest, so the acoustic ripple the free-surface rows launch (vertical quarter-wave, 4 h/c0 =
    0.07 s) is not damped: the pressure error is averaged over 0.5 ... 1 s (seven acoustic periods).
    Measured (one thread): pressure error 0.50 % below the top 3 rows (the method's target 1 %),
    speed 9.6e-5 sqrt(g h) at 1 s, probes within 0.0098 dr of the still level, particle RMS drift
    0.0009 dr; bounds 1 %, 5e-4 sqrt(g h), 0.03 dr and 0.005 dr (margins 2x to 5x; the method's
    10 s targets are 1 %, 1e-2 sqrt(g h), 0.1 dr and 0.1 dr)."""
    sim, start, errors = hydrostatic
    p = sim.particles()
    g, h = 9.81, 0.35
    dr = h / N_HYDRO
    below = p["y"] < h - 3.5 * dr
    assert np.abs(errors.mean(axis=0)[below]).max() < 0.01
    assert np.hypot(p["u"], p["v"]).max() < 5e-4 * math.sqrt(g * h)
    _, eta = sim.series()
    assert np.abs(eta).max() < 0.03 * dr
    drift = np.sqrt(np.mean((p["x"] - start["x"]) ** 2 + (p["y"] - start["y"]) ** 2))
    assert drift < 0.005 * dr


def test_particle_count_and_volume_conserved(hydrostatic):
    """Volume drift measured 1.8e-5 over 1 s at N = 20 (bound 5e-5, margin 2.7x); the largest density
    deviation is the hydrostatic start's, expm1(g (h - dr/2) / c0^2) = 0.0084 (measured 0.0085 with the
    acoustic ripple; bound 1.05 times it)."""
    sim, start, _ = hydrostatic
    d = sim.diagnostics()
    assert sim.particles()["x"].size == start["x"].size == sim.n_fluid
    assert np.all(np.abs(d["volume"] / d["volume"][0] - 1.0) < 5e-5)
    np.testing.assert_allclose(d["time"], np.arange(d["time"].size) * 0.005, atol=1e-12)
    c0, h, dr = sim.model.sound_speed, 0.35, 0.35 / N_HYDRO
    assert d["max_density_deviation"].max() < 1.05 * math.expm1(9.81 * (h - dr / 2) / c0**2)
    assert np.all(d["dt"][1:] > 0)


@pytest.fixture(scope="module")
def hydrostatic_ten_seconds():
    """docs/solver.md 12.2 as the method asks: the reference model at rest, N = 20, 10 s (134 s wall
    on one thread of the shared box); pressure over the last 0.5 s."""
    return _hydrostatic_run(10.0)


@pytest.mark.slow
def test_hydrostatic_tank_for_ten_seconds_at_n20(hydrostatic_ten_seconds):
    """Over 10 s the still level stays within the method's 0.1 dr (measured: probes within 0.049 dr,
    their mean +0.010 dr at 10 s) and the volume within 1.8e-5 (bound 5e-5)."""
    sim, _, _ = hydrostatic_ten_seconds
    dr = 0.35 / N_HYDRO
    _, eta = sim.series()
    assert np.abs(eta).max() < 0.1 * dr
    d = sim.diagnostics()
    assert np.all(np.abs(d["volume"] / d["volume"][0] - 1.0) < 5e-5)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="particle shifting's slow circulation in still water (docs/stability.md: "
                                       "it starts between 5 and 10 s) breaks the method's 10 s targets "
                                       "at N = 20: measured pressure error 3.7 %, speed 1.3e-2 sqrt(g h), particle "
                                       "RMS drift 0.47 dr (targets 1 %, 1e-2 sqrt(g h), 0.1 dr)")
def test_hydrostatic_tank_for_ten_seconds_meets_the_pressure_speed_and_drift_targets(hydrostatic_ten_seconds):
    sim, start, errors = hydrostatic_ten_seconds
    p = sim.particles()
    g, h = 9.81, 0.35
    dr = h / N_HYDRO
    below = p["y"] < h - 3.5 * dr
    drift = np.sqrt(np.mean((p["x"] - start["x"]) ** 2 + (p["y"] - start["y"]) ** 2))
    assert np.abs(errors.mean(axis=0)[below]).max() < 0.01
    assert np.hypot(p["u"], p["v"]).max() < 0.01 * math.sqrt(g * h)
    assert drift < 0.1 * dr


@pytest.mark.parametrize("preset, changes", [("reference", {}), ("fast", {}), ("reference", {"mass_flux": True}),
                                             ("fast", {"mass_flux": True})])
def test_restart_is_bit_for_bit(preset, changes):
    scene = Scene.from_ratios(0.02, 1.0)
    settings = SPHSettings.preset(preset, resolution=N, **changes)
    a = Simulation(scene, settings, 0.02)
    a.advance(0.1)
    saved = a.get_state()
    a.advance(0.25)
    b = Simulation.from_state(scene, settings, 0.02, saved)
    b.advance(0.25)
    assert a.steps == b.steps and a.time == b.time
    for key, val in a.particles().items():
        assert np.array_equal(val, b.particles()[key]), key
    ta, ea = a.series()
    tb, eb = b.series()
    assert np.array_equal(ta, tb) and np.array_equal(ea, eb)
    assert np.abs(ea).max() > 0  # the tank moved: the comparison is not between two rests
    for key, val in a.diagnostics().items():
        assert np.array_equal(val, b.diagnostics()[key], equal_nan=True), key
    mass = a.particles()["mass"]
    start = Simulation(scene, settings, 0.02).particles()["mass"]
    if settings.mass_flux:
        # the masses moved; their sum only by the wall ghosts' share (1.4e-8 here with RK4): a ghost's
        # density carries the hydrostatic correction, so its flux and its parent's do not cancel exactly
        assert np.abs(mass / start - 1.0).max() > 1e-4
        assert abs(mass.sum() / start.sum() - 1.0) < 3e-8  # measured 1.4e-8 (reference), 1.1e-8 (fast): margin 2.1x
    else:
        assert np.array_equal(mass, start)


@pytest.mark.parametrize("mass_flux", [False, True])
def test_sampled_mass_ratios_are_the_particles_masses_over_their_own_initial_ones(mass_flux):
    """Sorting every 3 steps moves particles between memory slots: the ratio must follow each
    particle (its lattice id), or the hydrostatic spread of the initial masses (~1 %) would show."""
    scene = Scene.from_ratios(0.02, 1.0)
    settings = SPHSettings.preset("fast", resolution=N, sort_interval=3, mass_flux=mass_flux)
    sim = Simulation(scene, settings, 0.02)
    start = sim.particles()["mass"]
    assert np.ptp(start) / start.mean() > 5e-3
    sim.advance(0.2)  # lands on a sample
    d = sim.diagnostics()
    ratio = sim.particles()["mass"] / start
    assert d["mass_ratio_min"][-1] == ratio.min() and d["mass_ratio_max"][-1] == ratio.max()
    assert d["mass_ratio_min"][0] == d["mass_ratio_max"][0] == 1.0
    if mass_flux:
        assert d["mass_ratio_min"][-1] < 1.0 - 1e-5 and d["mass_ratio_max"][-1] > 1.0 + 1e-5
    else:
        assert np.all(d["mass_ratio_min"] == 1.0) and np.all(d["mass_ratio_max"] == 1.0)


def test_a_checkpoint_without_a_later_diagnostic_resumes_with_nan_samples():
    scene = Scene.from_ratios(0.02, 1.0)
    settings = SPHSettings.preset("fast", resolution=N, mass_flux=True)
    sim = Simulation(scene, settings, 0.02)
    sim.advance(0.04)
    state = sim.get_state()
    del state["diag_mass_ratio_min"], state["diag_mass_ratio_max"]
    resumed = Simulation.from_state(scene, settings, 0.02, state)
    resumed.advance(0.08)
    d = resumed.diagnostics()
    assert d["mass_ratio_min"].size == d["time"].size == 5
    assert np.all(np.isnan(d["mass_ratio_max"][:3])) and np.all(np.isfinite(d["mass_ratio_max"][3:]))
    sim.advance(0.08)
    assert np.array_equal(d["mass_ratio_max"][3:], sim.diagnostics()["mass_ratio_max"][3:])


THREADS_SCRIPT = """
import sys
import numba
import numpy as np
from campaign.scene import Scene
from campaign.sph import Simulation, SPHSettings
assert numba.get_num_threads() == 2, numba.get_num_threads()
sim = Simulation(Scene.from_ratios(0.02, 1.0), SPHSettings.preset("reference", resolution=10), 0.02)
sim.advance(0.06)
np.savez(sys.argv[1], **sim.particles())
"""


def test_results_do_not_depend_on_threads(tmp_path):
    """One thread here against two in a fresh process (NUMBA_NUM_THREADS=2 there, whatever this
    process or the machine has: oversubscribed on one CPU, the sums are still split in two)."""
    out = tmp_path / "two_threads.npz"
    env = {**os.environ, "NUMBA_NUM_THREADS": "2"}
    done = subprocess.run([sys.executable, "-c", THREADS_SCRIPT, str(out)], env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert numba.get_num_threads() == 1  # the autouse fixture
    sim = Simulation(Scene.from_ratios(0.02, 1.0), SPHSettings.preset("reference", resolution=N), 0.02)
    sim.advance(0.06)
    one = sim.particles()
    two = np.load(out)
    assert set(two.files) == set(one)
    assert np.abs(one["u"]).max() > 0  # the tank moved
    for key in one:
        assert np.array_equal(one[key], two[key]), key


def test_bad_density_fails_loudly_with_the_particle():
    scene = rest_scene()
    settings = SPHSettings.preset("fast", resolution=N)
    sim = Simulation(scene, settings, 0.05)
    state = sim.get_state()
    state["rho"][7] = 1.5 * 1000.0
    bad = Simulation.from_state(scene, settings, 0.05, state)
    with pytest.raises(SolverDivergence) as err:
        bad.advance(0.05)
    assert err.value.particle == 7 and err.value.step == 0 and "density" in err.value.reason
    assert bad.series()[0].tolist() == [0.0]  # the series up to the failure stays readable


def test_particle_leaving_the_tank_fails():
    scene = rest_scene()
    settings = SPHSettings.preset("fast", resolution=N)
    state = Simulation(scene, settings, 0.05).get_state()
    state["u"][3] = -1.0e3  # 1 km/s towards the left wall
    state["x"][3] = 1e-4
    with pytest.raises(SolverDivergence) as err:
        Simulation.from_state(scene, settings, 0.05, state).advance(0.05)
    assert err.value.particle == 3
    # counted where it stands (the stability bounds read it): one below the floor, one beyond the right wall
    assert Simulation(scene, settings, 0.05).particles_outside() == 0
    state["x"][3], state["y"][5] = 0.5, -1e-6
    state["x"][8] = scene.tank.length + 1e-6
    assert Simulation.from_state(scene, settings, 0.05, state).particles_outside() == 2


@pytest.mark.parametrize("preset", ["reference", "fast"])
def test_a_particle_drifting_through_a_wall_is_reflected_and_counted(preset):
    scene = rest_scene()
    settings = SPHSettings.preset(preset, resolution=N)
    state = Simulation(scene, settings, 0.05).get_state()
    k = int(np.argmin(state["x"] + state["y"]))  # the bottom-left corner particle
    state["x"][k] = 1e-5
    state["u"][k] = -0.05  # drifting into the left wall: through it within the first step
    sim = Simulation.from_state(scene, settings, 0.05, state)
    sim.advance(0.05)
    d = sim.diagnostics()
    assert d["wall_reflections"][-1] >= 1 and d["wall_reflections"][0] == 0
    p = sim.particles()
    assert p["x"].min() >= 0.0 and sim.n_fluid == state["x"].size
    stop = settings.replace(wall_crossing="stop")
    with pytest.raises(SolverDivergence, match="outside the tank") as err:
        Simulation.from_state(scene, stop, 0.05, state).advance(0.05)
    assert err.value.particle == k


def test_time_step_floor_fails():
    settings = SPHSettings.preset("fast", resolution=N, cfl_acoustic=0.01, min_dt_ratio=0.5)
    with pytest.raises(SolverDivergence, match="time step") as err:
        Simulation(rest_scene(), settings, 0.05).advance(0.05)
    assert err.value.step == 0 and err.value.time == 0.0


def test_compressibility_rule_is_checked():
    settings = SPHSettings.preset("fast", resolution=N, sound_speed=12.0, compressibility_margin=1.2)
    with pytest.raises(SolverDivergence, match="weakly compressible"):
        Simulation(rest_scene(), settings, 0.05).advance(0.05)


def test_lab_rest_startup_moves_the_fluid_against_the_tank():
    scene = Scene.from_ratios(0.01, 1.0)
    sim = Simulation(scene, SPHSettings.preset("fast", resolution=N, startup="lab_rest"), 0.05)
    w = 2 * math.pi / scene.sway.period
    np.testing.assert_allclose(sim.particles()["u"], -0.01 * w)
    still = Simulation(scene, SPHSettings.preset("fast", resolution=N), 0.05)
    assert np.all(still.particles()["u"] == 0.0)


def test_simulate_returns_series_and_diagnostics():
    scene = Scene.from_ratios(0.01, 1.0)
    res = simulate(scene, SPHSettings.preset("fast", resolution=N), 0.2, 0.05)
    assert res.eta.shape == (5, 5) and res.time.tolist() == pytest.approx([0, 0.05, 0.1, 0.15, 0.2])
    for key in ("time", "dt", "max_density_deviation", "kinetic_energy"):
        assert res.diagnostics[key].shape == (5,)
    with pytest.raises(InputError, match="duration"):
        simulate(scene, SPHSettings(), -1.0, 0.05)
    with pytest.raises(InputError, match="output_interval"):
        Simulation(scene, SPHSettings(), 0.0)


def shuffled_state(sim, seed=1):
    """sim.get_state() after Simulation.reorder into a random memory order (ids follow)."""
    sim.reorder(np.random.default_rng(seed).permutation(sim.n_fluid))
    return sim.get_state()


def test_reorder_takes_only_a_permutation():
    sim = Simulation(Scene.from_ratios(0.02, 1.0), SPHSettings.preset("fast", resolution=N), 0.02)
    for bad in (np.zeros(sim.n_fluid, dtype=int), np.arange(sim.n_fluid - 1)):
        with pytest.raises(InputError, match="permutation"):
            sim.reorder(bad)


@pytest.mark.parametrize("preset", ["reference", "fast"])
def test_memory_order_changes_nothing_but_the_order_of_sums(preset):
    """From the same state in a random memory order: kept (sort_interval 0) or re-sorted column by
    column (every 5 steps) the particles (in lattice order) and the probes agree to round-off."""
    scene = Scene.from_ratios(0.02, 1.0)
    start = Simulation(scene, SPHSettings.preset(preset, resolution=N, sort_interval=0), 0.02)
    start.advance(0.04)
    state = shuffled_state(start)
    runs = {}
    for interval in (0, 5):
        sim = Simulation.from_state(scene, SPHSettings.preset(preset, resolution=N, sort_interval=interval), 0.02,
                                    state)
        sim.advance(0.3)
        runs[interval] = sim
    kept, resorted = runs[0], runs[5]
    assert np.array_equal(kept._ids, state["ids"])
    assert not np.array_equal(resorted._ids, state["ids"])
    assert kept.steps == resorted.steps
    a, b = kept.particles(), resorted.particles()
    assert np.abs(a["x"] - b["x"]).max() < 1e-12  # m
    assert np.abs(a["u"] - b["u"]).max() < 1e-12  # m/s
    np.testing.assert_allclose(kept.series()[1], resorted.series()[1], rtol=0, atol=1e-12)


def test_strip_order_is_column_by_column_bottom_to_top():
    rng = np.random.default_rng(3)
    x, y = rng.uniform(0, 1, 500), rng.uniform(0, 0.35, 500)
    order = strip_order(x, y, 0.035)
    assert np.array_equal(np.sort(order), np.arange(500))
    column = np.floor(x[order] / 0.035)
    assert np.all(np.diff(column) >= 0)
    same = np.diff(column) == 0
    assert np.all(np.diff(y[order])[same] > 0)


def test_a_failure_names_the_lattice_particle_whatever_the_memory_order():
    scene = Scene.from_ratios(0.02, 1.0)
    settings = SPHSettings.preset("fast", resolution=N, sort_interval=0)
    state = shuffled_state(Simulation(scene, settings, 0.05))
    slot = int(np.flatnonzero(state["ids"] == 7)[0])
    assert slot != 7
    state["rho"][slot] = 1.5 * 1000.0
    with pytest.raises(SolverDivergence) as err:
        Simulation.from_state(scene, settings, 0.05, state).advance(0.05)
    assert err.value.particle == 7 and "density" in err.value.reason


def test_restart_is_bit_for_bit_across_sorts():
    scene = Scene.from_ratios(0.02, 1.0)
    settings = SPHSettings.preset("fast", resolution=N, sort_interval=3)
    a = Simulation.from_state(scene, settings, 0.02, shuffled_state(Simulation(scene, settings, 0.02)))
    a.advance(0.1)
    saved = a.get_state()
    a.advance(0.25)
    b = Simulation.from_state(scene, settings, 0.02, saved)
    b.advance(0.25)
    for key, val in a.particles().items():
        assert np.array_equal(val, b.particles()[key]), key
    assert np.array_equal(a.series()[1], b.series()[1])
