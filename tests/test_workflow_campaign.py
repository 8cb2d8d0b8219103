"""config/test.yaml end to end through `campaign sweep`: WEFD table, report, reuse, kill and resume."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from base64 import urlsafe_b64encode
from pathlib import Path

import numpy as np
import pytest
import yaml

from campaign.analysis.wefd import maxima_statistics
from campaign.errors import CampaignError
from campaign.io import read_run, read_wefd
from campaign.io.ownership import OWNER_FILE
from campaign.sweep import SweepBusy, SweepOptions, campaign_processes, run_sweep, sweep_lock
from campaign.theory.linear import linear_eta_max
from campaign.theory.validity import DEFAULT_LIMITS, resonance_ratios

REPO = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((REPO / "config" / "test.yaml").read_text())
TABLE = Path("results/test/wefd/modal.nc")


def _sweep_command(directory: Path, *extra: str, configfile: Path = REPO / "config" / "test.yaml") -> list[str]:
    return [sys.executable, "-m", "campaign", "sweep", "--snakefile", str(REPO / "Snakefile"),
            "--configfile", str(configfile), "--directory", str(directory), "--cores", "2", *extra]


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """The test campaign run once, uninterrupted, with its report."""
    directory = tmp_path_factory.mktemp("campaign")
    result = subprocess.run(_sweep_command(directory, "--report", str(directory / "report.html")),
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-4000:]
    return directory


def _t1(depth=0.35, length=1.0, g=9.81):
    k = math.pi / length
    return 2 * math.pi / math.sqrt(g * k * math.tanh(k * depth))


def test_wefd_table_of_the_test_campaign(finished):
    table = read_wefd(finished / TABLE)
    assert np.allclose(table["amplitude"], [0.01, 0.03]) and np.allclose(table["period_ratio"], [0.8, 1.3])
    assert (table["status"].values == "ok").all() and (table["model"].values == "modal").all()
    window = CONFIG["periods"] - CONFIG["transient_periods"]
    assert (table["n_maxima"].values == window).all()
    # the dask reduction equals a plain per-file reduction of the run files
    runs = [p for p in sorted((finished / "results/test/runs/modal").glob("*-*-*[0-9a-f].nc"))
            if read_run(p).attrs["status"] == "ok"]
    assert len(runs) == 4
    for path in runs:
        ds = read_run(path)
        stats = maxima_statistics(ds["time"].values, ds["eta"].values, ds.attrs["period"], CONFIG["transient_periods"])
        point = table.sel(amplitude=ds.attrs["amplitude"], period_ratio=ds.attrs["period_ratio"], method="nearest")
        np.testing.assert_allclose(point["eta_max_mean"].values, stats.eta_max_mean, rtol=1e-12)
        np.testing.assert_allclose(point["eta_max_std"].values, stats.eta_max_std, rtol=1e-9, atol=1e-15)
    # physics: damped steady states; eta5 against the damped linear steady state
    xi = CONFIG["regions"][0]["numerics"]["damping"]
    excess = {}
    for a in (0.01, 0.03):
        for r in (0.8, 1.3):
            point = table.sel(amplitude=a, period_ratio=r, method="nearest")
            eta5 = float(point["eta_max_mean"].sel(probe="eta5"))
            assert float(point["eta_max_std"].sel(probe="eta5")) < 0.02 * eta5  # steady: one maximum per period
            assert float(point["eta_max_mean"].sel(probe="eta95")) == pytest.approx(eta5, rel=0.01)  # wall symmetry
            linear = linear_eta_max(1.0, 0.35, 9.81, a, [r * _t1()], [0.05], damping=xi)[0, 0]
            excess[a, r] = eta5 / linear - 1.0
    # T/T1 = 0.8 lies outside every resonance band of the validity flags (T3, 2 T2, 3 T3: the nearest,
    # 2 T2 = 1.281, is 37 % away); 1.3 lies inside the 2 T2 band (1.5 % from it, the band is 2 %)
    resonances = resonance_ratios(1.0, 0.35, 9.81)
    band = DEFAULT_LIMITS.resonance_tolerance
    assert all(abs(0.8 - ratio) > 5 * band * ratio for ratio in resonances.values())
    assert abs(1.3 - resonances["2T2"]) <= band * resonances["2T2"]
    # off resonance at A/L = 0.01 the modal crest exceeds linear, one-sided (theory.md 6: 5-6 % at
    # T/T1 = 0.66-0.74, more nearer T1): measured +6.7 % at 0.8; asserted 5 ... 8.5 %
    assert 0.05 < excess[0.01, 0.8] < 0.085
    # the nonlinear excess (mode-2 set-up, relative size ~ A) grows with A: measured +11.0 points
    # (0.8) and +12.3 points (1.3, where the excess at A/L = 0.01 is -0.2 %) from 0.01 to 0.03
    assert all(excess[0.03, r] > excess[0.01, r] + 0.07 for r in (0.8, 1.3))


def test_a_failed_run_is_marked_and_listed_without_stopping_the_campaign(finished):
    table = read_wefd(finished / "results/test/wefd/blowup.nc")
    status = str(table["status"].values.item())
    assert status.startswith("invalid: |beta_1| > 0.01 L at t = ")
    assert np.isnan(table["eta_max_mean"].values).all() and (table["n_maxima"].values == 0).all()
    summary = (finished / "results/test/summary.html").read_text()
    assert "5 runs, 1 failed" in summary and "invalid: |beta_1| &gt; 0.01 L at t = " in summary


def test_report_and_figures_exist(finished):
    report = finished / "report.html"
    assert report.is_file() and report.stat().st_size > 50_000
    figures = finished / "results/test/figures"
    for name in ("wefd-A0.01.png", "wefd-A0.03.png"):
        assert (figures / name).stat().st_size > 10_000
    assert len(list(figures.glob("signals-A0.03-T1.3-*.png"))) == 1
    assert len(list(figures.glob("phase-A0.03-T1.3-*.png"))) == 1
    summary = (finished / "results/test/summary.html").read_text()
    assert "<td>run</td><td>5</td>" in summary  # the run rule's five jobs in the wall-time table


def test_rerun_recomputes_nothing_and_extension_runs_only_new_points(finished, tmp_path):
    """Rerunning the same campaign file finds nothing to do; extending its grid (the user edits the
    file that owns results/test/) runs only the new points. A copy under another path is another
    campaign and may not write there (tests/test_workflow_configfile.py)."""
    dry = subprocess.run(_sweep_command(finished, "--dry-run"), capture_output=True, text=True, timeout=300)
    assert dry.returncode == 0 and "Nothing to be done" in dry.stdout + dry.stderr
    owner = REPO / "config" / "test.yaml"
    extended = yaml.safe_load(owner.read_text())
    extended["regions"][0]["period_ratio"] = [0.8, 1.1, 1.3]
    edited = tmp_path / "test.yaml"
    edited.write_text(yaml.safe_dump(extended))
    record = finished / "results" / "test" / OWNER_FILE
    original = record.read_text()
    record.write_text(json.dumps({"configfiles": [str(edited.resolve())]}))  # as if the owner's file were edited
    try:
        dry = subprocess.run(_sweep_command(finished, "--dry-run", configfile=edited), capture_output=True,
                             text=True, timeout=300)
    finally:
        record.write_text(original)
    out = dry.stdout + dry.stderr
    assert dry.returncode == 0, out[-3000:]
    jobs = {line.split()[0]: int(line.split()[1]) for line in out.splitlines()
            if len(line.split()) == 2 and line.split()[1].isdigit()}
    assert jobs["run"] == 2  # the two new points (A/L = 0.01, 0.03 at T/T1 = 1.1), nothing else


def _completed_runs(directory: Path) -> dict[str, int]:
    """Status files of the runs Snakemake has recorded as finished (no incomplete marker left)."""
    out = {}
    for path in (directory / "results/test/runs").glob("*/*.status.json"):
        marker = urlsafe_b64encode(str(path.relative_to(directory)).encode()).decode()
        if not (directory / ".snakemake" / "incomplete" / marker).exists():
            out[path.name] = path.stat().st_mtime_ns
    return out


def _with_sph(tmp_path: Path) -> Path:
    """config/test.yaml plus one coarse SPH run that checkpoints every wall second."""
    config = yaml.safe_load((REPO / "config" / "test.yaml").read_text())
    config["checkpoint_wall"] = 1
    config["regions"].append({"name": "sph", "model": "sph", "amplitude": 0.01, "period_ratio": 1.044,
                              "resolution": 10, "periods": 4, "transient_periods": 1})
    path = tmp_path / "with-sph.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


PROC = pytest.mark.skipif(not Path("/proc/self").exists(),
                          reason="campaign_processes reads /proc (Linux only): elsewhere it finds no process")

SLEEPER = "import os, pathlib, time; pathlib.Path(os.environ['READY']).touch(); time.sleep(60)"
"""A process that touches $READY once it runs (its command line and working directory set) and sleeps."""


def _sleeper(args, cwd, ready):
    """Start ``python -c SLEEPER *args`` in ``cwd`` and wait until it has touched ``ready``."""
    proc = subprocess.Popen([sys.executable, "-c", SLEEPER, *args], cwd=cwd, env={**os.environ, "READY": str(ready)})
    deadline = time.monotonic() + 60
    while not ready.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    assert ready.exists(), "the sleeper did not start"
    return proc


@PROC
@pytest.mark.slow
def test_kill_and_resume_gives_the_same_tables(tmp_path):
    configfile = _with_sph(tmp_path)
    reference, killed = tmp_path / "reference", tmp_path / "killed"
    done = subprocess.run(_sweep_command(reference, configfile=configfile), capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-4000:]
    sph_runs = killed / "results/test/runs/sph"
    proc = subprocess.Popen(_sweep_command(killed, configfile=configfile), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None:
        if _completed_runs(killed) and list(sph_runs.glob("*.nc.ckpt")):
            break  # one run finished, the SPH run is mid-way with a checkpoint: kill now
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # snakemake, the wrapper and every job, at once
    proc.wait()
    done_before = _completed_runs(killed)
    assert 1 <= len(done_before) < 6 and list(sph_runs.glob("*.nc.ckpt")), "the kill should land mid-campaign"
    assert any((killed / ".snakemake/locks").iterdir())  # Snakemake's lock, left stale
    gone = time.monotonic() + 30  # SIGKILL is delivered asynchronously: on a loaded box a killed job
    while campaign_processes(killed) and time.monotonic() < gone:  # can take a moment to exit
        time.sleep(0.1)
    assert not campaign_processes(killed)
    resumed = subprocess.run(_sweep_command(killed, configfile=configfile), capture_output=True, text=True, timeout=900)
    assert resumed.returncode == 0, resumed.stderr[-4000:]
    after = _completed_runs(killed)
    assert len(after) == 6 and all(after[name] == mtime for name, mtime in done_before.items())
    (sph_status,) = (killed / "results/test/runs/sph").glob("*.status.json")
    assert json.loads(sph_status.read_text())["resumed_from_time"] > 0  # continued from its checkpoint
    for region in ("modal", "blowup", "sph"):
        a = read_wefd(killed / f"results/test/wefd/{region}.nc")
        b = read_wefd(reference / f"results/test/wefd/{region}.nc")
        for name in ("eta_max_mean", "eta_max_std", "n_maxima", "regime", "status"):
            np.testing.assert_array_equal(a[name].values, b[name].values)


@PROC
def test_sweep_refuses_while_the_campaign_is_alive(tmp_path):
    options = SweepOptions(snakefile=REPO / "Snakefile", configfile=REPO / "config" / "test.yaml", directory=tmp_path)
    # another sweep holds the lock
    with sweep_lock(tmp_path):
        with pytest.raises(SweepBusy, match="another campaign sweep is running"):
            run_sweep(options)
    # a Snakemake process (killed wrapper, live workflow) still works in the directory
    ready = tmp_path.parent / f"{tmp_path.name}-ready"  # outside the campaign directory
    ready.mkdir()
    live = _sleeper(["snakemake", "--cores", "2"], tmp_path, ready / "live")
    try:
        assert [pid for pid, _ in campaign_processes(tmp_path)] == [live.pid]
        with pytest.raises(SweepBusy, match=f"still running \\(pid {live.pid}"):
            run_sweep(options)
    finally:
        live.kill()
        live.wait()
    # an orphaned `campaign run` job still writing into the campaign counts; other runs started there do not
    sleeper = ["campaign", "run", "--model", "modal", "--out"]
    orphan = _sleeper(sleeper + ["results/test/runs/modal/x.nc"], tmp_path, ready / "orphan")
    other = _sleeper(sleeper + [str(tmp_path.parent / "elsewhere.nc")], tmp_path, ready / "other")
    try:
        assert [pid for pid, _ in campaign_processes(tmp_path)] == [orphan.pid]
    finally:
        for proc in (orphan, other):
            proc.kill()
            proc.wait()
    assert issubclass(SweepBusy, CampaignError)
