"""Validity flags of theory results (docs/theory.md section 6)."""

import numpy as np
import pytest

from campaign.theory.linear import natural_periods
from campaign.theory.validity import DEFAULT_LIMITS, band, point_flags, relative_spread, resonance_ratios

RES = resonance_ratios(1.0, 0.35, 9.81)
FREEBOARD = 0.65


def test_resonance_ratios_are_those_of_the_modes():
    t = natural_periods(3)
    assert RES == {"T3": t[2] / t[0], "2T2": 2 * t[1] / t[0], "3T3": 3 * t[2] / t[0]}
    np.testing.assert_allclose([RES["T3"], RES["2T2"], RES["3T3"]], [0.51721, 1.28084, 1.55164], atol=5e-5)


def test_flags_are_raised_at_their_limits():
    eta = np.array([0.05, 0.05])
    assert point_flags("modal", 0.7, eta, 0.05, FREEBOARD, RES) == "ok"
    assert point_flags("modal", 0.7, np.array([0.66, 0.1]), 0.05, FREEBOARD, RES) == "roof_impact"
    assert point_flags("modal", 0.7, eta, 0.12, FREEBOARD, RES) == "beyond_weakly_nonlinear"
    assert point_flags("modal", 0.7, eta, 0.31, FREEBOARD, RES) == "beyond_weakly_nonlinear;outside_theory"
    assert point_flags("modal", 1.28, eta, 0.05, FREEBOARD, RES) == "near_2T2"
    assert point_flags("modal", 1.55, eta, 0.05, FREEBOARD, RES) == "near_3T3"
    assert point_flags("modal", 0.52, eta, 0.05, FREEBOARD, RES) == "near_T3"
    assert point_flags("modal", 1.0, eta, 0.05, FREEBOARD, RES) == "ok"
    assert point_flags("linear", 1.01, eta, 0.05, FREEBOARD, RES) == "near_T1"
    assert point_flags("duffing", 1.3, eta, 0.05, FREEBOARD, RES) == "near_2T2;outside_secular_range"
    assert point_flags("modal", 0.7, eta, 0.05, FREEBOARD, RES, spread=0.2) == "band_spread"
    assert point_flags("modal", 0.7, np.array([np.inf, 1.0]), 0.05, FREEBOARD, RES).startswith("not_finite")
    assert point_flags("modal", 0.7, np.full(2, np.nan), np.nan, FREEBOARD, RES, status="invalid: x") == "invalid_run"
    tol = DEFAULT_LIMITS.resonance_tolerance
    assert point_flags("modal", RES["2T2"] * (1 + 1.01 * tol), eta, 0.05, FREEBOARD, RES) == "ok"


def test_band_and_spread():
    low, high = band(np.array([1.0, np.nan, 3.0]), np.array([2.0, 5.0, 1.0]))
    np.testing.assert_array_equal(low, [1.0, 5.0, 1.0])
    np.testing.assert_array_equal(high, [2.0, 5.0, 3.0])
    assert relative_spread(np.array([0.9, 0.1]), np.array([1.0, 0.1])) == pytest.approx(0.1, rel=1e-12)
    assert relative_spread(np.full(2, np.nan), np.full(2, np.nan)) == 0.0
