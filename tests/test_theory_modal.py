"""Nonlinear multimodal ODEs: settings, small-amplitude limit, forms, secular agreement, blow-up."""

import numpy as np
import pytest

from campaign.errors import InputError
from campaign.scene import Scene
from campaign.theory.coefficients import modal_coefficients, mode_shapes
from campaign.theory.duffing import branch_eta_extrema, secular_branches
from campaign.theory.linear import linear_eta_max, linear_series
from campaign.theory.modal import ModalSettings, integrate, integrate_many


def test_settings_round_trip_and_rejections():
    s = ModalSettings(damping=0.02, form="explicit", n_modes=9, steps_per_period=400)
    assert ModalSettings.from_dict(s.to_dict()) == s
    with pytest.raises(InputError, match="modal.dampnig"):
        ModalSettings.from_dict({"dampnig": 0.1})
    for key, value in (("form", "semi"), ("damping", -0.1), ("damping", 1.0), ("n_modes", 2),
                       ("steps_per_period", 3.5), ("blowup_ratio", 0.0)):
        with pytest.raises(InputError, match=key):
            ModalSettings.from_dict({key: value})


def test_sampling_is_checked():
    scene = Scene.from_ratios(0.001, 1.2)
    with pytest.raises(InputError, match="samples_per_period"):
        integrate(scene, ModalSettings(), 2, samples_per_period=30)
    with pytest.raises(InputError, match="n_periods"):
        integrate(scene, ModalSettings(), 0.0)


@pytest.mark.parametrize("form", ["implicit", "explicit"])
def test_tiny_amplitude_reproduces_linear_theory(form):
    """A/L = 1e-7: the ODE (RK4, from rest, damped, ramped) equals the closed-form linear
    solution to 1e-5 relative; the deviation is the nonlinearity, which scales with A (docs/theory.md 5)."""
    scene = Scene.from_ratios(1e-7, 0.8, ramp_periods=2.0)
    result = integrate(scene, ModalSettings(damping=0.02, form=form, n_modes=15), 20)
    assert result.status == "ok"
    lin = linear_series(scene, result.time, damping=0.02, n_modes=15)
    assert np.abs(result.eta - lin).max() < 1e-5 * np.abs(lin).max()
    np.testing.assert_allclose(result.eta, mode_shapes(15, scene.probe_positions, 1.0) @ result.beta, atol=1e-18)


def test_mode_truncation_of_the_default_is_converged_at_the_wall():
    """Modes 4.. are linear: the default n_modes gives eta5 and eta1 WEFD within 0.2% and 0.5% of
    201 modes (A/L = 0.01, T/T1 = 0.7, xi = 0.01); 15 modes are 1-2% off there."""
    scene = Scene.from_ratios(0.01, 0.7)
    default, fine = (integrate(scene, ModalSettings(damping=0.01, n_modes=n), 100)
                     for n in (ModalSettings().n_modes, 201))
    a, b = _wefd(default), _wefd(fine)
    assert abs(a[1] / b[1] - 1) < 2e-3 and abs(a[0] / b[0] - 1) < 5e-3


def test_small_amplitude_within_two_percent_of_linear_at_eta5():
    """A/L = 0.001, T = 1.5 T1 (issue 2 test): the modal WEFD at eta5 (damped, after the transient)
    against the converged steady linear eta_max, and the undamped series from rest against the
    linear series from rest. Measured -0.13 % and 0.83 % (of the largest linear eta5); tolerances
    0.3 % and 1.2 % (margins 2.3x and 1.4x). What is left is the nonlinearity: at A/L = 0.0005 both
    halve (-0.077 %, 0.41 %), and the undamped one is checked to do so."""
    scene = Scene.from_ratios(0.001, 1.5)
    damped = integrate(scene, ModalSettings(damping=0.02), 150)
    window = damped.time >= 100 * scene.sway.period
    steady = linear_eta_max(1.0, 0.35, 9.81, 0.001, [scene.sway.period], [0.05], 0.02)[0, 0]
    assert damped.eta[1, window].max() == pytest.approx(steady, rel=0.003)

    def undamped_deviation(amplitude):
        s = Scene.from_ratios(amplitude, 1.5)
        run = integrate(s, ModalSettings(damping=0.0), 30)
        lin = linear_series(s, run.time, damping=0.0, start="rest")
        return np.abs(run.eta[1] - lin[1]).max() / np.abs(lin[1]).max()

    full, half = undamped_deviation(0.001), undamped_deviation(0.0005)
    assert full < 0.012
    assert full / half == pytest.approx(2.0, rel=0.1)  # measured 2.04: it scales with A, a nonlinearity


