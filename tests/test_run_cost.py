"""The SPH cost estimate (campaign.runner.cost): its step count is the solver's, its calibration is
cached, and `campaign run` prints and records it before the run starts."""

import json
import math

import pytest
import yaml

from campaign.cli import main
from campaign.config import build_run_config
from campaign.io import read_run
from campaign.runner import cost
from campaign.sph import Simulation

SCENE = {"model": "sph", "amplitude": 0.01, "period_ratio": 1.5, "resolution": 10, "periods": 1}


def test_steps_per_interval_follows_the_solver_landing_rule():
    assert cost.steps_per_interval(2.0, 1.0) == 1
    assert cost.steps_per_interval(1.0, 1.0) == 1
    assert cost.steps_per_interval(0.4, 1.0) == 3      # 0.4, then 0.3 (half of 0.6), then 0.3
    assert cost.steps_per_interval(0.15, 1.0) == 7     # five of 0.15, then 0.125 twice (halved: 0.15 > 0.25 / 2)
    assert cost.steps_per_interval(0.3, 1.0) == 4      # 0.3, 0.3, then 0.2 and 0.2
    with pytest.raises(ValueError):
        cost.steps_per_interval(0.0, 1.0)


def test_predicted_time_step_and_steps_are_the_solvers_at_rest():
    """At N = 10 in the linear scene the first samples are taken from rest: the solver's own dt and
    step count over three sample intervals equal the estimate's (acoustic bound, 4 steps/sample)."""
    config = build_run_config(SCENE)
    particles, dt = cost._rest_time_step(config)
    sim = Simulation(config.scene, config.settings, output_interval=config.output_interval)
    assert sim.n_fluid == particles
    sim.advance(3 * config.output_interval)
    assert sim._system.bound.dt == pytest.approx(dt, rel=2e-3)
    assert sim.steps == 3 * cost.steps_per_interval(dt, config.output_interval)


def test_estimate_counts_every_remaining_sample_interval():
    config = build_run_config({**SCENE, "periods": 20})
    fixed = cost.Throughput(overhead=1e-3, per_particle=1e-5, calibrated="test")
    full = cost.estimate_sph_cost(config, fixed)
    particles, dt = cost._rest_time_step(config)
    per = cost.steps_per_interval(dt, config.output_interval)
    assert full.steps == 20 * config.samples_per_period * per
    assert full.wall_seconds == pytest.approx(full.steps * (1e-3 + 1e-5 * particles))
    half = cost.estimate_sph_cost(config, fixed, from_time=config.duration / 2)
    assert half.steps == full.steps // 2


def test_calibration_is_measured_once_and_cached(monkeypatch, tmp_path):
    monkeypatch.setenv("CAMPAIGN_CACHE_DIR", str(tmp_path))
    calls = []

    def fake(config, threads):
        calls.append(threads)
        return cost.Throughput(2e-3, 3e-5, f"test, {threads} thread(s)")

    monkeypatch.setattr(cost, "calibrate", fake)
    config = build_run_config(SCENE)
    first = cost.throughput_for(config, 1)
    again = cost.throughput_for(build_run_config({**SCENE, "resolution": 20}), 1)  # resolution is not in the key
    assert first == again and calls == [1]
    cost.throughput_for(config, 2)
    cost.throughput_for(build_run_config({**SCENE, "periods": 3}, {"sph": {"les": False}}), 1)
    assert calls == [1, 2, 1]
    assert len(json.loads(cost.cache_file().read_text())) == 3


def test_a_real_calibration_gives_positive_costs():
    found = cost.calibrate(build_run_config(SCENE), threads=1)
    assert found.per_particle > 0 and found.overhead >= 0
    assert math.isfinite(found.step_seconds(10_000))


def test_campaign_run_prints_and_records_the_estimate(tmp_path, capsys):
    args = ["run", "--model", "sph", "--amplitude", "0.01", "--period-ratio", "1.5", "--resolution", "8",
            "--periods", "0.2", "--threads", "1", "--out", str(tmp_path / "r.nc")]
    assert main([*args, "--dry-run"]) == 0
    captured = capsys.readouterr()
    printed = yaml.safe_load(captured.out)
    assert printed["estimated_wall_time"] > 0 and printed["estimated_steps"] > 0
    assert "campaign run: estimated" in captured.err and "1 thread(s)" in captured.err
    assert main(args) == 0
    ds = read_run(tmp_path / "r.nc")
    assert ds.attrs["estimated_steps"] == printed["estimated_steps"]
    assert ds.attrs["estimated_wall_time"] == pytest.approx(printed["estimated_wall_time"])
    assert ds.attrs["steps"] == ds.attrs["estimated_steps"]  # from rest, a fifth of a period: the rest dt holds
