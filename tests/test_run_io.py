"""Checkpoints, particle snapshots (netCDF, VTK), status files and atomic writes under a crash."""

import os
import signal
import subprocess
import sys
import textwrap
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from campaign.errors import CheckpointError, InputError, RunFileError
from campaign.io import (
    build_snapshot_dataset,
    checkpoint_path,
    load_checkpoint_for,
    read_checkpoint,
    read_snapshots,
    read_status,
    select_snapshot,
    snapshot_path,
    status_path,
    write_checkpoint,
    write_pvd,
    write_snapshots,
    write_status,
    write_vtu,
)

RECORD = {"model": "sph", "scene": {"amplitude": 0.01, "period": 1.32}, "settings": {"resolution": 10, "c0": 20.0}}


def _state():
    rng = np.random.default_rng(1)
    return {
        "x": rng.random(7),
        "ids": np.arange(7, dtype=np.int32),
        "flags": np.array([True, False, True]),
        "time": 0.123456789012345,
        "steps": 42,
        "integrator": "rk4",
        "adaptive": False,
        "series": {"eta": rng.random((5, 3)), "count": 3},
    }


def test_paths_beside_the_run_file(tmp_path):
    run = tmp_path / "runs" / "A0.01-T1.044.nc"
    assert checkpoint_path(run).name == "A0.01-T1.044.nc.ckpt"
    assert snapshot_path(run).name == "A0.01-T1.044.snap.nc"
    assert status_path(run).name == "A0.01-T1.044.status.json"
    assert checkpoint_path(run).parent == snapshot_path(run).parent == run.parent


def test_checkpoint_round_trip_is_exact(tmp_path):
    state = _state()
    path = write_checkpoint(tmp_path / "r.nc.ckpt", "abc", RECORD, state, extra={"snapshot_time": np.array([0.5])},
                            info={"time": 0.12, "steps": 42})
    back = read_checkpoint(path)
    assert back.fingerprint == "abc" and back.record == RECORD and back.info == {"time": 0.12, "steps": 42}
    for key in ("x", "ids", "flags"):
        assert back.state[key].dtype == state[key].dtype
        assert back.state[key].tobytes() == state[key].tobytes()
    assert back.state["time"] == state["time"] and type(back.state["time"]) is float
    assert back.state["steps"] == 42 and type(back.state["steps"]) is int
    assert back.state["integrator"] == "rk4" and back.state["adaptive"] is False
    assert back.state["series"]["count"] == 3
    np.testing.assert_array_equal(back.state["series"]["eta"], state["series"]["eta"])
    np.testing.assert_array_equal(back.extra["snapshot_time"], [0.5])


def test_foreign_checkpoint_is_refused_with_the_differences(tmp_path):
    path = write_checkpoint(tmp_path / "r.nc.ckpt", "abc", RECORD, _state())
    assert load_checkpoint_for(path, "abc", RECORD) is not None
    assert load_checkpoint_for(tmp_path / "none.ckpt", "abc", RECORD) is None
    other = {**RECORD, "settings": {"resolution": 20, "c0": 20.0}}
    with pytest.raises(CheckpointError) as info:
        load_checkpoint_for(path, "def", other)
    message = str(info.value)
    assert "settings.resolution: 10 -> 20" in message and "c0" not in message
    assert "--restart" in message


def test_unreadable_checkpoint_is_an_error_not_a_crash(tmp_path):
    bad = tmp_path / "r.nc.ckpt"
    bad.write_bytes(b"PK\x03\x04 truncated")
    with pytest.raises(CheckpointError, match="cannot be read"):
        read_checkpoint(bad)
    np.savez(tmp_path / "plain.npz", a=np.zeros(2))
    with pytest.raises(CheckpointError, match="not a campaign checkpoint"):
        read_checkpoint(tmp_path / "plain.npz")
    with pytest.raises(CheckpointError, match="object"):
        write_checkpoint(tmp_path / "o.ckpt", "abc", RECORD, {"bad": np.array([None, 1], dtype=object)})


CRASH = textwrap.dedent(
    """
    import os, signal, sys
    import numpy as np
    from campaign.io.atomic import write_atomic
    from campaign.io import write_checkpoint

    def crash(tmp):
        tmp.write_bytes(b"half of a file")
        os.kill(os.getpid(), signal.SIGKILL)

    target = sys.argv[1]
    if sys.argv[2] == "raw":
        write_atomic(target, crash)
    else:
        import campaign.io.checkpoint as ck
        def savez(fh, **arrays):
            fh.write(b"PK partial")
            os.kill(os.getpid(), signal.SIGKILL)
        ck.np.savez = savez
        write_checkpoint(target, "new", {}, {"x": np.zeros(3)})
    """
)


