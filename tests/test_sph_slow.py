"""Long physics checks of the SPH solver (docs/solver.md 12.2-12.5 and issue 3), marked slow.

Each prints its measured figures (run with -s to see them).
"""

import math

import numpy as np
import pytest

from campaign.scene import Probe, Scene, Sway, Tank
from campaign.sph import Simulation, SPHSettings
from campaign.theory.linear import linear_eta_max

pytestmark = pytest.mark.slow

T1 = 1.2651  # s, linear first natural period of the seed tank (docs/solver.md 1)
G = 9.81


def smoothstep(s):
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def test_hydrostatic_pressure_at_n40():
    """docs/solver.md 12.2 at N = 40: pressure error below the top 3 rows < 1 %, averaged over
    0.5 ... 1 s (the undamped acoustic ripple of delta-LES at rest, see test_sph_solver)."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0))
    sim = Simulation(scene, SPHSettings.preset("reference", resolution=40), 0.005)
    errors = []
    for t in np.arange(0.505, 1.0 + 1e-9, 0.005):
        sim.advance(t)
        p = sim.particles()
        errors.append((p["p"] - 1000.0 * G * (0.35 - p["y"])) / (1000.0 * G * 0.35))
    below = p["y"] < 0.35 - 3.5 * 0.35 / 40
    mean_err = np.abs(np.mean(errors, axis=0)[below]).max()
    print(f"hydrostatic N=40: time-averaged max pressure error {mean_err:.4f}")
    assert mean_err < 0.01


def test_standing_wave_period_at_n40():
    """Free first-mode standing wave, a = 5 mm: period within 1 % of T1; damping reported."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0),
                  probes=(Probe("eta1", 0.01), Probe("eta99", 0.99)))
    sim = Simulation(scene, SPHSettings.preset("reference", resolution=40), 0.005,
                     initial_elevation=lambda x: 0.005 * np.cos(math.pi * x))
    sim.advance(4.2 * T1)
    t, eta = sim.series()
    s = 0.5 * (eta[0] - eta[1])
    ups = [t[k] - s[k] * (t[k + 1] - t[k]) / (s[k + 1] - s[k]) for k in range(len(s) - 1) if s[k] < 0 <= s[k + 1]]
    period = float(np.mean(np.diff(ups)))
    peaks = [s[k] for k in range(1, len(s) - 1) if s[k] > s[k - 1] and s[k] >= s[k + 1] and s[k] > 0.002]
    decrement = float(np.mean(np.log(np.array(peaks[:-1]) / np.array(peaks[1:])))) if len(peaks) > 1 else math.nan
    print(f"standing wave N=40: period {period:.5f} s ({period / T1 - 1:+.3%} vs T1), "
          f"log decrement per period {decrement:.4f}, peaks {np.round(peaks, 5)}")
    assert len(ups) >= 3
    assert abs(period / T1 - 1) < 0.01


@pytest.mark.parametrize("resolution", [20])
def test_constant_lateral_acceleration_slope(resolution):
    """A slowly ramped steady tank acceleration a tilts the surface to d eta/dx = -a/g."""
    a = 0.5
    ramp = 3.0 * T1
    sim = Simulation(Scene.from_ratios(0.0, 1.0), SPHSettings.preset("reference", resolution=resolution), 0.01,
                     tank_acceleration=lambda t: a * smoothstep(t / ramp))
    sim.advance(ramp + 2.0 * T1)
    t, eta = sim.series()
    window = t >= ramp + T1 - 1e-9  # average over one sloshing period
    x = sim.scene.probe_positions
    level = eta[:, window].mean(axis=1)
    slope = np.polyfit(x, level, 1)[0]  # eta = (h - H)/L and L = 1 m: d eta/dx
    print(f"steady acceleration N={resolution}: slope {slope:.5f}, expected {-a / G:.5f} ({slope / (-a / G) - 1:+.2%})")
    assert slope == pytest.approx(-a / G, rel=0.02)


def _two_frequency_fit(tt, eta, w, w1):
    """Least squares a cos wt + b sin wt + c cos w1 t + d sin w1 t: (forced amplitude, free amplitude, residual)."""
    A = np.stack([np.cos(w * tt), np.sin(w * tt), np.cos(w1 * tt), np.sin(w1 * tt)], axis=1)
    coef = np.linalg.lstsq(A, eta, rcond=None)[0]
    r = eta - A @ coef
    return math.hypot(coef[0], coef[1]), math.hypot(coef[2], coef[3]), float(r @ r)


