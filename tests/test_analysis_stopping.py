"""Adaptive stopping (campaign.analysis.stopping) on synthetic series with known answers."""

import math
from dataclasses import replace

import numpy as np
import pytest

from campaign.analysis.maxima import per_period_maxima
from campaign.analysis.stopping import SCATTER_PERIODS, StoppingRule, first_stop, stop_decision
from campaign.errors import InputError

T = 1.0  # forcing period (s)
T1 = T / 0.7  # free mode at f* = 0.7
SPP = 50


def _series(periods, free=0.0, decay=0.0, spp=SPP):
    t = np.arange(int(periods * spp)) * (T / spp)
    w = 2 * np.pi / T
    forced = np.sin(w * t) + 0.2 * np.sin(2 * w * t + 0.3)
    return t, forced + free * np.exp(-decay * t) * np.sin(2 * np.pi / T1 * t), forced


RULE = StoppingRule(tolerance=0.005, window_periods=20, min_periods=40, max_periods=300, spectral_periods=24)


def test_a_periodic_series_stops_at_the_minimum_with_its_exact_maxima():
    t, eta, forced = _series(100, spp=400)  # parabola-refined maxima: error ~ (2 pi / spp)^2 / 12 relative
    d = first_stop(t, np.stack([eta, eta]), T, T1, RULE)
    assert d.stop and d.periods == RULE.min_periods and d.change < 1e-12
    fine = np.linspace(0, T, 200001)
    exact = np.max(np.sin(2 * np.pi * fine) + 0.2 * np.sin(4 * np.pi * fine + 0.3))
    np.testing.assert_allclose(d.mean, exact, rtol=1e-4)


def test_stop_waits_for_the_free_mode_to_decay():
    decay = 0.04  # 1/s: the envelope 0.5 exp(-decay t) crosses the 1% limit at t = ln(50)/decay ~ 98 s
    t, eta, _ = _series(300, free=0.5, decay=decay)
    d = first_stop(t, np.stack([eta, eta]), T, T1, RULE)
    assert d.stop and "converged" in d.reason
    env = lambda periods: 0.5 * math.exp(-decay * periods * T)  # noqa: E731
    # the measured ratio lies between the envelope at the end and at the start of the trailing window
    assert env(d.periods) < RULE.free_mode_limit * 1.1
    assert env(d.periods - 1 - RULE.spectral_periods) > RULE.free_mode_limit / 1.1
    before = stop_decision(t[: (d.periods - 1) * SPP], np.stack([eta, eta])[:, : (d.periods - 1) * SPP], T, T1, RULE)
    assert not before.stop and "free mode" in before.reason
    assert d.free_mode_ratio < RULE.free_mode_limit <= before.free_mode_ratio


def test_an_undamped_free_mode_only_stops_at_the_maximum():
    t, eta, _ = _series(120, free=0.3)
    rule = StoppingRule(min_periods=40, max_periods=100)
    d = first_stop(t, eta, T, T1, rule, reference_probe=0)
    assert d.stop and d.periods == 100 and "maximum duration" in d.reason


def test_a_drifting_mean_is_not_converged():
    t, eta, _ = _series(200)
    drift = eta * (1 + 0.002 * t)  # maxima grow 0.2% per period: the trailing mean changes ~4% per window
    d = stop_decision(t, drift, T, T1, RULE, reference_probe=0)
    assert not d.stop and "still changing" in d.reason and d.change > RULE.tolerance


def test_rule_is_validated():
    with pytest.raises(InputError, match="stop.tolerance"):
        StoppingRule(tolerance=0.0)
    with pytest.raises(InputError, match="stop.spectral_periods"):
        StoppingRule(spectral_periods=25)
    with pytest.raises(InputError, match="stop.min_periods"):
        StoppingRule(window_periods=30, min_periods=40)
    with pytest.raises(InputError, match="stop.max_periods"):
        StoppingRule(min_periods=60, max_periods=50)
    t, eta, _ = _series(50)
    with pytest.raises(InputError, match="reference_probe"):
        stop_decision(t, eta, T, T1, RULE, reference_probe=3)


NOISY = StoppingRule(tolerance=0.005, window_periods=6, min_periods=12, max_periods=400, spectral_periods=12,
                     noise_z=2.0)


def _noisy(periods, sigma, seed=0, **kw):
    """``_series`` plus white noise of rms ``sigma`` on every sample (particle noise at a probe)."""
    t, eta, forced = _series(periods, **kw)
    return t, eta + sigma * np.random.default_rng(seed).standard_normal(t.size), forced


def test_noise_keeps_the_noise_free_rule_from_stopping_but_not_the_noise_aware_one():
    t, eta, _ = _noisy(400, 0.02)
    assert "maximum duration" in first_stop(t, eta, T, T1, replace(NOISY, noise_z=0.0), reference_probe=0).reason
    d = first_stop(t, eta, T, T1, NOISY, reference_probe=0)
    assert d.stop and "converged" in d.reason and d.periods < 300
    # the window was grown until the mean's standard error is within the tolerance
    assert d.standard_error <= NOISY.tolerance and d.window > NOISY.window_periods
    # and that error is honest: the stopped mean lies within 3 standard errors of a 4000-period mean
    t_long, eta_long, _ = _noisy(4000, 0.02, seed=1)
    edges = np.arange(4001) * SPP  # sample index of each period's start
    long_mean = per_period_maxima(eta_long, edges).mean()
    assert abs(d.mean[0] - long_mean) / long_mean < 3 * d.standard_error


def test_the_noise_aware_rule_sees_a_drift_larger_than_the_noise():
    t, eta, _ = _noisy(200, 0.02)
    drift = eta * (1 + 0.002 * t)  # maxima grow 0.2% per period
    d = stop_decision(t, drift, T, T1, NOISY, reference_probe=0)
    assert not d.stop and "drifting" in d.reason and d.change > NOISY.tolerance


def test_the_noise_aware_rule_waits_for_a_free_mode_above_the_noise_floor():
    decay = 0.04  # 1/s: as in the noise-free case, the envelope 0.5 exp(-decay t) is 1% at ~98 s
    sigma = 0.01
    t, eta, _ = _noisy(400, sigma, free=0.5, decay=decay)
    d = first_stop(t, eta, T, T1, NOISY, reference_probe=0)
    assert d.stop and "converged" in d.reason
    half = 0.5 * (np.max(eta[-SPP * 100:]) - np.min(eta[-SPP * 100:]))
    floor = math.sqrt(2) * sigma / half  # the non-periodic ratio of the noise alone
    envelope = 0.5 * math.exp(-decay * (d.periods - NOISY.spectral_periods) * T) / half
    assert envelope < floor  # the free mode had sunk below the noise over the whole check window
    clean = first_stop(*_series(400, free=0.5, decay=decay)[:2], T, T1, NOISY, reference_probe=0)
    assert clean.stop and clean.free_mode_ratio < NOISY.free_mode_limit  # without noise: the noise-free limit


def test_without_noise_the_noise_aware_rule_stops_with_the_shortest_window():
    t, eta, forced = _series(100, spp=400)
    d = first_stop(t, eta, T, T1, NOISY, reference_probe=0)
    assert d.stop and d.periods == max(NOISY.min_periods, SCATTER_PERIODS) and d.window == NOISY.window_periods
    assert d.standard_error < 1e-6


def test_noise_z_is_validated():
    with pytest.raises(InputError, match="stop.noise_z"):
        StoppingRule(noise_z=-1.0)