def test_ode_steady_state_agrees_with_secular_equation_off_resonance():
    """A/L = 0.001, T/T1 = 0.9, 0.97, 1.03, 1.1, xi = 0.01: the ODE's steady beta1 fundamental matches
    the damped secular cubic to 5e-4 (docs/theory.md 5 quotes 0.05%), its wall eta_max the branch rebuild."""
    coeffs = modal_coefficients(n_modes=15)
    ratios = (0.9, 0.97, 1.03, 1.1)
    scenes = [Scene.from_ratios(0.001, r) for r in ratios]
    for form in ("implicit", "explicit"):
        for r, res in zip(ratios, integrate_many(scenes, ModalSettings(damping=0.01, form=form, n_modes=15), 300)):
            tail = res.beta[0, -2000:]          # last 20 periods, 100 samples each
            a_ode = abs(np.fft.rfft(tail)[20]) / 1000
            sb = secular_branches(coeffs, 0.001, [r], 0.01)
            a = sb.a[0, np.nanargmax(np.abs(sb.a[0, :2]))]
            assert a_ode == pytest.approx(abs(a), rel=5e-4)
            emax, _, _ = branch_eta_extrema(coeffs, 0.001, [r], [a], [0.01, 0.99], 0.01)
            np.testing.assert_allclose(res.eta[[0, 4], -2000:].max(axis=1), emax[0], rtol=2e-3)


def test_at_exact_resonance_the_ode_departs_from_the_secular_amplitude_by_order_a_squared():
    """At T = T1 the response is set by damping. The ODE damps mode 2 too, so beta2's 2-theta part lags
    and feeds a quadrature (damping-like) O(a^2) term back into mode 1; the secular cubic uses the
    undamped h2 and misses it (a harmonic balance with the damped beta2 reproduces the ODE's -2.0%).
    The relative departure falls by 4 when A halves (2.0%, 0.54%, 0.14% for A/L = 1e-3 .. 2.5e-4)."""
    coeffs = modal_coefficients(n_modes=15)
    amplitudes = (0.001, 0.0005, 0.00025)
    runs = integrate_many([Scene.from_ratios(a, 1.0) for a in amplitudes], ModalSettings(damping=0.01, n_modes=15), 400)
    dev = []
    for a, res in zip(amplitudes, runs):
        a_ode = abs(np.fft.rfft(res.beta[0, -2000:])[20]) / 1000
        dev.append(a_ode / np.nanmax(np.abs(secular_branches(coeffs, a, [1.0], 0.01).a[0])) - 1)
    assert dev[0] < -0.01
    np.testing.assert_allclose([dev[0] / dev[1], dev[1] / dev[2]], 4.0, rtol=0.1)


def test_forms_agree_off_resonance_and_second_mode_sets_up():
    """A/L = 0.01, T/T1 = 0.7: implicit and explicit forms within 1.2% (docs/theory.md 6); crests at the
    wall exceed troughs (the beta2 set-up), which linear theory cannot give."""
    scene = Scene.from_ratios(0.01, 0.7)
    a, b = (integrate(scene, ModalSettings(damping=0.02, form=f), 150) for f in ("implicit", "explicit"))
    w = a.time >= 100 * scene.sway.period
    ma, mb = a.eta[:, w].max(axis=1), b.eta[:, w].max(axis=1)
    np.testing.assert_allclose(ma[[0, 1, 3, 4]], mb[[0, 1, 3, 4]], rtol=0.012)
    assert a.eta[1, w].max() > 1.02 * -a.eta[1, w].min()
    assert np.mean(a.beta[1, w]) > 0


