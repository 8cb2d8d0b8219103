"""Free-surface detection and wave probes on a flat lattice at rest (docs/solver.md 6, 9, 12.1).

N = 14 gives dr = 0.025 m and exactly 40 columns in the 1 m tank: a square lattice.
"""

import numpy as np
import pytest

from campaign.scene import Probe, Scene, Sway, Tank
from campaign.sph import Simulation, SPHSettings

N = 14
DR = 0.35 / N


def still_scene(probes):
    return Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0), probes=probes)


@pytest.fixture(scope="module")
def flat():
    probes = (Probe("mid", 0.5), Probe("wall2dr", 2 * DR), Probe("right2dr", 1.0 - 2 * DR), Probe("wall1cm", 0.01))
    sim = Simulation(still_scene(probes), SPHSettings.preset("reference", resolution=N), 0.01)
    rates = sim._system.rates(sim._state, 0.0)
    return sim, rates


def test_lambda_by_row(flat):
    sim, rates = flat
    y = sim.particles()["y"]
    x = sim.particles()["x"]
    row = np.rint((0.35 - DR / 2 - y) / DR).astype(int)  # 0 = top row
    interior_x = (x > 0.2) & (x < 0.8)
    for k, expected in enumerate([0.500, 0.700, 0.943]):
        lam = rates.lam[(row == k) & interior_x]
        np.testing.assert_allclose(lam, expected, atol=2e-3)
    deep = rates.lam[row >= 4]  # ghosts make the wall rows interior too
    assert deep.min() > 0.98


def test_scan_test_flags_exactly_the_top_row(flat):
    sim, rates = flat
    y = sim.particles()["y"]
    top = np.isclose(y, 0.35 - DR / 2)
    assert rates.surface[top].all()
    assert not rates.surface[~top].any()


def test_probe_reads_the_still_level_also_near_walls(flat):
    sim, _ = flat
    t, eta = sim.series()
    assert t.tolist() == [0.0]
    # colour 0.5 lies at the top row + dr/2, i.e. at the still level, within 2% of dr
    np.testing.assert_allclose(eta[:, 0] * 1.0, 0.0, atol=0.02 * DR)
    # with mirror ghosts the probes 2 dr from each wall read the same as mid-tank
    assert abs(eta[1, 0] - eta[0, 0]) < 1e-3 * DR and abs(eta[2, 0] - eta[0, 0]) < 1e-3 * DR


def test_probe_follows_a_raised_column():
    """A lattice whose surface is raised by 2 dr at x > 0.5 reads +2 dr there, 0 elsewhere."""
    probes = (Probe("low", 0.25), Probe("high", 0.75))
    sim = Simulation(still_scene(probes), SPHSettings.preset("fast", resolution=N), 0.01,
                     initial_elevation=lambda x: np.where(x > 0.5, 2 * DR, 0.0))
    _, eta = sim.series()
    assert eta[0, 0] == pytest.approx(0.0, abs=0.03 * DR)
    assert eta[1, 0] == pytest.approx(2 * DR, abs=0.03 * DR)


@pytest.fixture(scope="module")
def flat_volume():
    probes = (Probe("mid", 0.5), Probe("wall2dr", 2 * DR), Probe("right2dr", 1.0 - 2 * DR), Probe("wall1cm", 0.01))
    settings = SPHSettings.preset("reference", resolution=N).replace(probe_method="volume")
    return Simulation(still_scene(probes), settings, 0.01)


def test_column_probe_reads_the_still_level_also_near_walls(flat_volume):
    """The column volume of a flat lattice is the depth to the lattice sum of w1 (at most 5e-4 of
    it, by where the probe falls between columns, sph.probes); the side-wall mirrors complete the
    columns 2 dr and 1 cm from the walls."""
    _, eta = flat_volume.series()
    np.testing.assert_allclose(eta[:, 0], 0.0, atol=5e-4 * 0.35)
    # 2 dr from either wall the probe falls where it does mid-tank (midway between two columns)
    assert abs(eta[1, 0] - eta[0, 0]) < 1e-3 * DR and abs(eta[2, 0] - eta[0, 0]) < 1e-3 * DR


def test_column_probe_ignores_how_the_column_is_stacked(flat_volume):
    """Moving the second row up into the gaps of the top row (what particle shifting does to a still
    lattice) leaves the column volume unchanged, while the colour threshold reads it as a rise."""
    sim = flat_volume
    x, y = sim._state[0], sim._state[1]
    x0, y0 = x.copy(), y.copy()
    try:
        second = np.isclose(y, 0.35 - 1.5 * DR)
        x[second] += 0.5 * DR
        y[second] += 0.6 * DR
        column = sim._probe_heights()
        threshold = sim._probe_heights("threshold")
    finally:
        x[:], y[:] = x0, y0
    np.testing.assert_allclose(column[0], 0.35, atol=5e-4 * 0.35)
    assert threshold[0] - 0.35 > 0.2 * DR


def test_column_probe_follows_a_raised_column():
    probes = (Probe("low", 0.25), Probe("high", 0.75))
    settings = SPHSettings.preset("fast", resolution=N).replace(probe_method="volume")
    sim = Simulation(still_scene(probes), settings, 0.01, initial_elevation=lambda x: np.where(x > 0.5, 2 * DR, 0.0))
    _, eta = sim.series()
    assert eta[0, 0] == pytest.approx(0.0, abs=5e-4 * 0.35)
    assert eta[1, 0] == pytest.approx(2 * DR, abs=5e-4 * (0.35 + 2 * DR))  # the bound scales with the column
