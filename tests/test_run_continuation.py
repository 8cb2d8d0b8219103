"""Continued runs (``campaign run --start-from``): continuous sway, exact restart, fingerprints, errors."""

import numpy as np
import pytest

from campaign.analysis.stopping import CONTINUED_RULE
from campaign.cli import main
from campaign.config import build_run_config
from campaign.errors import InputError, SceneError
from campaign.io import read_run
from campaign.runner import continue_from, run_scene
from campaign.scene import Sway

BASE = {"model": "modal", "amplitude": 0.01, "period_ratio": 1.05, "periods": 60.0}


def _run(tmp_path, name, start=None, rule=None, **options):
    config = build_run_config({**BASE, **options})
    if start is not None:
        config = continue_from(config, start)
    out = tmp_path / f"{name}.nc"
    assert run_scene(config, out, stopping=rule).ok
    return out, config


def test_sway_ramp_from_a_previous_sine_is_continuous_to_second_order():
    old = Sway(0.01, 1.30, phase=0.7)
    new = Sway(0.012, 1.35, ramp_periods=2.0, phase=0.7, previous=old)
    t0, t_end = np.array([0.0]), np.array([new.ramp_duration])
    for f in ("displacement", "velocity", "acceleration"):
        np.testing.assert_allclose(getattr(new, f)(t0, 1.0), getattr(old, f)(t0, 1.0), rtol=0, atol=1e-15)
        pure = Sway(0.012, 1.35, phase=0.7)
        np.testing.assert_allclose(getattr(new, f)(t_end, 1.0), getattr(pure, f)(t_end, 1.0), rtol=0, atol=1e-14)
    t = np.linspace(0.0, 3.0, 3001)  # x' and x'' are the derivatives of x
    x, v, a = (getattr(new, f)(t, 1.0) for f in ("displacement", "velocity", "acceleration"))
    np.testing.assert_allclose(np.gradient(x, t)[5:-5], v[5:-5], atol=1e-6)
    np.testing.assert_allclose(np.gradient(v, t)[5:-5], a[5:-5], atol=1e-4)
    with pytest.raises(SceneError, match="ramp_periods"):
        Sway(0.01, 1.3, previous=old)  # no ramp: the motion would jump


def test_phase_zero_sway_is_the_sine_from_rest_bit_for_bit():
    t = np.linspace(0.0, 10.0, 101)
    a, w = 0.02, 2 * np.pi / 1.3
    assert np.array_equal(Sway(0.02, 1.3).displacement(t, 1.0), a * np.sin(w * t))


def test_continued_modal_run_at_the_same_forcing_stays_on_its_steady_state(tmp_path):
    first, config = _run(tmp_path, "first", periods=300.0)  # steady by now
    second, cont = _run(tmp_path, "second", start=first, periods=40.0)
    whole, _ = _run(tmp_path, "whole", periods=340.0)
    eta, ref = read_run(second)["eta"].values, read_run(whole)["eta"].values[:, 30000:]
    np.testing.assert_allclose(eta, ref, rtol=0, atol=1e-12)  # the same trajectory: no new transient
    np.testing.assert_allclose(read_run(second)["tank_x"].values, read_run(whole)["tank_x"].values[30000:], atol=1e-13)
    # the adaptive stop of a continued run from a steady state at the same forcing: at its minimum
    stopped, _ = _run(tmp_path, "stopped", start=first, rule=CONTINUED_RULE, periods=100.0)
    assert read_run(stopped).attrs["adaptive_stop_periods"] == CONTINUED_RULE.min_periods
    attrs = read_run(second).attrs
    assert attrs["start_from_run"] == "first" and attrs["start_from_fingerprint"] == config.fingerprint()
    assert attrs["start_from_time"] == pytest.approx(300 * config.scene.sway.period)
    assert attrs["sway_phase"] == 0.0 and attrs["previous_period"] == config.scene.sway.period


def test_fingerprints_chain_and_runs_from_rest_keep_theirs(tmp_path):
    # the fingerprint the code gave before continued runs existed
    assert build_run_config(BASE).fingerprint() == "93d0cac02901fdcf"
    first, _ = _run(tmp_path, "first")
    other, _ = _run(tmp_path, "other", amplitude=0.011)
    a = continue_from(build_run_config({**BASE, "period_ratio": 1.06, "ramp_periods": 2.0}), first)
    b = continue_from(build_run_config({**BASE, "period_ratio": 1.06, "ramp_periods": 2.0}), other)
    plain = build_run_config({**BASE, "period_ratio": 1.06, "ramp_periods": 2.0})
    assert len({a.fingerprint(), b.fingerprint(), plain.fingerprint()}) == 3
    assert a.record()["start_from"] == {"fingerprint": read_run(first).attrs["fingerprint"]}
    assert "phase" not in a.record()["scene"] and "previous" not in a.record()["scene"]


