"""Secular (Duffing-like) steady branches: spring type, folds, stability, labels (docs/theory.md 4)."""

import numpy as np
import pytest

from campaign.errors import InputError
from campaign.theory.coefficients import cubic_coefficient, modal_coefficients
from campaign.theory.duffing import BRANCHES, branch_eta_extrema, fold_period_ratios, secular_branches

RATIOS = np.round(np.arange(0.8, 1.2401, 0.005), 4)


def _peak_ratio(depth, damping, m_at):
    coeffs = modal_coefficients(1.0, depth, 9.81, n_modes=15)
    sb = secular_branches(coeffs, 0.01, RATIOS, damping, m_at)
    emax, _, _ = branch_eta_extrema(coeffs, 0.01, np.repeat(RATIOS, 3), sb.a.ravel(), [0.05], damping)
    emax = emax[:, 0].reshape(-1, 3)
    return RATIOS[np.nanargmax(np.nanmax(emax, axis=1))]


@pytest.mark.parametrize("m_at", ["forcing", "natural"])
@pytest.mark.parametrize("damping", [0.0, 0.01])
def test_soft_spring_at_035_hard_at_030(m_at, damping):
    """A/L = 0.01: the peak lies at T/T1 > 1 for h/L = 0.35 (soft) and < 1 for h/L = 0.30 (hard)."""
    assert _peak_ratio(0.35, damping, m_at) > 1.0
    assert _peak_ratio(0.30, damping, m_at) < 1.0


def test_small_forcing_gives_the_linear_first_mode():
    """A -> 0: the smallest root is a = P1 sigma^2 A / (sigma^2 - sigma1^2) (docs/theory.md 4.1); the two
    others of the undamped cubic sit on the backbone (free oscillation, a^2 = (sigma^2 - sigma1^2)/m).
    With damping only the linear root -Q / (c + i delta) remains."""
    c = modal_coefficients(n_modes=3)
    ratios = np.array([0.85, 0.95, 1.07, 1.2])
    s1 = c.sigma[0]
    sigma = s1 / ratios
    m = cubic_coefficient(sigma, c)
    lin = c.P[0] * sigma**2 * 1e-7 / (sigma**2 - s1**2)
    sb = secular_branches(c, 1e-7, ratios)
    for i in range(ratios.size):
        roots = sb.a[i][np.isfinite(sb.a[i].real)].real
        assert roots[np.argmin(np.abs(roots))] == pytest.approx(lin[i], rel=1e-6)
        backbone = (sigma[i] ** 2 - s1**2) / m[i]
        if backbone > 0:
            big = np.sort(np.abs(roots))[1:]
            np.testing.assert_allclose(big, np.sqrt(backbone), rtol=1e-4)
            assert sb.stable[i].sum() == 2
    damped = secular_branches(c, 1e-7, ratios, 0.01)
    assert (np.isfinite(damped.a.real).sum(axis=1) == 1).all()
    expected = -c.P[0] * sigma**2 * 1e-7 / (s1**2 - sigma**2 + 2j * 0.01 * s1 * sigma)
    np.testing.assert_allclose(np.nansum(np.nan_to_num(damped.a, nan=0.0), axis=1), expected, rtol=1e-6)


def test_undamped_folds_have_the_double_root_of_the_discriminant():
    """Undamped fold: 4 p^3 + 27 q^2 = 0, double root a = -3 P1 sigma^2 A / (2 (sigma1^2 - sigma^2));
    for the soft spring (h/L = 0.4, m at sigma1) a single fold at T > T1, and the upper branch never ends."""
    c = modal_coefficients(1.0, 0.4, 9.81, n_modes=3)
    folds = fold_period_ratios(c, 0.01, 0.0, "natural")
    assert folds.size == 1 and folds[0] > 1.0
    s1, sigma = c.sigma[0], c.sigma[0] / folds[0]
    m = cubic_coefficient(s1, c)
    p, q = (s1**2 - sigma**2) / m, c.P[0] * sigma**2 * 0.01 / m
    assert abs(4 * p**3 + 27 * q**2) < 1e-9 * 27 * q**2
    double = -3 * c.P[0] * sigma**2 * 0.01 / (2 * (s1**2 - sigma**2))
    near = secular_branches(c, 0.01, [folds[0] + 1e-7], 0.0, "natural")
    np.testing.assert_allclose(near.a[0, 1:].real, [double, double], rtol=2e-3)
    assert np.isfinite(secular_branches(c, 0.01, RATIOS, 0.0, "natural").a[:, 0]).all()


