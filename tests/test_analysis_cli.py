"""``campaign wefd`` and ``campaign classify`` end to end on small generated run files."""

import json

import numpy as np
import pytest

from campaign.cli import main
from campaign.io import build_run_dataset, read_wefd, write_netcdf
from campaign.scene import Scene

SPP = 20


def _write(folder, amplitude, ratio, signal, status="ok"):
    scene = Scene.from_ratios(amplitude, ratio)
    period = scene.sway.period
    t = np.arange(40 * SPP) * (period / SPP)
    w = 2 * np.pi / period
    eta = np.outer(np.linspace(1, 2, 5) * amplitude, signal(w * t))
    path = folder / f"run_{amplitude}_{ratio}.nc"
    write_netcdf(build_run_dataset(scene, "modal", t, eta, status=status), path)
    return path


@pytest.fixture()
def runs(tmp_path):
    folder = tmp_path / "runs"
    folder.mkdir()
    for r in (0.8, 1.2):
        _write(folder, 0.01, r, np.sin)
        _write(folder, 0.02, r, lambda x: np.sin(x) + 1.2 * np.sin(2 * x + 0.5),
               status="ok" if r == 0.8 else "diverged at t = 1 s")
    return folder


def test_wefd_command_writes_table_and_csv(runs, tmp_path, capsys):
    out = tmp_path / "table" / "wefd.nc"
    assert main(["wefd", str(runs), "--transient-periods", "10", "--out", str(out)]) == 0
    assert "2 amplitudes x 2 period ratios x 5 probes, 1 failed run(s)" in capsys.readouterr().out
    table = read_wefd(out)
    assert table["regime"].values.tolist() == [["periodic-monochromatic"] * 2, ["doubling-frequency", "unclassified"]]
    np.testing.assert_allclose(table["eta_max_mean"].sel(amplitude=0.01).values, [np.linspace(1, 2, 5) * 0.01] * 2, rtol=1e-12)
    assert out.with_suffix(".csv").read_text().startswith("amplitude,period_ratio,probe")
    assert table.attrs["window_transient_periods"] == 10.0


def test_wefd_command_errors_are_one_line(runs, tmp_path, capsys):
    assert main(["wefd", str(runs), "--transient-periods", "45", "--out", str(tmp_path / "w.nc")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "transient_periods" in err and "starts at 45 periods" in err
    assert main(["wefd", str(runs), "--out", str(tmp_path / "w.txt")]) == 2
    assert "--out" in capsys.readouterr().err
    assert not (tmp_path / "w.nc").exists()
    text = tmp_path / "notes.nc"
    text.write_text("not netCDF")
    assert main(["wefd", str(text), "--out", str(tmp_path / "w.nc")]) == 2
    assert capsys.readouterr().err.strip() == f"campaign wefd: error: {text} is not a netCDF run file (NetCDF: Unknown file format)"
    assert main(["wefd", str(tmp_path / "missing.nc"), "--out", str(tmp_path / "w.nc")]) == 2
    assert capsys.readouterr().err.strip().endswith("missing.nc': no such file or folder")


def test_classify_command_text_and_json(runs, capsys):
    path = runs / "run_0.02_0.8.nc"
    assert main(["classify", str(path), "--transient-periods", "10"]) == 0
    text = capsys.readouterr().out
    assert "eta5: doubling-frequency" in text and "doubling_ratio: 1.2" in text
    assert main(["classify", str(path), "--transient-periods", "10", "--json", "--probe", "eta99"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["regime"] == "doubling-frequency" and doc["probe"] == "eta99"
    assert doc["features"]["doubling_ratio"] == pytest.approx(1.2, rel=1e-6)
    assert doc["thresholds"]["doubling_ratio"] == 0.5
    assert main(["classify", str(path), "--probe", "eta7"]) == 2
    assert "probe = 'eta7'" in capsys.readouterr().err