def test_start_from_refuses_what_it_cannot_continue(tmp_path, capsys):
    first, _ = _run(tmp_path, "first")
    for options, match in (({"n_modes": 15}, "same model settings"), ({"probes": [0.05, 0.5]}, "same probes"),
                           ({"fill_depth": 0.4}, "same tank")):
        numerics = {"modal": {"n_modes": options.pop("n_modes")}} if "n_modes" in options else None
        config = build_run_config({**BASE, **options}, numerics)
        with pytest.raises(InputError, match=match) as info:
            continue_from(config, first)
        assert info.value.field == "--start-from"
    with pytest.raises(InputError, match="models modal"):
        continue_from(build_run_config({**BASE, "model": "linear"}), first)
    with pytest.raises(InputError, match="does not exist"):
        continue_from(build_run_config(BASE), tmp_path / "missing.nc")
    second = tmp_path / "second.nc"
    assert main(["run", "--start-from", str(first), "--period-ratio", "1.06", "--periods", "20", "--quiet",
                 "--out", str(second)]) == 0
    # a continued run's file reruns only with its predecessor given again
    assert main(["run", "--from", str(second), "--out", str(tmp_path / "again.nc")]) == 2
    assert "--start-from" in capsys.readouterr().err
    assert main(["run", "--from", str(second), "--start-from", str(first), "--out", str(tmp_path / "again.nc"),
                 "--quiet"]) == 0
    np.testing.assert_array_equal(read_run(tmp_path / "again.nc")["eta"].values, read_run(second)["eta"].values)
    assert main(["run", "--start-from", str(first), "--out", str(first)]) == 2


def _sweep(tmp_path, name, ratios, numerics, **options):
    """|beta_1| (m) at the end of each point of a continued sweep (the first from rest)."""
    previous, amplitudes = None, []
    for r in ratios:
        config = build_run_config({**options, "period_ratio": r, "periods": 800.0 if previous is None else 400.0,
                                   "ramp_periods": None if previous is None else 2.0}, numerics)
        if previous is not None:
            config = continue_from(config, previous)
        out = tmp_path / f"{name}-{r}.nc"
        assert run_scene(config, out, stopping=None if previous is None else CONTINUED_RULE).ok
        ds = read_run(out)
        omega = 2 * np.pi / ds.attrs["period"]
        amplitudes.append(float(np.hypot(ds["end_beta"].values[0], ds["end_rate"].values[0] / omega)))
        previous = out
    return dict(zip(ratios, amplitudes))


def test_up_and_down_sweeps_find_both_branches_where_the_duffing_theory_has_two(tmp_path):
    """h/L = 0.5 (soft spring), A/L = 0.003, xi = 0.005 (the setting of test_theory_duffing's loop):
    the Duffing folds are at T/T1 = 1.0248 and 1.0651. At 1.025 both sweeps and the theory have two
    branches, and the up sweep (from below) is on the upper one, the down sweep on the lower one;
    where the theory has one (1.015, 1.075) both sweeps agree. (The modal model's own upper branch
    ends near 1.0255, well before the theory's 1.065, so between them both sweeps are on the lower
    branch; docs/fidelity.md, "Both branches of the resonance".)"""
    from campaign.theory.coefficients import modal_coefficients
    from campaign.theory.duffing import fold_period_ratios, secular_branches

    numerics = {"modal": {"damping": 0.005, "n_modes": 15, "steps_per_period": 100}}
    scene = {"model": "modal", "amplitude": 0.003, "fill_depth": 0.5, "samples_per_period": 50}
    coeffs = modal_coefficients(1.0, 0.5, 9.81, n_modes=15)
    lo, hi = fold_period_ratios(coeffs, 0.003, 0.005, "forcing")
    assert lo < 1.025 < hi and not lo < 1.015 and not 1.075 < hi
    ratios = [1.015, 1.020, 1.022, 1.024, 1.025, 1.030, 1.075]
    up = _sweep(tmp_path, "up", ratios, numerics, **scene)
    down = _sweep(tmp_path, "down", ratios[::-1], numerics, **scene)
    upper, lower, _ = np.abs(secular_branches(coeffs, 0.003, [1.025], 0.005, "forcing").a[0])
    assert up[1.025] == pytest.approx(upper, rel=0.1) and down[1.025] == pytest.approx(lower, rel=0.15)
    assert up[1.025] > 2 * down[1.025]
    for r in (1.015, 1.075):
        assert up[r] == pytest.approx(down[r], rel=0.01)


def test_a_continued_sph_run_at_the_same_forcing_follows_its_predecessor(tmp_path):
    """N = 8, one period, then one more continued from its end state (RUN.nc.end): the same series
    as one run of two periods, up to rounding (the clock restarts at 0, the phase carries on)."""
    from campaign.io.checkpoint import end_state_path

    sph = {"model": "sph", "amplitude": 0.01, "period_ratio": 1.044, "resolution": 8, "samples_per_period": 20}
    first, _ = _run(tmp_path, "first", periods=1.0, **sph)
    assert end_state_path(first).is_file()
    second, config = _run(tmp_path, "second", start=first, periods=1.0, ramp_periods=1.0, **sph)
    whole, _ = _run(tmp_path, "whole", periods=2.0, **sph)
    eta, ref = read_run(second)["eta"].values, read_run(whole)["eta"].values[:, 20:]
    np.testing.assert_allclose(eta, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    assert read_run(second).attrs["start_from_fingerprint"] == read_run(first).attrs["fingerprint"]
    end_state_path(first).unlink()
    with pytest.raises(InputError, match="holds no final state"):
        continue_from(config, first)