def test_damped_soft_spring_has_a_hysteresis_loop():
    """Damping closes the upper branch: two folds, both at T > T1 (h/L = 0.35, m at sigma1); three
    branches exist only between them, the middle one unstable, the outer ones stable."""
    c = modal_coefficients(n_modes=3)
    lo, hi = fold_period_ratios(c, 0.01, 0.01, "natural")
    assert 1.0 < lo < hi < 1.24
    inside = np.linspace(lo, hi, 7)[1:-1]
    sb = secular_branches(c, 0.01, inside, 0.01, "natural")
    assert np.isfinite(sb.a.real).all()
    assert sb.stable[:, 0].all() and sb.stable[:, 1].all() and not sb.stable[:, 2].any()
    assert (np.abs(sb.a[:, 0]) > np.abs(sb.a[:, 2])).all() and (np.abs(sb.a[:, 2]) > np.abs(sb.a[:, 1])).all()
    outside = secular_branches(c, 0.01, [lo - 0.01, hi + 0.01], 0.01, "natural")
    assert (np.isfinite(outside.a.real).sum(axis=1) == 1).all()
    # jump down past the end of the upper branch lands on the lower branch, jump up the reverse
    assert np.isfinite(outside.a[0, 0]) and np.isfinite(outside.a[1, 1])


def test_roots_solve_the_damped_cubic():
    c = modal_coefficients(n_modes=3)
    sb = secular_branches(c, 0.03, RATIOS, 0.01, "forcing")
    sigma = c.sigma[0] / RATIOS
    m = cubic_coefficient(sigma, c)
    for j in range(len(BRANCHES)):
        a = sb.a[:, j]
        ok = np.isfinite(a.real)
        lhs = (c.sigma[0] ** 2 - sigma**2 + m * np.abs(a) ** 2 + 2j * 0.01 * c.sigma[0] * sigma) * a
        np.testing.assert_allclose(lhs[ok], -c.P[0] * sigma[ok] ** 2 * 0.03, rtol=1e-8)


def test_branch_rebuild_is_antisymmetric_at_small_amplitude_and_bad_m_at():
    c = modal_coefficients(n_modes=61)
    sb = secular_branches(c, 1e-9, [0.9], 0.0)
    a = sb.a[0, np.isfinite(sb.a[0].real)]
    emax, emin, _ = branch_eta_extrema(c, 1e-9, [0.9], a, [0.05, 0.95], 0.0)
    np.testing.assert_allclose(emax[0, 0], emax[0, 1], rtol=1e-5)
    np.testing.assert_allclose(emax[0], -emin[0], rtol=1e-5)
    with pytest.raises(InputError, match="m_at"):
        secular_branches(c, 0.01, [1.0], 0.0, "resonant")


def test_ode_inside_the_hysteresis_loop_settles_on_the_stable_lower_branch():
    """h/L = 0.5 (soft), A/L = 0.003, xi = 0.005, m at the forcing frequency (what the ODE's harmonic
    balance gives): between the folds the ODE started from rest ends on the stable lower branch
    (within 1%), far from the unstable middle one."""
    from campaign.scene import Scene, Tank
    from campaign.theory.modal import ModalSettings, integrate_many

    tank = Tank(1.0, 1.0, 0.5)
    c = modal_coefficients(1.0, 0.5, 9.81, n_modes=15)
    lo, hi = fold_period_ratios(c, 0.003, 0.005, "forcing")
    ratios = np.linspace(lo, hi, 6)[1:-1]
    sb = secular_branches(c, 0.003, ratios, 0.005, "forcing")
    runs = integrate_many([Scene.from_ratios(0.003, r, tank) for r in ratios],
                          ModalSettings(damping=0.005, n_modes=15, steps_per_period=100), 800, samples_per_period=50)
    for a, run in zip(sb.a, runs):
        a_ode = abs(np.fft.rfft(run.beta[0, -1000:])[20]) / 500
        assert a_ode == pytest.approx(abs(a[1]), rel=0.01)
        assert a_ode < 0.5 * abs(a[2])
