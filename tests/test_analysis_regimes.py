"""Regime labels of synthetic signals of every regime (with and without 2% noise), spectra, sections."""

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from campaign.analysis.regimes import DEFAULT_THRESHOLDS, REGIMES, RegimeThresholds, classify
from campaign.analysis.spectra import amplitude_spectrum, spectral_segment, stroboscopic_section
from campaign.errors import InputError, WindowError

T = 1.0
SPP = 50
TRANSIENT = 20
N_PERIODS = 140
T1 = T / 0.8  # f1* = T/T1 = 0.8: away from every line of the signals below
W = 2 * np.pi / T
TIME = np.arange((TRANSIENT + N_PERIODS) * SPP) * (T / SPP)
GOLDEN = np.sqrt(2.0) - 1.0  # incommensurate with 1: f* = 0.414 and its combinations miss every m/q

SIGNALS = {
    "periodic-monochromatic": np.sin(W * TIME) + 0.03 * np.sin(2 * W * TIME),
    "periodic-non-monochromatic": np.sin(W * TIME) + 0.25 * np.sin(2 * W * TIME + 0.3) + 0.15 * np.sin(3 * W * TIME),
    # docs/theory.md's modal example: amplitudes 0.048, 0.072, 0.012 at f* = 1, 2, 3
    "doubling-frequency": 0.048 * np.sin(W * TIME) + 0.072 * np.sin(2 * W * TIME + 0.5) + 0.012 * np.sin(3 * W * TIME),
    "doubling-period": np.sin(W * TIME) + 0.4 * np.sin(W * TIME / 2 + 0.2),
    "tripling-period": np.sin(W * TIME) + 0.4 * np.sin(W * TIME / 3 + 0.2) + 0.3 * np.sin(2 * W * TIME / 3),
    "quasi-periodic": np.sin(W * TIME) + 0.5 * np.sin(GOLDEN * W * TIME),
}


def _noisy(x, level, seed=7):
    return x + level * np.abs(x).max() * np.random.default_rng(seed).standard_normal(x.size)


@pytest.fixture(scope="module")
def ueda():
    """Ueda's chaotic attractor x'' + 0.05 x' + x^3 = 7.5 cos t (forcing period 2 pi), 50 samples per period."""
    period = 2 * np.pi
    t = np.arange((TRANSIENT + 100) * SPP) * (period / SPP)
    sol = solve_ivp(lambda s, y: [y[1], -0.05 * y[1] - y[0] ** 3 + 7.5 * np.cos(s)], (0, t[-1]), [3.0, 4.0],
                    t_eval=t, method="DOP853", rtol=1e-9, atol=1e-9)
    assert sol.success
    return t, sol.y[0], period


@pytest.mark.parametrize("noise", [0.0, 0.02])
@pytest.mark.parametrize("label", sorted(SIGNALS))
def test_synthetic_signal_of_each_regime_is_labelled(label, noise):
    result = classify(TIME, _noisy(SIGNALS[label], noise), T, T1, TRANSIENT)
    assert result.label == label, result.features["decided_by"]
    assert result.features["n_periods"] == 138
    json.dumps(result.features)  # features are plain JSON values


def test_classifier_features_say_why():
    trip = classify(TIME, SIGNALS["tripling-period"], T, T1, TRANSIENT).features
    assert trip["strobe_clusters_q3"] == 3
    assert trip["A(1/3)"] == pytest.approx(0.4, rel=1e-6) and trip["A(2/3)"] == pytest.approx(0.3, rel=1e-6)
    assert trip["line_fraction_q1"] == pytest.approx(1 / (1 + 0.16 + 0.09), rel=1e-6)
    dbl = classify(TIME, SIGNALS["doubling-frequency"], T, T1, TRANSIENT).features
    assert dbl["doubling_ratio"] == pytest.approx(1.5, rel=1e-6)
    quasi = classify(TIME, SIGNALS["quasi-periodic"], T, T1, TRANSIENT).features
    assert quasi["background_fraction"] < 1e-3 and quasi["strobe_spread_q1"] > 0.1


