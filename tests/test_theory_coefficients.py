"""Modal coefficients against docs/theory.md's seed values and Tadjbakhsh-Keller closed forms."""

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
    """docs/theory.md 3.2: d1..d10 and P1, P3, P5 of the seed tank (L = 1 m, h/L = 0.35)."""
    c = modal_coefficients(1.0, 0.35, 9.81, n_modes=5)
    expected = [3.2198, 3.8520, -0.3527, -0.8601, -4.7854, -1.1884, 1.4218, 17.2432, -0.1302, -12.0364]
    np.testing.assert_allclose(c.d, expected, atol=5e-5)
    np.testing.assert_allclose(c.P[[0, 2, 4]], [1.01902, 0.42326, 0.25464], atol=5e-6)
    assert c.P[1] == 0.0 and c.P[3] == 0.0


def test_forcing_coefficients_rebuild_the_tilted_plane():
    """A constant x'' = a tilts the surface to -(a/g)(s - L/2): sum_n P_n a f_n(s) / sigma_n^2 (docs/theory.md 2.1)."""
    length, depth, g, a = 1.3, 0.4, 9.81, 0.7
    c = modal_coefficients(length, depth, g, n_modes=4001)
    s = np.linspace(0.1, 1.2, 12)
    zeta = mode_shapes(c.n_modes, s, length) @ (c.P * a / c.sigma**2)
    np.testing.assert_allclose(zeta, -(a / g) * (s - length / 2), atol=2e-5)


@pytest.mark.parametrize("ratio", [0.2, 0.3, 0.35, 0.5, 1.0])
def test_frequency_correction_equals_tadjbakhsh_keller(ratio):
    """m(sigma1) a^2 / (2 sigma1^2) = (k a)^2 (9 t^-4 - 12 t^-2 - 3 - 2 t^2) / 64 (docs/theory.md 5)."""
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
    """Root of m(sigma1): TK's 9 - 12 t^2 - 3 t^4 - 2 t^6 = 0 gives h/L = 0.33680 (docs/theory.md 4.3)."""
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
    """docs/theory.md 4.3: m(sigma1)/sigma1^2 = -0.333 (0.35), +1.356 (0.30), -1.178 (0.40); the zero of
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


@pytest.mark.parametrize("ratio", [0.2, 0.35, 0.5, 1.0])
def test_third_order_harmonics_equal_tadjbakhsh_keller(ratio):
    """Free standing wave beta1 = a sin(theta), theta = sigma1 t: harmonic balance of the beta3 equation
    (d6..d10) gives (k^2 a^3 / 2)(b13 sin theta + b33 sin 3theta) cos 3kx and that of beta1's third
    harmonic (d1..d3) (k^2 a^3 / 2) b31 sin 3theta cos kx, with TK's b13, b33, b31 (t = tanh kh;
    docs/theory.md 5, in the form of erdc/air-water-vv wavesloshing.py)."""
    c = modal_coefficients(1.0, ratio, 9.81)
    d = c.d
    s1, s3 = c.sigma[0], c.sigma[2]
    a, n = 1e-3, 64
    theta = 2 * math.pi * np.arange(n) / n
    h0, h2 = second_mode_coefficients(s1, c)
    b1, v1, acc1 = a * np.sin(theta), s1 * a * np.cos(theta), -s1**2 * a * np.sin(theta)
    b2 = a * a * (h0 - h2 * np.cos(2 * theta))
    v2 = 2 * s1 * a * a * h2 * np.sin(2 * theta)
    acc2 = 4 * s1**2 * a * a * h2 * np.cos(2 * theta)
    rhs3 = -(d[5] * acc1 * b2 + d[6] * acc1 * b1**2 + d[7] * v1 * v1 * b1 + d[8] * acc2 * b1 + d[9] * v1 * v2)
    rhs1 = -(d[0] * (acc1 * b2 + v1 * v2) + d[1] * (acc1 * b1**2 + v1 * v1 * b1) + d[2] * acc2 * b1)
    sin3 = -np.fft.rfft(rhs3).imag * 2 / n
    sin1 = -np.fft.rfft(rhs1).imag * 2 / n
    t2 = math.tanh(math.pi * ratio) ** 2
    scale = math.pi**2 * a**3 / 2
    b13 = 3 / 128 * (9 / t2**2 + 27 / t2 - 15 + t2 + 2 * t2**2)
    b33 = 3 / 128 * (-9 / t2**3 + 3 / t2**2 - 3 / t2 + 1)
    b31 = 1 / 128 * (3 / t2**2 + 18 / t2 - 5)
    assert sin3[1] / (s3**2 - s1**2) == pytest.approx(scale * b13, rel=1e-10)
    assert sin3[3] / (s3**2 - 9 * s1**2) == pytest.approx(scale * b33, rel=1e-10)
    assert sin1[3] / (s1**2 - 9 * s1**2) == pytest.approx(scale * b31, rel=1e-10)


@pytest.mark.parametrize("ratio", [0.3, 0.35, 0.5])
@pytest.mark.parametrize("freq", [0.85, 1.0, 1.1, 1.2])
def test_cubic_coefficient_is_the_harmonic_balance_of_the_modal_equations(ratio, freq):
    """beta1 = a cos(theta), theta = sigma t, beta2 from its own equation (mean / sigma2^2, 2-theta /
    (sigma2^2 - 4 sigma^2)): the cos(theta) part of beta1's nonlinear terms is m(sigma) a^3 at any sigma."""
    c = modal_coefficients(1.0, ratio, 9.81)
    d = c.d
    sigma = freq * c.sigma[0]
    a, n = 1e-2, 64
    theta = 2 * math.pi * np.arange(n) / n
    b1, v1, acc1 = a * np.cos(theta), -sigma * a * np.sin(theta), -sigma**2 * a * np.cos(theta)
    rhs2 = np.fft.rfft(-d[3] * acc1 * b1 - d[4] * v1 * v1)
    j = np.arange(rhs2.size)
    spec2 = rhs2 / (c.sigma[1] ** 2 - (j * sigma) ** 2)
    b2 = np.fft.irfft(spec2, n)
    v2 = np.fft.irfft(1j * j * sigma * spec2, n)
    acc2 = np.fft.irfft(-((j * sigma) ** 2) * spec2, n)
    nonlinear = d[0] * (acc1 * b2 + v1 * v2) + d[1] * (acc1 * b1**2 + v1 * v1 * b1) + d[2] * acc2 * b1
    cos1 = np.fft.rfft(nonlinear).real[1] * 2 / n
    assert cos1 == pytest.approx(float(cubic_coefficient(sigma, c)) * a**3, rel=1e-10)