def test_blowup_is_flagged_not_silent():
    """A violent forcing at resonance without damping exceeds |beta1| = 0.8 L: status says so and
    the rest of the series is NaN."""
    scene = Scene.from_ratios(0.15, 1.0)
    res = integrate(scene, ModalSettings(damping=0.0), 10)
    assert res.status.startswith("invalid: |beta_1| > 0.8 L")
    first_nan = np.argmax(np.isnan(res.eta[0]))
    assert first_nan > 0 and np.isnan(res.eta[:, first_nan:]).all()
    assert np.abs(res.beta[0, :first_nan]).max() <= 0.8


def test_rk4_converges_at_fourth_order():
    """Halving the step divides the error (against 1600 steps per period) by 2^4 = 16."""
    scene = Scene.from_ratios(0.01, 0.9, ramp_periods=2.0)
    runs = {n: integrate(scene, ModalSettings(damping=0.01, steps_per_period=n), 20, samples_per_period=50).eta
            for n in (50, 100, 200, 1600)}
    err = {n: np.abs(runs[n] - runs[1600]).max() for n in (50, 100, 200)}
    assert err[50] / err[100] == pytest.approx(16, rel=0.1)
    assert err[100] / err[200] == pytest.approx(16, rel=0.1)


def _wefd(result, period_samples=100, transient=80):
    """Mean of the per-period maxima after ``transient`` periods (samples aligned with periods)."""
    eta = result.eta[:, transient * period_samples:-1]
    return eta.reshape(eta.shape[0], -1, period_samples).max(axis=2).mean(axis=1)


def test_form_spread_reproduces_the_theory_note():
    """docs/theory.md 6, h/L = 0.35, A/L = 0.01 (xi = 0.01, 100 periods, 80 transient): the two forms agree
    within 1.2% at the wall probes for |T/T1 - 1| >= 0.06, and their eta5 WEFD peaks sit on opposite
    sides of T1 (the implicit one at 0.98). 15 modes, as in the note."""
    off = (0.7, 0.8, 0.9, 0.94, 1.06, 1.1, 1.2)
    near = np.round(np.arange(0.95, 1.0501, 0.01), 3)
    scenes = [Scene.from_ratios(0.01, r) for r in off + tuple(near)]
    runs = {f: integrate_many(scenes, ModalSettings(damping=0.01, form=f, n_modes=15), 100)
            for f in ("implicit", "explicit")}
    wefd = {f: np.array([_wefd(r) for r in runs[f]]) for f in runs}
    walls = [0, 1, 3, 4]
    rel = np.abs(wefd["explicit"][: len(off), walls] / wefd["implicit"][: len(off), walls] - 1)
    assert rel.max() < 0.012
    peak = {f: near[np.argmax(wefd[f][len(off):, 1])] for f in wefd}
    assert peak["implicit"] == 0.98
    # the explicit peak is sharp on the right side of T1 (the hardening branch ends in a jump): on the
    # 0.01 grid it falls at 1.01 (eta5 0.512 against 0.480 at 1.02); on a 0.0025 grid at 1.0175
    # (0.558, then 0.480 at 1.02 and 0.327 at 1.0225): the note's 1.02, asserted within one step
    assert peak["explicit"] in (1.01, 1.02)
    fine = np.round(np.arange(1.0, 1.03001, 0.0025), 4)
    explicit = integrate_many([Scene.from_ratios(0.01, r) for r in fine],
                              ModalSettings(damping=0.01, form="explicit", n_modes=15), 100)
    assert abs(fine[np.argmax([_wefd(r)[1] for r in explicit])] - 1.02) <= 0.0025 + 1e-9


def test_doubling_frequency_example_of_the_theory_note():
    """docs/theory.md 8: xi = 0.01, A/L = 0.03, T/T1 = 1.28 (near 2 T2), eta5: Hann amplitude spectrum
    peaks at f* = 1, 2, 3 of 0.048, 0.072, 0.012 (quoted to 3 decimals; 15 modes as in the note)."""
    run = integrate(Scene.from_ratios(0.03, 1.28), ModalSettings(damping=0.01, n_modes=15), 200)
    e = run.eta[1, 100 * 100:200 * 100]
    w = np.hanning(e.size)
    amp = np.abs(np.fft.rfft((e - e.mean()) * w)) * 2 / w.sum()
    np.testing.assert_allclose(amp[[100, 200, 300]], [0.048, 0.072, 0.012], atol=5e-4)
