"""Linear theory: natural periods, steady and transient forced response, damping (docs/theory.md 1-2)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from campaign.errors import InputError
from campaign.scene import Probe, Scene, Tank
from campaign.theory.coefficients import forcing_coefficients
from campaign.theory.linear import (
    compressible_period_ratio,
    linear_eta_max,
    linear_modal_amplitudes,
    linear_series,
    natural_period,
    natural_periods,
)

PROBES = (0.01, 0.05, 0.5, 0.95, 0.99)


def test_periods_against_closed_form_and_table():
    """T_n = 2 pi / sqrt(g k_n tanh(k_n h)), and docs/theory.md's table for the seed tank."""
    for length, depth, g in ((1.0, 0.35, 9.81), (2.5, 0.4, 9.80665)):
        for n in range(1, 8):
            k = n * math.pi / length
            assert natural_period(n, length, depth, g) == pytest.approx(2 * math.pi / math.sqrt(g * k * math.tanh(k * depth)), rel=1e-14)
    np.testing.assert_allclose(natural_periods(5), [1.26512, 0.81021, 0.65434, 0.56599, 0.50617], atol=5e-6)
    with pytest.raises(InputError, match="mode"):
        natural_period(0)


def test_steady_example_of_theory_note():
    """docs/theory.md 2.2: A/L = 0.01, T/T1 = 0.9, xi = 0, 51 modes: 0.05004, 0.05071, 0, 0.05071, 0.05004;
    the converged series (5001 modes) differs from 51 modes by less than 1e-3 relative."""
    t1 = natural_period(1)
    e51 = linear_eta_max(1.0, 0.35, 9.81, 0.01, [0.9 * t1], PROBES, 0.0, n_modes=51)[0]
    np.testing.assert_allclose(e51, [0.05004, 0.05071, 0.0, 0.05071, 0.05004], atol=6e-6)
    converged = linear_eta_max(1.0, 0.35, 9.81, 0.01, [0.9 * t1], PROBES, 0.0, n_modes=5001)[0]
    default = linear_eta_max(1.0, 0.35, 9.81, 0.01, [0.9 * t1], PROBES, 0.0)[0]
    np.testing.assert_allclose(e51, converged, rtol=1e-3, atol=1e-12)
    np.testing.assert_allclose(default, converged, rtol=1e-4, atol=1e-12)


@pytest.mark.parametrize("start", ["rest", "steady", "impulsive"])
@pytest.mark.parametrize("ramp", [0.0, 2.0])
def test_response_is_antisymmetric_about_the_centre(start, ramp):
    """eta(x) = -eta(L - x) at every time, with and without damping and ramp."""
    probes = tuple(Probe(f"p{i}", x) for i, x in enumerate((0.03, 0.2, 0.41, 0.59, 0.8, 0.97)))
    scene = Scene(tank=Tank(), sway=Scene.from_ratios(0.02, 0.83, ramp_periods=ramp).sway, probes=probes)
    t = np.linspace(0.0, 12.0, 601)
    eta = linear_series(scene, t, damping=0.02, start=start, n_modes=41)
    np.testing.assert_allclose(eta, -eta[::-1], atol=1e-15)
    assert np.abs(eta).max() > 1e-3


def test_from_rest_matches_direct_integration():
    """Closed-form steady + free modes equals a tight numerical solution of the modal ODEs,
    undamped and damped, with and without a ramp (docs/theory.md 2.3, 5)."""
    for ratio, xi, ramp in ((0.8, 0.0, 0.0), (1.45, 0.02, 0.0), (0.8, 0.02, 3.0)):
        scene = Scene.from_ratios(0.01, ratio, ramp_periods=ramp)
        n = 9
        sigma = 2 * math.pi / natural_periods(n)
        kn = np.arange(1, n + 1) * math.pi
        P = np.where(np.arange(1, n + 1) % 2 == 1, 4 * np.tanh(kn * 0.35) / (np.arange(1, n + 1) * math.pi), 0.0)

        def rhs(t, y):
            return np.concatenate([y[n:], P * float(scene.tank_acceleration(t)) - sigma**2 * y[:n] - 2 * xi * sigma * y[n:]])

        t = np.linspace(0, 10 * scene.sway.period, 500)
        sol = solve_ivp(rhs, (0, t[-1]), np.zeros(2 * n), t_eval=t, method="DOP853", rtol=1e-11, atol=1e-14)
        eta_num = np.cos(np.outer(scene.probe_positions, kn)) @ sol.y[:n]
        eta = linear_series(scene, t, damping=xi, start="rest", n_modes=n)
        assert np.abs(eta - eta_num).max() <= 1e-6 * np.abs(eta_num).max()


def test_impulsive_start_differs_from_rest_by_the_velocity_jump():
    """Impulsive start: beta_n'(0) = P_n A omega, so d eta/dt at t = 0 is sum P_n A omega f_n / L."""
    scene = Scene.from_ratios(0.01, 0.9)
    dt = 1e-6
    e = linear_series(scene, [0.0, dt], start="impulsive", n_modes=31)
    r = linear_series(scene, [0.0, dt], start="rest", n_modes=31)
    assert np.abs(e[:, 0]).max() < 1e-15 and np.abs(r[:, 0]).max() < 1e-15
    n = np.arange(1, 32)
    P = np.where(n % 2 == 1, 4 * np.tanh(n * math.pi * 0.35) / (n * math.pi), 0.0)
    expected = np.cos(np.outer(scene.probe_positions, n * math.pi)) @ (P * scene.amplitude * scene.sway.angular_frequency)
    np.testing.assert_allclose(e[:, 1] / dt, expected, rtol=1e-4, atol=1e-9)
    assert np.abs(r[:, 1] / dt).max() < 1e-4


