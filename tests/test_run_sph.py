"""``campaign run --model sph``: schema of a short coarse run, snapshots, kill-and-resume, failures.

Coarsest useful resolution (N = 10: 290 fluid particles) over a fraction of a forcing period, so
each run takes seconds; the solver's own accuracy is tested by the SPH tests, here the run
machinery is: what the file holds, that a SIGKILLed run resumed from its checkpoint gives the
uninterrupted series bit for bit on one thread, and that failures are recorded, not lost.
"""

import csv
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numba
import numpy as np
import pytest

from campaign.cli import main
from campaign.config import build_run_config, build_run_controls
from campaign.errors import InputError
from campaign.io import read_checkpoint, read_run, read_snapshots, read_status
from campaign.runner import config_from_run_file

RHO0, G = 1000.0, 9.81
COMMON = ["run", "--model", "sph", "--resolution", "10", "--amplitude", "0.01", "--period-ratio", "1.044", "--threads", "1"]


def _campaign(*args, check=True):
    """Run ``campaign ARGS`` in this process (numba's compiled kernels are loaded once)."""
    threads = numba.get_num_threads()
    try:
        code = main(list(args))
    finally:
        numba.set_num_threads(threads)
    if check:
        assert code == 0, f"campaign {' '.join(args)} exited {code}"
    return code


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """0.2 periods at N = 10 with snapshots at t = 0 and 0.1 s and VTK output."""
    out = tmp_path_factory.mktemp("sph") / "short.nc"
    _campaign(*COMMON, "--periods", "0.2", "--snapshots", "0,0.1", "--vtk", "--quiet", "--out", str(out))
    return out


def test_sph_run_file_schema_and_attributes(short_run):
    ds = read_run(short_run)
    a = ds.attrs
    assert a["Conventions"] == "CF-1.11" and a["featureType"] == "timeSeries"
    assert a["model"] == "sph" and a["status"] == "ok" and a["resolution"] == 10 and a["setting_resolution"] == 10
    assert ds.sizes["time"] == 20 + 1  # 0.2 periods x 100 samples per period, both ends
    np.testing.assert_allclose(ds["time"].values, np.arange(21) * a["period"] / 100, rtol=0, atol=1e-12)
    for name in ds.variables:
        assert "long_name" in ds[name].attrs, name
        if name != "probe":
            assert "units" in ds[name].attrs, name
    # diagnostics on their own, coarser axis, covering the run
    t_diag = ds["diagnostic_time"].values
    assert 1 < t_diag.size < ds.sizes["time"] and t_diag[0] == 0.0
    for name in ("diagnostic_dt", "diagnostic_max_density_deviation", "diagnostic_kinetic_energy"):
        assert ds[name].dims == ("diagnostic_time",)
    # fluid area from the particles: L h within a particle row
    dr = a["fill_depth"] / a["resolution"]
    assert abs(ds["diagnostic_volume"].values[0] - a["tank_length"] * a["fill_depth"]) < a["tank_length"] * dr
    # still surface at t = 0 within a fraction of a particle spacing
    assert np.max(np.abs(ds["eta"].values[:, 0])) < 0.5 * dr / a["tank_length"]
    # the c0 check: c0 from the weakly compressible rule, and the run's own maxima
    assert a["c0"] >= 10 * np.sqrt(G * a["fill_depth"]) - 1e-9
    assert a["max_speed"] >= float(ds["diagnostic_max_speed"].max()) > 0.0  # over every sample, not just the kept ones
    assert a["mach_number"] == pytest.approx(a["max_speed"] / a["c0"])
    assert a["c0_check"] == "ok" and a["max_density_deviation"] <= 0.01
    # the stated stability bounds over the whole run (campaign.analysis.bounds): kept, and recorded
    assert a["bounds_broken"] == "none" and "still_level_drift" not in a  # forced: no still level
    assert 0.0 < abs(a["volume_drift"]) < 1e-3 and np.isfinite(a["energy_budget_fraction"])
    assert a["particle_count"] > 0 and a["steps"] > 0 and a["wall_time"] > 0
    assert a["simulated_time"] == pytest.approx(0.2 * a["period"], rel=1e-12)
    assert not short_run.with_name("short.nc.ckpt").exists()
    assert read_status(short_run.with_name("short.status.json"))["status"] == "ok"
    # the file alone gives back the configuration (campaign run --from)
    options = {"model": "sph", "resolution": 10, "amplitude": 0.01, "period_ratio": 1.044, "periods": 0.2}
    assert config_from_run_file(short_run) == build_run_config(options)
    assert a["fingerprint"] == build_run_config(options).fingerprint()