def forced_component(t, eta, period, start):
    """Forced amplitude of ``eta`` from ``start`` on, with the free mode at the model's own w1.

    The free mode of an abrupt start decays slowly and oscillates at the discrete model's first
    natural frequency, not at theory's 2 pi / T1 (the SPH period is 1-2 % longer at N = 20): fitted
    at the wrong frequency it leaks into the forced component. So w1 is the one of +-5 % around
    theory's that minimises the residual (variable projection). Returns (forced amplitude, free
    amplitude, fitted T1 in s, forced amplitude with theory's w1).
    """
    w = 2 * math.pi / period
    w1 = 2 * math.pi / T1
    sel = t >= start
    tt, y = t[sel], eta[sel]
    scales = np.linspace(0.95, 1.05, 1001)
    best = min(scales, key=lambda s: _two_frequency_fit(tt, y, w, s * w1)[2])
    forced, free, _ = _two_frequency_fit(tt, y, w, best * w1)
    return forced, free, T1 / best, _two_frequency_fit(tt, y, w, w1)[0]


LINEAR_ETA5 = 0.0086785
"""Linear theory's steady eta5 at T = 1.5 T1, A/L = 0.01 (issue 3)."""

_FORCED_RUNS: dict = {}


def forced_sway(resolution):
    """T = 1.5 T1, A/L = 0.01, 15 periods at N = ``resolution`` (run once per session): the forced
    amplitude of eta5 from the 5th period on and the model's own first natural period (s)."""
    if resolution not in _FORCED_RUNS:
        scene = Scene.from_ratios(0.01, 1.5)
        period = scene.sway.period
        sim = Simulation(scene, SPHSettings.preset("reference", resolution=resolution), period / 50)
        sim.advance(15 * period)
        t, eta = sim.series()
        forced, free, t1_model, forced_theory_w1 = forced_component(t, eta[scene.probe_names.index("eta5")], period,
                                                                    4 * period)
        print(f"forced sway N={resolution}: forced amplitude {forced:.6f} ({forced / LINEAR_ETA5 - 1:+.2%} vs linear "
              f"{LINEAR_ETA5}), free-mode amplitude {free:.6f} at T1 = {t1_model:.4f} s ({t1_model / T1 - 1:+.2%}); "
              f"with theory's T1 in the fit {forced_theory_w1 / LINEAR_ETA5 - 1:+.2%}; steps {sim.steps}")
        _FORCED_RUNS[resolution] = (forced, t1_model, period)
    return _FORCED_RUNS[resolution]


def linear_eta5(period, first_period):
    """Steady linear eta5 (m, L = 1 m) at forcing ``period`` (s) with the first mode's natural
    period set to ``first_period`` (s)."""
    return float(linear_eta_max(1.0, 0.35, G, 0.01, period, [0.05], first_period=first_period)[0, 0])


@pytest.mark.parametrize("resolution, tolerance", [(20, 0.03), (40, 0.02)])
def test_forced_sway_against_linear_theory(resolution, tolerance):
    """Issue 3: the forced amplitude of eta5 within 3 % (N = 20) and 2 % (N = 40) of 0.0086785."""
    forced, t1_model, _ = forced_sway(resolution)
    assert abs(t1_model / T1 - 1) < 0.03  # the fitted free mode is the first mode, not an artefact of the fit
    assert abs(forced / LINEAR_ETA5 - 1) < tolerance


@pytest.mark.parametrize("resolution, tolerance", [(20, 0.03), (40, 0.02)])
def test_forced_sway_against_linear_theory_at_the_models_first_period(resolution, tolerance):
    """The same amplitude against linear theory with the model's own first natural period (from the
    fit): what is left once the dispersion error of the discrete model is taken out."""
    assert linear_eta5(1.5 * T1, T1) == pytest.approx(LINEAR_ETA5, rel=1e-4)
    forced, t1_model, period = forced_sway(resolution)
    expected = linear_eta5(period, t1_model)
    print(f"N={resolution}: linear eta5 at the model's T1 = {t1_model:.4f} s: {expected:.6f}; "
          f"SPH {forced:.6f} ({forced / expected - 1:+.2%})")
    assert abs(forced / expected - 1) < tolerance