@pytest.mark.parametrize("mode", [1, 3])
def test_undamped_response_grows_without_bound_near_resonance(mode):
    """Undamped steady eta_max ~ 1/|T - T_n| as T -> T1 and T -> T3 (from both sides)."""
    tn = natural_period(mode)
    for side in (-1.0, 1.0):
        eps = np.array([1e-2, 1e-3, 1e-4, 1e-5])
        e = linear_eta_max(1.0, 0.35, 9.81, 0.01, tn * (1 + side * eps), [0.05], 0.0)[:, 0]
        assert np.all(np.diff(e) > 0)
        np.testing.assert_allclose(e[1:] * eps[1:], e[-1] * eps[-1], rtol=0.02)
        assert e[-1] > 1e3 * e[0] / 2


def test_damping_bounds_the_peak():
    """At T = T1 the damped first mode has |B_1| = P1 A / (2 xi); the response is finite."""
    t1 = natural_period(1)
    P1 = 4 * math.tanh(0.35 * math.pi) / math.pi
    xi = 0.01
    one_mode = linear_eta_max(1.0, 0.35, 9.81, 0.01, [t1], [0.0], xi, n_modes=1)[0, 0]
    assert one_mode == pytest.approx(P1 * 0.01 / (2 * xi), rel=1e-12)
    assert np.isfinite(linear_eta_max(1.0, 0.35, 9.81, 0.01, [t1], PROBES, xi)).all()


def test_damped_transient_decays_to_steady():
    scene = Scene.from_ratios(0.01, 0.9)
    t = scene.sway.period * np.linspace(150, 152, 201)
    rest = linear_series(scene, t, damping=0.02, start="rest", n_modes=21)
    steady = linear_series(scene, t, damping=0.02, start="steady", n_modes=21)
    assert np.abs(rest - steady).max() < 1e-6 * np.abs(steady).max() + 1e-12


def test_a_detuned_first_mode_changes_only_the_first_modal_amplitude():
    """first_period (an SPH model's own first period) replaces sigma_1 alone: B_1 follows the
    single-mode closed form P_1 A w^2 / (w^2 - sigma_1'^2), the other modes stay theory's."""
    period, t1 = 1.5 * natural_period(1), 0.98 * natural_period(1)
    nominal = linear_modal_amplitudes(1.0, 0.35, 9.81, 0.01, period)[0]
    detuned = linear_modal_amplitudes(1.0, 0.35, 9.81, 0.01, period, first_period=t1)[0]
    w, s1 = 2 * math.pi / period, 2 * math.pi / t1
    assert detuned[0].real == pytest.approx(forcing_coefficients(1, 1.0, 0.35)[0] * 0.01 * w**2 / (w**2 - s1**2),
                                            rel=1e-12)
    np.testing.assert_array_equal(detuned[1:], nominal[1:])
    same = linear_eta_max(1.0, 0.35, 9.81, 0.01, period, [0.05], first_period=natural_period(1))
    np.testing.assert_allclose(same, linear_eta_max(1.0, 0.35, 9.81, 0.01, period, [0.05]), rtol=1e-12)
    with pytest.raises(InputError, match="first_period"):
        linear_modal_amplitudes(1.0, 0.35, 9.81, 0.01, period, first_period=-1.0)


def test_bad_arguments_are_named():
    scene = Scene.from_ratios(0.01, 0.9)
    with pytest.raises(InputError, match="damping"):
        linear_series(scene, [0.0], damping=1.5)
    with pytest.raises(InputError, match="start"):
        linear_series(scene, [0.0], start="sudden")


@pytest.mark.parametrize("mode", [1, 3])
def test_compressibility_lengthens_the_period_as_its_large_c0_expansion_says(mode):
    """T(c0)/T - 1 against G omega^2 / (4 k^2 c0^2), G = 1 + 2kh / sinh(2kh): the expansion's own
    error is O(c0^-4), so it must agree to about 1 % of the excess at c0 = 40 and far better at
    400; the excess falls like 1 / c0^2 and vanishes for an incompressible fluid."""
    length, depth, g = 1.0, 0.35, 9.81
    k = mode * math.pi / length
    omega = 2 * math.pi / natural_period(mode, length, depth, g)
    big_g = 1 + 2 * k * depth / math.sinh(2 * k * depth)
    for c0, tolerance in ((40.0, 1e-2), (400.0, 1e-4)):
        excess = compressible_period_ratio(mode, c0, length, depth, g) - 1
        assert excess == pytest.approx(big_g * omega**2 / (4 * k**2 * c0**2), rel=tolerance)
    assert 0 < compressible_period_ratio(mode, 80.0) - 1 < compressible_period_ratio(mode, 20.0) - 1
    assert compressible_period_ratio(mode, 1e6) == pytest.approx(1.0, abs=1e-10)


def test_compressible_period_needs_a_sound_speed_above_the_phase_speed():
    with pytest.raises(InputError, match="sound_speed"):
        compressible_period_ratio(1, 1.0)   # the first mode's phase speed is 1.58 m/s
    with pytest.raises(InputError, match="mode"):
        compressible_period_ratio(0, 20.0)