def test_a_still_water_run_records_its_level_drift(tmp_path):
    """Amplitude 0: the still-level bound applies (0.1 dr), measured on the probes' mean level."""
    out = tmp_path / "still.nc"
    _campaign("run", "--model", "sph", "--resolution", "10", "--amplitude", "0", "--period-ratio", "1",
              "--periods", "0.5", "--threads", "1", "--quiet", "--out", str(out))
    a = read_run(out).attrs
    assert 0.0 < a["still_level_drift"] < 0.1 and a["bounds_broken"] == "none"


def test_sph_controls_check_snapshot_times():
    config = build_run_config({"model": "sph", "resolution": 10, "amplitude": 0.01, "period_ratio": 1.0,
                               "periods": 2})
    controls = build_run_controls(config, snapshots=[0.5], snapshot_every=config.scene.sway.period)
    np.testing.assert_allclose(controls.snapshot_times, [0.0, 0.5, config.scene.sway.period, config.duration])
    with pytest.raises(InputError, match="--snapshots"):
        build_run_controls(config, snapshots=[config.duration * 1.01])
    with pytest.raises(InputError, match="--resolution"):
        build_run_config({"model": "sph", "resolution": 2, "amplitude": 0.01, "period_ratio": 1.0})
    with pytest.raises(InputError, match="sph.resolution"):
        build_run_config({"model": "sph", "amplitude": 0.01, "period_ratio": 1.0}, {"sph": {"resolution": 2}})


def test_snapshots_hold_the_hydrostatic_start_and_draw(short_run, tmp_path, capsys):
    snap_file = short_run.with_name("short.snap.nc")
    ds = read_snapshots(snap_file)
    assert list(ds["requested_time"].values) == [0.0, 0.1]
    dt_out = ds.attrs["period"] / 100  # taken at the probe sample time nearest the requested one
    np.testing.assert_array_equal(ds["time"].values, [0.0, round(0.1 / dt_out) * dt_out])
    assert ds.sizes["particle"] == read_run(short_run).attrs["particle_count"]
    first = ds.isel(snapshot=0)
    # hydrostatic initial state of the weakly compressible fluid: dp/dy = -rho g with the linear
    # equation of state p = c0^2 (rho - rho0) and p = 0 at the still level y = h gives
    # rho = rho0 exp(g (h - y) / c0^2)
    c0 = read_run(short_run).attrs["c0"]
    rho = RHO0 * np.exp(G * (ds.attrs["fill_depth"] - first["y"].values) / c0**2)
    np.testing.assert_allclose(first["rho"].values, rho, rtol=1e-12)
    np.testing.assert_allclose(first["p"].values, c0**2 * (first["rho"].values - RHO0), rtol=1e-12)
    assert np.all(first["u"].values == 0.0) and np.all(first["v"].values == 0.0)
    # VTK collection written by the run
    pvd = short_run.with_name("short.snap.pvd")
    sets = ET.parse(pvd).getroot().findall("Collection/DataSet")
    assert len(sets) == 2 and all(short_run.with_name(s.get("file")).is_file() for s in sets)
    # campaign snapshot: a PNG figure and a single .vtu
    png = tmp_path / "snap.png"
    _campaign("snapshot", str(snap_file), "--time", "0.1", "--out", str(png))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    vtu = tmp_path / "snap.vtu"
    _campaign("snapshot", str(snap_file), "--time", "0", "--out", str(vtu))
    assert ET.parse(vtu).getroot().get("type") == "UnstructuredGrid"
    assert _campaign("snapshot", str(snap_file), "--time", "0.06", "--out", str(png), check=False) == 2
    assert "--time" in capsys.readouterr().err


PROCESS_COUNTERS = ("diagnostic_evaluations", "diagnostic_neighbour_builds")
"""Diagnostics that count work of the process that wrote them (they restart after a resume)."""


RESUMABLE = [*COMMON, "--periods", "0.3", "--snapshots", "0.02,0.35", "--checkpoint-every", "0.03", "--quiet"]