@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_driven_duffing_in_its_chaotic_range_is_chaotic(ueda, noise):
    t, x, period = ueda
    result = classify(t, _noisy(x, noise), period, period / 0.8, TRANSIENT)
    assert result.label == "chaotic"
    assert result.features["background_fraction"] > DEFAULT_THRESHOLDS.chaotic_background


@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_undecayed_free_mode_is_transient(noise):
    forced = np.sin(W * TIME)
    free = np.sin(0.8 * W * TIME + 0.4)  # at f1* = T/T1 = 0.8
    steady = classify(TIME, _noisy(forced + 0.005 * free, noise), T, T1, TRANSIENT)
    beating = classify(TIME, _noisy(forced + 0.02 * free, noise), T, T1, TRANSIENT)
    assert steady.label == "periodic-monochromatic"
    assert steady.features["free_mode_ratio"] == pytest.approx(0.005, abs=0.002)
    assert beating.label == "transient"
    assert beating.features["free_mode_ratio"] == pytest.approx(0.02, abs=0.002)
    decaying = forced + 0.3 * np.exp(-TIME / (100 * T)) * free  # 0.25 at the window's start, 0.06 at its end
    assert classify(TIME, _noisy(decaying, noise), T, T1, TRANSIENT).label == "transient"
    decayed = forced + 0.3 * np.exp(-TIME / (2 * T)) * free  # 0.3 e^-10 at the window's start
    assert classify(TIME, _noisy(decayed, noise), T, T1, TRANSIENT).label == "periodic-monochromatic"
    # at resonance (f1* = 1) the whole band lies in the 5-bin lobe of f* = 1: the check cannot tell, and says so
    near = classify(TIME, _noisy(forced, noise), T, T, TRANSIENT)
    assert near.label == "periodic-monochromatic" and near.features["free_mode_separable"] is False


def test_spectrum_amplitudes_resolution_and_section():
    x = 0.3 * np.sin(W * TIME) + 0.1 * np.cos(W * TIME / 3)
    seg = spectral_segment(TIME, x, T, TRANSIENT)
    assert seg.n_periods == 138 and seg.n_periods % 6 == 0
    spec = amplitude_spectrum(seg)
    assert spec.resolution == pytest.approx(1 / 138)
    assert spec.at(1.0) == pytest.approx(0.3, rel=1e-9) and spec.at(1 / 3) == pytest.approx(0.1, rel=1e-9)
    assert spec.at(2.0) < 1e-12
    t, eta, deta = stroboscopic_section(seg)
    np.testing.assert_allclose(t[1:] - t[:-1], T)
    # eta(kT) = 0.1 cos(2 pi k / 3): three points cycling
    np.testing.assert_allclose(eta, 0.1 * np.cos(2 * np.pi * (t / T) / 3), atol=1e-12)
    np.testing.assert_allclose(deta, 0.3 * W - 0.1 * W / 3 * np.sin(2 * np.pi * (t / T) / 3), rtol=0, atol=0.01)


def test_short_window_and_bad_thresholds_are_rejected():
    with pytest.raises(WindowError, match="needs 24 whole forcing period"):
        classify(TIME[: 40 * SPP], SIGNALS["periodic-monochromatic"][: 40 * SPP], T, T1, TRANSIENT)
    with pytest.raises(InputError, match="thresholds.chaotic_background"):
        RegimeThresholds(chaotic_background=1.5)
    with pytest.raises(InputError, match="unknown key"):
        RegimeThresholds.from_dict({"chaos": 0.1})
    assert RegimeThresholds.from_dict(DEFAULT_THRESHOLDS.to_dict()) == DEFAULT_THRESHOLDS
    assert set(SIGNALS) | {"chaotic", "transient"} == set(REGIMES)
