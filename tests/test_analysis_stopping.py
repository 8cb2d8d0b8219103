"""Adaptive stopping (campaign.analysis.stopping) on synthetic series with known answers."""

import math

import numpy as np
import pytest

from campaign.analysis.stopping import StoppingRule, first_stop, stop_decision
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