@pytest.fixture(scope="module")
def whole_run(tmp_path_factory):
    """The uninterrupted run the interrupted ones must reproduce (checkpoints written, never read)."""
    whole = tmp_path_factory.mktemp("whole") / "whole.nc"
    _campaign(*RESUMABLE, "--out", str(whole))
    return whole


GATED_RUN = """
import os, sys, time
from pathlib import Path
import campaign.runner.sph as sph
from campaign.cli import main

gate, after = Path(os.environ["CAMPAIGN_TEST_GATE"]), float(os.environ["CAMPAIGN_TEST_AFTER"])
write = sph._Driver.checkpoint

def checkpoint(self, sim):
    write(self, sim)
    if sim.time >= after and not gate.exists():
        gate.touch()  # the checkpoint at >= after is on disk: hold until signalled
        deadline = time.monotonic() + 240
        while not sph.STOP.is_set() and time.monotonic() < deadline:
            time.sleep(0.01)

sph._Driver.checkpoint = checkpoint
sys.exit(main(sys.argv[1:]))
"""
"""``campaign run`` whose first checkpoint at t >= CAMPAIGN_TEST_AFTER holds the run (after the file
is written) until a signal arrives, so a signal sent once CAMPAIGN_TEST_GATE exists always finds
the run unfinished, with that checkpoint on disk: no race between the run and the test's clock."""