@pytest.mark.parametrize("kind", ["raw", "checkpoint"])
def test_killed_writer_never_leaves_a_complete_looking_file(tmp_path, kind):
    target = tmp_path / ("r.nc" if kind == "raw" else "r.nc.ckpt")
    if kind == "checkpoint":
        write_checkpoint(target, "old", RECORD, _state())
    proc = subprocess.run([sys.executable, "-c", CRASH, str(target), kind], capture_output=True)
    assert proc.returncode == -signal.SIGKILL
    if kind == "raw":
        assert not target.exists()
    else:
        assert read_checkpoint(target).fingerprint == "old"  # the previous checkpoint survives intact
    leftovers = [p.name for p in tmp_path.iterdir() if p != target]
    assert all(name.startswith(f".{target.name}.") and name.endswith(".tmp") for name in leftovers)


def _snapshots():
    rng = np.random.default_rng(2)
    parts = []
    for _ in range(2):
        parts.append({"x": rng.random(4), "y": rng.random(4) * 0.35, "u": rng.normal(size=4),
                      "v": rng.normal(size=4), "p": rng.random(4) * 3000, "rho": 1000 + rng.random(4)})
    attrs = {"tank_length": 1.0, "tank_height": 1.0, "fill_depth": 0.35, "period": 1.32, "amplitude": 0.01,
             "period_ratio": 1.0, "resolution": 10}
    return build_snapshot_dataset([0.1004, 0.5002], [0.1, 0.5], parts, attrs), parts


def test_snapshot_file_round_trip_and_selection(tmp_path):
    ds, parts = _snapshots()
    path = write_snapshots(ds, tmp_path / "r.snap.nc")
    back = read_snapshots(path)
    for name in ("x", "y", "u", "v", "p", "rho"):
        assert back[name].attrs["units"] and back[name].attrs["long_name"]
        np.testing.assert_array_equal(back[name].values[1], parts[1][name])
    assert float(select_snapshot(back, 0.5)["time"]) == 0.5002
    assert float(select_snapshot(back, 0.1)["requested_time"]) == 0.1
    with pytest.raises(InputError, match="--time"):
        select_snapshot(back, 0.3)
    with pytest.raises(RunFileError, match="different particle counts"):
        build_snapshot_dataset([0.0, 1.0], [0.0, 1.0], [parts[0], {k: v[:3] for k, v in parts[1].items()}], {})


def test_vtu_is_valid_xml_with_the_particle_data(tmp_path):
    ds, parts = _snapshots()
    path = write_vtu(select_snapshot(ds, 0.5), tmp_path / "s.vtu")
    root = ET.parse(path).getroot()
    assert root.get("type") == "UnstructuredGrid"
    piece = root.find("UnstructuredGrid/Piece")
    assert piece.get("NumberOfPoints") == "4" and piece.get("NumberOfCells") == "4"
    arrays = {a.get("Name"): np.array(a.text.split(), float) for a in piece.iter("DataArray") if a.get("Name")}
    np.testing.assert_allclose(arrays["pressure"], parts[1]["p"], rtol=1e-8)
    points = np.array(piece.find("Points/DataArray").text.split(), float).reshape(-1, 3)
    np.testing.assert_allclose(points[:, :2], np.column_stack([parts[1]["x"], parts[1]["y"]]), rtol=1e-8)
    np.testing.assert_allclose(arrays["velocity"].reshape(-1, 3)[:, 1], parts[1]["v"], rtol=1e-8)
    assert list(arrays["types"]) == [1, 1, 1, 1]  # VTK_VERTEX
    pvd = write_pvd(ds, tmp_path / "all.pvd")
    sets = ET.parse(pvd).getroot().findall("Collection/DataSet")
    assert [float(s.get("timestep")) for s in sets] == [0.1004, 0.5002]
    assert all((tmp_path / s.get("file")).is_file() for s in sets)


def test_status_file(tmp_path):
    path = write_status(tmp_path / "r.status.json", {"status": "density out of range", "failure_time": 0.3})
    assert read_status(path) == {"status": "density out of range", "failure_time": 0.3}
    with pytest.raises(RunFileError):
        write_status(tmp_path / "x.json", {"model": "sph"})
    (tmp_path / "junk.json").write_text("[1, 2]")
    with pytest.raises(RunFileError):
        read_status(tmp_path / "junk.json")
    assert not os.path.exists(tmp_path / "x.json")


def test_atomic_writes_get_the_usual_permissions(tmp_path):
    mask = os.umask(0o022)
    try:
        path = write_status(tmp_path / "r.status.json", {"status": "ok"})
    finally:
        os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o644
