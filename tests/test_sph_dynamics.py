"""Fast SPH dynamics checks at N = 10 (the default gate): the free standing wave's period and the
forced response at T/T1 = 1.5 against linear theory, with the reference preset.

The slow, fine-resolution versions are in test_sph_slow.py (N = 20, 40). Here the tolerances are
set from the accuracy measured at N = 10 (each test states the value and the margin), and a
configuration with a known dispersion error, particle shifting applied in full under the free
surface (``vicinity_shifting: full``, Sun 2019 as written; sph.settings and docs/solver.md
5.2), must fail both checks: they are sharp enough to see a term that
moves the first mode by 1.5 %.

Cost (2-core shared box, one thread): the free wave 5 s, the forced run 14 s per configuration,
about 40 s for the module with numba's cache warm; the first SPH call in a fresh checkout also
compiles the kernels (about 20 s, paid once per session by whichever SPH test runs first).
"""

import functools
import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

from campaign.scene import Probe, Scene, Sway, Tank
from campaign.sph import Simulation, SPHSettings
from campaign.theory.linear import linear_eta_max, natural_period

N = 10
T1 = natural_period(1)  # 1.2651 s, linear theory (incompressible) of the seed tank
FREE_AMPLITUDE = 0.015  # m: k a = 0.047, linear; 0.43 dr at N = 10
FREE_PERIODS = 3.2
FORCED_PERIODS = 8
FORCED_FROM = 2  # periods: the forced amplitude is fitted from the 2nd period on

PERIOD_TOLERANCE = 0.008
"""Free period against T1: measured -0.30 % at N = 10 (c0 = 20 m/s lengthens it by +0.23 %,
theory.linear.compressible_period_ratio, so the SPH error against its own fluid is -0.53 %);
tolerance 0.8 % (margin 2.7x). With the vicinity shifted in full: -1.48 %."""

FORCED_TOLERANCE = 0.04
"""Forced eta5 amplitude against steady linear theory, A/L = 0.01, T = 1.5 T1: measured -1.98 %
at N = 10 over periods 2-8 (-1.96 % over 4-15; test_sph_slow: 3 % at N = 20, 2 % at N = 40);
tolerance 4 % (margin 2.0x). With the vicinity shifted in full: -6.64 % (-8.8 % over 4-15)."""

BROKEN = {"vicinity_shifting": "full"}


pytestmark = pytest.mark.usefixtures("one_numba_thread")


def _settings(changes):
    return SPHSettings.preset("reference", resolution=N, **dict(changes))


def _damped_cosine(t, amplitude, omega, gamma, phase, offset):
    return amplitude * np.exp(-gamma * t) * np.cos(omega * t + phase) + offset


@functools.lru_cache(maxsize=None)
def free_period(changes=()):
    """First-mode standing wave eta = a cos(pi x / L) released at rest, FREE_PERIODS periods: the
    period (s) of a damped cosine fitted to the antisymmetric wall signal (eta1 - eta99) / 2."""
    scene = Scene(tank=Tank(), sway=Sway(amplitude_ratio=0.0, period=1.0),
                  probes=(Probe("eta1", 0.01), Probe("eta99", 0.99)))
    sim = Simulation(scene, _settings(changes), 0.01,
                     initial_elevation=lambda x: FREE_AMPLITUDE * np.cos(math.pi * x))
    sim.advance(FREE_PERIODS * T1)
    t, eta = sim.series()
    s = 0.5 * (eta[0] - eta[1])
    p0 = (float(s[0]), 2 * math.pi / T1, 0.0, 0.0, 0.0)
    coef, _ = curve_fit(_damped_cosine, t, s, p0=p0)
    assert coef[0] > 0.5 * FREE_AMPLITUDE  # the fit found the wave (dimensionless eta, L = 1 m)
    return 2 * math.pi / coef[1]


def _two_frequency_fit(t, eta, w, w1):
    """Least squares a cos wt + b sin wt + c cos w1 t + d sin w1 t: (forced amplitude, residual)."""
    A = np.stack([np.cos(w * t), np.sin(w * t), np.cos(w1 * t), np.sin(w1 * t)], axis=1)
    coef = np.linalg.lstsq(A, eta, rcond=None)[0]
    r = eta - A @ coef
    return math.hypot(coef[0], coef[1]), float(r @ r)


@functools.lru_cache(maxsize=None)
def forced_response(changes=()):
    """A/L = 0.01, T = 1.5 T1 from rest for FORCED_PERIODS periods: (forced eta5 amplitude, the
    fitted free mode's period in s). The free mode of the abrupt start oscillates at the model's
    own first period, so that period is fitted too (+-5 % around T1, as test_sph_slow does)."""
    scene = Scene.from_ratios(0.01, 1.5)
    period = scene.sway.period
    sim = Simulation(scene, _settings(changes), period / 50)
    sim.advance(FORCED_PERIODS * period)
    t, eta = sim.series()
    sel = t >= FORCED_FROM * period
    tt, y = t[sel], eta[scene.probe_names.index("eta5"), sel]
    w, w1 = 2 * math.pi / period, 2 * math.pi / T1
    scales = np.linspace(0.95, 1.05, 501)
    best = min(scales, key=lambda s: _two_frequency_fit(tt, y, w, s * w1)[1])
    return _two_frequency_fit(tt, y, w, best * w1)[0], T1 / best


def linear_eta5():
    """Steady linear eta5 at A/L = 0.01, T = 1.5 T1 (undamped, 201 modes): 0.0086785."""
    return float(linear_eta_max(1.0, 0.35, 9.81, 0.01, [1.5 * T1], [0.05])[0, 0])


def test_standing_wave_period_at_n10():
    period = free_period()
    print(f"free standing wave N={N}: period {period:.5f} s ({period / T1 - 1:+.3%} vs T1 {T1:.5f} s)")
    assert abs(period / T1 - 1) < PERIOD_TOLERANCE


def test_forced_response_at_one_and_a_half_t1_at_n10():
    forced, t1_model = forced_response()
    expected = linear_eta5()
    assert expected == pytest.approx(0.0086785, rel=1e-4)  # test_sph_slow's LINEAR_ETA5
    print(f"forced sway N={N}: eta5 {forced:.6f} ({forced / expected - 1:+.2%} vs linear {expected:.6f}), "
          f"free mode at {t1_model:.4f} s ({t1_model / T1 - 1:+.2%})")
    assert abs(forced / expected - 1) < FORCED_TOLERANCE
    assert abs(t1_model / T1 - 1) < PERIOD_TOLERANCE  # measured -0.20 %: the fitted free mode is the first mode


def test_both_checks_fail_with_the_vicinity_shifted_in_full():
    """Failing on purpose: the vicinity's full shift (a documented dispersion error of the free
    surface rule) is caught by both checks, each beyond its tolerance (measured -1.48 % and -6.64 %)."""
    broken = tuple(BROKEN.items())
    period = free_period(broken)
    forced, _ = forced_response(broken)
    print(f"vicinity full N={N}: period {period / T1 - 1:+.3%}, forced eta5 {forced / linear_eta5() - 1:+.2%}")
    assert abs(period / T1 - 1) > PERIOD_TOLERANCE
    assert abs(forced / linear_eta5() - 1) > FORCED_TOLERANCE