def _start_and_stop(out, stop_signal, after_time):
    """Start ``campaign run RESUMABLE`` in a subprocess; send ``stop_signal`` once it holds after
    writing its first checkpoint at t >= ``after_time`` s; return the exit status."""
    gate = out.with_name(out.name + ".gate")
    env = {**os.environ, "CAMPAIGN_TEST_GATE": str(gate), "CAMPAIGN_TEST_AFTER": repr(after_time)}
    proc = subprocess.Popen([sys.executable, "-c", GATED_RUN, *RESUMABLE, "--out", str(out)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 240
    try:
        while time.monotonic() < deadline and proc.poll() is None and not gate.exists():
            time.sleep(0.01)
        assert gate.exists(), "the run never reached its checkpoint at t >= after_time"
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, stop_signal)
        proc.wait(timeout=60)
    gate.unlink()
    return proc.returncode


def _assert_same_run(whole, out):
    a, b = read_run(whole), read_run(out)
    assert a.attrs["steps"] == b.attrs["steps"]
    np.testing.assert_array_equal(a["time"].values, b["time"].values)
    np.testing.assert_array_equal(a["eta"].values, b["eta"].values)
    for name in a.data_vars:
        if name.startswith("diagnostic_") and name not in PROCESS_COUNTERS:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    sa = read_snapshots(whole.with_name("whole.snap.nc"))
    sb = read_snapshots(out.with_name(out.name[:-3] + ".snap.nc"))
    for name in ("time", "x", "y", "u", "v", "p", "rho"):
        np.testing.assert_array_equal(sa[name].values, sb[name].values, err_msg=name)
    assert not out.with_name(out.name + ".ckpt").exists()
    assert not [p.name for p in out.parent.iterdir() if p.name.startswith(".")]  # no temporaries left behind


def test_killed_run_resumes_bit_for_bit_and_refuses_a_foreign_checkpoint(whole_run, tmp_path, capsys):
    out = tmp_path / "killed.nc"
    ckpt = tmp_path / "killed.nc.ckpt"
    assert _start_and_stop(out, signal.SIGKILL, 0.1) == -signal.SIGKILL, "the run ended before it could be killed"
    assert not out.exists()  # nothing complete-looking at the output path
    killed_at = read_checkpoint(ckpt).info["time"]
    assert 0.1 <= killed_at < 0.3 * read_run(whole_run).attrs["period"]

    capsys.readouterr()
    assert _campaign(*[a if a != "0.01" else "0.02" for a in RESUMABLE], "--out", str(out), check=False) == 2
    err = capsys.readouterr().err
    assert "other settings" in err and "scene.amplitude: 0.01 -> 0.02" in err
    assert ckpt.exists() and not out.exists()

    _campaign(*RESUMABLE, "--out", str(out))  # resumes by default (here in this process: the state is the file's)
    assert read_run(out).attrs["resumed_from_time"] == killed_at > 0.0 == read_run(whole_run).attrs["resumed_from_time"]
    _assert_same_run(whole_run, out)


def test_snapshots_and_checkpoints_do_not_change_the_run(whole_run, tmp_path):
    plain = tmp_path / "plain.nc"
    _campaign(*COMMON, "--periods", "0.3", "--quiet", "--out", str(plain))
    a, b = read_run(whole_run), read_run(plain)
    assert a.attrs["steps"] == b.attrs["steps"]
    np.testing.assert_array_equal(a["eta"].values, b["eta"].values)
    np.testing.assert_array_equal(a["diagnostic_dt"].values, b["diagnostic_dt"].values)


def test_sigterm_stops_with_a_checkpoint_and_the_run_resumes(whole_run, tmp_path):
    out = tmp_path / "stopped.nc"
    assert _start_and_stop(out, signal.SIGTERM, 0.06) == 128 + signal.SIGTERM
    assert not out.exists()
    stopped = read_checkpoint(tmp_path / "stopped.nc.ckpt").info
    stopped_at = stopped["time"]
    assert 0.06 <= stopped_at < 0.3 * read_run(whole_run).attrs["period"]
    _campaign(*RESUMABLE, "--resume", "--out", str(out))
    assert read_run(out).attrs["resumed_from_time"] == stopped_at
    # the CPU time of the stopped session is carried: the run file's is both sessions' (the study's cost)
    assert read_run(out).attrs["cpu_time"] > stopped["cpu_time"] > 0.0
    _assert_same_run(whole_run, out)
    # --resume without a checkpoint is an error, not a fresh start
    assert _campaign(*RESUMABLE, "--resume", "--out", str(tmp_path / "fresh.nc"), check=False) == 2


def test_diverging_run_writes_status_and_exits_nonzero(tmp_path):
    numerics = tmp_path / "low_c0.yaml"
    numerics.write_text("sph:\n  sound_speed: 3.0\n")  # g h / c0^2 = 0.38: density far outside 0.7 ... 1.3 rho0
    out = tmp_path / "diverged.nc"
    assert _campaign(*COMMON, "--periods", "0.2", "--numerics", str(numerics), "--quiet", "--out", str(out),
                     check=False) == 3
    ds = read_run(out)
    status = read_status(tmp_path / "diverged.status.json")
    assert ds.attrs["status"] != "ok" and status["status"] == ds.attrs["status"]
    assert "failure_time" in ds.attrs and "failure_step" in ds.attrs and "failure_particle" in ds.attrs
    assert 0.0 <= ds.attrs["failure_time"] < 0.2 * ds.attrs["period"]
    assert ds["time"].values[-1] <= ds.attrs["failure_time"]  # the series up to the failure
    assert status["failure_step"] == ds.attrs["failure_step"]
    assert not (tmp_path / "diverged.nc.ckpt").exists()


def test_the_run_file_carries_the_energy_budget_and_the_benchmark_reads_it(short_run, tmp_path):
    """Every term's work is a diagnostic series (J/m, from 0 at t = 0), and benchmarks/energy_budget.py
    prints the budget over a window, which closes (remainder within 1 % of the frame's work)."""
    ds = read_run(short_run)
    for term in ("pressure", "eddy_viscosity", "wall_eddy_viscosity", "density_diffusion", "shifting", "frame"):
        series = ds[f"diagnostic_energy_{term}"]
        assert series.attrs["units"] == "J m-1" and series.values[0] == 0.0
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "energy_budget.py"
    table = tmp_path / "budget.csv"
    done = subprocess.run([sys.executable, str(script), str(short_run), "--window", "0", "0.2", "--csv", str(table)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    (row,) = list(csv.DictReader(table.open()))
    assert row["scale"] == "frame work" and float(row["scale_J_per_m"]) > 0 and row["frame_pct"] == "+100.0"
    assert abs(float(row["remainder_pct"])) < 1.0
    assert row["window_periods"] == "0-0.2" and row["command"].startswith("python benchmarks/energy_budget.py")
    assert "eddy_viscosity" in done.stdout
    missing = subprocess.run([sys.executable, str(script), str(tmp_path / "none.nc")], capture_output=True,
                             text=True, timeout=300)
    assert missing.returncode == 2 and "no such file" in missing.stderr
