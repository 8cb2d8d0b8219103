"""Modal coefficients against theory.md's seed values and Tadjbakhsh-Keller closed forms."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from campaign.errors import InputError
from campaign.theory import critical_depth_ratio
from campaign.theory.coefficients import (
    cubic_coefficient,
    forcing_coefficients,
    modal_coefficients,
    mode_shapes,
    second_mode_coefficients,
)


def test_seed_coefficients_match_theory_note():
    """theory.md 3.2: d1..d10 and P1, P3, P5 of the seed tank (L = 1 m, h/L = 0.35)."""
    c = modal_coefficients(1.0, 0.35, 9.81, n_modes=5)
    expected = [3.2198, 3.8520, -0.3527, -0.8601, -4.7854, -1.1884, 1.4218, 17.2432, -0.1302, -12.0364]
    np.testing.assert_allclose(c.d, expected, atol=5e-5)
    np.testing.assert_allclose(c.P[[0, 2, 4]], [1.01902, 0.42326, 0.25464], atol=5e-6)
    assert c.P[1] == 0.0 and c.P[3] == 0.0


def test_forcing_coefficients_rebuild_the_tilted_plane():
    """A constant x'' = a tilts the surface to -(a/g)(s - L/2): sum_n P_n a f_n(s) / sigma_n^2 (theory.md 2.1)."""
    length, depth, g, a = 1.3, 0.4, 9.81, 0.7
    c = modal_coefficients(length, depth, g, n_modes=4001)
    s = np.linspace(0.1, 1.2, 12)
    zeta = mode_shapes(c.n_modes, s, length) @ (c.P * a / c.sigma**2)
    np.testing.assert_allclose(zeta, -(a / g) * (s - length / 2), atol=2e-5)


@pytest.mark.parametrize("ratio", [0.2, 0.3, 0.35, 0.5, 1.0])
def test_frequency_correction_equals_tadjbakhsh_keller(ratio):
    """m(sigma1) a^2 / (2 sigma1^2) = (k a)^2 (9 t^-4 - 12 t^-2 - 3 - 2 t^2) / 64 (theory.md 5)."""
    c = modal_coefficients(1.0, ratio, 9.81)
    s1 = c.sigma[0]
    k = math.pi
    t = math.tanh(k * ratio)
    tk = k**2 * (9 / t**4 - 12 / t**2 - 3 - 2 * t**2) / 64
    assert cubic_coefficient(s1, c) / (2 * s1**2) == pytest.approx(tk, rel=1e-12)


@pytest.mark.parametrize("ratio", [0.2, 0.35, 1.0])
def test_second_order_terms_equal_tadjbakhsh_keller(ratio):
    """beta2 = a^2 (h0 + h2 cos 2 theta): TK mean (k/8)(t + 1/t), cos 2theta (k/8)(1/t - 3/t^3) with
    beta1 = a sin(theta), i.e. h2 = -(k/8)(1/t - 3/t^3) for beta1 = a cos(theta)."""
    c = modal_coefficients(1.0, ratio, 9.81)
    h0, h2 = second_mode_coefficients(c.sigma[0], c)
    k, t = math.pi, math.tanh(math.pi * ratio)
    assert h0 == pytest.approx(k / 8 * (t + 1 / t), rel=1e-12)
    assert h2 == pytest.approx(-k / 8 * (1 / t - 3 / t**3), rel=1e-12)


def test_critical_depth_matches_closed_form_and_sign_change():
    """Root of m(sigma1): TK's 9 - 12 t^2 - 3 t^4 - 2 t^6 = 0 gives h/L = 0.33680 (theory.md 4.3)."""
    t2 = brentq(lambda x: 9 - 12 * x - 3 * x**2 - 2 * x**3, 0.1, 0.9, xtol=1e-15)
    closed = math.atanh(math.sqrt(t2)) / math.pi
    assert closed == pytest.approx(0.33680, abs=5e-6)
    found = critical_depth_ratio()
    assert found == pytest.approx(closed, abs=1e-5)
    # the coefficients the code uses change sign there: hard below, soft above
    for ratio, sign in ((found - 1e-4, 1.0), (found + 1e-4, -1.0)):
        c = modal_coefficients(1.0, ratio, 9.81)
        assert np.sign(cubic_coefficient(c.sigma[0], c)) == sign


def test_cubic_coefficient_seed_values_and_frequency_sensitivity():
    """theory.md 4.3: m(sigma1)/sigma1^2 = -0.333 (0.35), +1.356 (0.30), -1.178 (0.40); the zero of
    m(sigma) moves to 0.352 at sigma/sigma1 = 0.98 and 0.344 at 0.99."""
    for ratio, value in ((0.35, -0.333), (0.30, 1.356), (0.40, -1.178)):
        c = modal_coefficients(1.0, ratio, 9.81)
        assert cubic_coefficient(c.sigma[0], c) / c.sigma[0] ** 2 == pytest.approx(value, abs=5e-4)
    assert critical_depth_ratio(0.98) == pytest.approx(0.352, abs=5e-4)
    assert critical_depth_ratio(0.99) == pytest.approx(0.344, abs=5e-4)


def test_forcing_coefficients_are_zero_for_even_modes():
    p = forcing_coefficients(6, 1.0, 0.35)
    assert np.all(p[1::2] == 0) and np.all(p[::2] > 0)


def test_bad_tank_values_are_named():
    with pytest.raises(InputError, match="depth"):
        modal_coefficients(1.0, -0.1, 9.81)
    with pytest.raises(InputError, match="m_at_ratio"):
        critical_depth_ratio(3.0)
