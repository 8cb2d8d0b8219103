"""campaign run --adaptive-stop: the online stop (SPH loop) and the offline cut (theory models) agree,
snapshots after the stop are skipped, and a stopped run's series is the start of the full one."""

from dataclasses import replace

import numpy as np
import pytest
import xarray as xr

from campaign.analysis.stopping import StoppingRule, first_stop
from campaign.cli import main
from campaign.config import build_run_config
from campaign.runner.adaptive import advance_adaptive, rule_for, stop_attrs

SPP = 40


class _FakeSim:
    """Stands in for campaign.sph.solver.Simulation: a known series sampled as the run advances."""

    def __init__(self, period, t1, decay):
        self.period, self.t1, self.decay = period, t1, decay
        self.time = 0.0
        self.calls = []

    def _eta(self, t):
        w = 2 * np.pi / self.period
        eta = np.sin(w * t) + 0.5 * np.exp(-self.decay * t) * np.sin(2 * np.pi / self.t1 * t)
        return np.stack([eta, -eta])

    def advance(self, t_end, progress=None):
        self.calls.append(t_end)
        self.time = t_end

    def series(self):
        n = int(round(self.time / (self.period / SPP))) + 1
        t = np.arange(n) * (self.period / SPP)
        return t, self._eta(t)


def test_online_stop_equals_the_offline_scan_and_skips_late_snapshots(caplog):
    config = build_run_config({"model": "sph", "amplitude": 0.01, "period_ratio": 0.7, "periods": 200,
                               "samples_per_period": SPP, "resolution": 10})
    T, t1 = config.scene.sway.period, config.scene.natural_period(1)
    rule = rule_for(config, StoppingRule())
    sim = _FakeSim(T, t1, decay=0.05)
    taken = []
    pending = [(10 * T, 10 * T), (190 * T, 190 * T)]
    decision = advance_adaptive(sim, config, rule, lambda s: None, pending, lambda s, r: taken.append(r))
    t_full = np.arange(200 * SPP + 1) * (T / SPP)
    offline = first_stop(t_full, sim._eta(t_full), T, t1, rule)
    assert decision is not None and decision.stop and offline.stop
    assert decision.periods == offline.periods
    assert sim.time == pytest.approx(decision.periods * T)
    np.testing.assert_allclose(decision.mean, offline.mean, rtol=1e-12)
    assert taken == [10 * T] and "skipped" in caplog.text


def test_without_convergence_the_run_goes_to_its_end():
    config = build_run_config({"model": "sph", "amplitude": 0.01, "period_ratio": 0.7, "periods": 60,
                               "samples_per_period": SPP, "resolution": 10})
    sim = _FakeSim(config.scene.sway.period, config.scene.natural_period(1), decay=0.0)
    assert advance_adaptive(sim, config, rule_for(config, StoppingRule()), lambda s: None, [], lambda s, r: None) is None
    assert sim.time == pytest.approx(config.duration)


class _NoisyDriftingSim(_FakeSim):
    """A forced response whose samples carry white noise (particle noise) and whose size grows by
    0.3 % per period: the noise sets a window of some 30 periods, and the drift never lets it stop."""

    def _eta(self, t):
        noise = np.random.default_rng(0).standard_normal(200 * SPP + 1)[: t.size]
        eta = (1 + 0.003 * t / self.period) * np.sin(2 * np.pi / self.period * t) + 0.04 * noise
        return np.stack([eta, -eta])


def test_the_noise_aware_rule_records_its_window_at_the_end():
    config = build_run_config({"model": "sph", "amplitude": 0.01, "period_ratio": 0.7, "periods": 80,
                               "samples_per_period": SPP, "resolution": 10})
    sim = _NoisyDriftingSim(config.scene.sway.period, config.scene.natural_period(1), decay=0.0)
    rule = rule_for(config, StoppingRule(noise_z=2.0))
    assert advance_adaptive(sim, config, replace(rule, noise_z=0.0), lambda s: None, [], lambda s, r: None) is None
    sim.time = 0.0
    decision = advance_adaptive(sim, config, rule, lambda s: None, [], lambda s, r: None)
    assert sim.time == pytest.approx(config.duration)
    assert decision is not None and "maximum duration" in decision.reason and decision.periods == 80
    # the run's end records the window its noise needs, not the shortest one
    assert rule.window_periods < decision.window <= 40 and decision.standard_error <= rule.tolerance
    attrs = stop_attrs(decision, rule)
    assert attrs["adaptive_stop_window_start"] == 80 - decision.window and '"noise_z": 2.0' in attrs["adaptive_stop_rule"]


def test_cli_modal_run_is_cut_at_the_stop(tmp_path):
    full, cut = tmp_path / "full.nc", tmp_path / "cut.nc"
    common = ["run", "--model", "modal", "--amplitude", "0.01", "--period-ratio", "1.5", "--periods", "200", "--quiet"]
    assert main(common + ["--out", str(full)]) == 0
    assert main(common + ["--adaptive-stop", "--out", str(cut)]) == 0
    a, b = xr.open_dataset(full), xr.open_dataset(cut)
    n = int(b.attrs["adaptive_stop_periods"])
    assert 40 <= n < 200 and "converged" in b.attrs["adaptive_stop"]
    assert b.sizes["time"] == n * 100 + 1
    np.testing.assert_array_equal(b["eta"].values, a["eta"].values[:, : b.sizes["time"]])
    assert int(b.attrs["adaptive_stop_window_start"]) == n - 20
    assert "adaptive_stop" not in a.attrs
    a.close(), b.close()


def test_cli_names_a_bad_stop_option(tmp_path, capsys):
    assert main(["run", "--model", "modal", "--amplitude", "0.01", "--period-ratio", "1.5", "--periods", "100",
                 "--adaptive-stop", "--stop-window", "1", "--out", str(tmp_path / "x.nc")]) == 2
    assert "--stop-window" in capsys.readouterr().err
