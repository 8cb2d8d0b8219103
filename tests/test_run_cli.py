"""``campaign run`` with the theory models: run-file schema, reproduction from the file, errors."""

import json

import numpy as np
import pytest

from campaign.cli import main
from campaign.config import build_run_config
from campaign.io import read_run, read_status
from campaign.theory.linear import linear_series
from campaign.theory.modal import ModalSettings, integrate

SCENE = ["--amplitude", "0.01", "--period-ratio", "1.044"]


def _error_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_modal_run_file_schema_and_attributes(tmp_path):
    out = tmp_path / "runs" / "modal.nc"
    assert main(["run", "--model", "modal", *SCENE, "--periods", "4", "--quiet", "--out", str(out)]) == 0
    ds = read_run(out)
    assert ds.attrs["Conventions"] == "CF-1.11" and ds.attrs["featureType"] == "timeSeries"
    assert ds.attrs["model"] == "modal" and ds.attrs["status"] == "ok"
    assert list(ds["probe"].values) == ["eta1", "eta5", "eta50", "eta95", "eta99"]
    assert ds.sizes["time"] == 4 * 100 + 1
    np.testing.assert_allclose(np.diff(ds["time"].values), ds.attrs["period"] / 100, rtol=1e-12)
    for name in ds.variables:
        assert "long_name" in ds[name].attrs, name
        if name != "probe":
            assert "units" in ds[name].attrs, name
    for key in ("amplitude", "period_ratio", "period", "tank_length", "tank_height", "fill_depth", "duration_periods",
                "samples_per_period", "wall_time", "steps", "fingerprint", "setting_damping", "setting_form"):
        assert key in ds.attrs, key
    assert ds.attrs["steps"] == 4 * ModalSettings().steps_per_period
    # the series is the model's own: modal.integrate on the same scene
    config = build_run_config({"model": "modal", "amplitude": 0.01, "period_ratio": 1.044, "periods": 4})
    direct = integrate(config.scene, ModalSettings(), 4, 100)
    np.testing.assert_array_equal(ds["eta"].values, direct.eta)
    status = read_status(out.with_name("modal.status.json"))
    assert status["status"] == "ok" and status["fingerprint"] == config.fingerprint()


def test_run_file_alone_reproduces_the_run(tmp_path):
    first = tmp_path / "a.nc"
    numerics = tmp_path / "n.yaml"
    numerics.write_text("linear:\n  damping: 0.01\n  n_modes: 41\n")
    args = ["run", "--model", "linear", "--amplitude", "0.02", "--period-ratio", "0.9", "--fill-depth", "0.3",
            "--periods", "3", "--samples-per-period", "40", "--ramp-periods", "1", "--numerics", str(numerics)]
    assert main([*args, "--quiet", "--out", str(first)]) == 0
    assert main(["run", "--from", str(first), "--quiet", "--out", str(tmp_path / "b.nc")]) == 0
    a, b = read_run(first), read_run(tmp_path / "b.nc")
    np.testing.assert_array_equal(a["eta"].values, b["eta"].values)
    np.testing.assert_array_equal(a["time"].values, b["time"].values)
    assert a.attrs["fingerprint"] == b.attrs["fingerprint"]
    assert json.loads(b.attrs["settings_json"]) == {"damping": 0.01, "n_modes": 41, "start": "rest"}
    config = build_run_config({"model": "linear", "amplitude": 0.02, "period_ratio": 0.9, "fill_depth": 0.3,
                               "periods": 3, "samples_per_period": 40, "ramp_periods": 1.0})
    expected = linear_series(config.scene, a["time"].values, damping=0.01, n_modes=41)
    np.testing.assert_array_equal(a["eta"].values, expected)
    # an option given with --from overrides the recorded value, the rest stays
    assert main(["run", "--from", str(first), "--periods", "2", "--quiet", "--out", str(tmp_path / "c.nc")]) == 0
    c = read_run(tmp_path / "c.nc")
    assert c.sizes["time"] == 2 * 40 + 1 and c.attrs["fill_depth"] == 0.3
    # same series up to round-off (a shorter array changes the BLAS summation order of the modes)
    np.testing.assert_allclose(c["eta"].values, a["eta"].values[:, : 2 * 40 + 1], rtol=1e-12, atol=1e-15)


def test_failed_model_writes_status_and_exits_nonzero(tmp_path, capsys):
    numerics = tmp_path / "n.yaml"
    numerics.write_text("modal:\n  damping: 0.0\n  blowup_ratio: 0.001\n")
    out = tmp_path / "blow.nc"
    code = main(["run", "--model", "modal", "--amplitude", "0.03", "--period-ratio", "1.0", "--periods", "5",
                 "--numerics", str(numerics), "--quiet", "--out", str(out)])
    assert code == 3
    ds = read_run(out)
    assert ds.attrs["status"].startswith("invalid")
    status = read_status(tmp_path / "blow.status.json")
    assert status["status"] == ds.attrs["status"]


@pytest.mark.parametrize(
    "args, option",
    [
        (["--model", "modal", "--amplitude", "-0.01", "--period-ratio", "1.0"], "--amplitude"),
        (["--model", "fem", *SCENE], "--model"),
        (["--model", "modal", "--amplitude", "0.01", "--period-ratio", "zero"], "--period-ratio"),
        (["--model", "modal", *SCENE, "--periods", "-3"], "--periods"),
        (["--model", "linear", *SCENE, "--resolution", "20"], "--resolution"),
        (["--model", "modal", *SCENE, "--snapshots", "0.5"], "--snapshots"),
        (["--model", "modal", *SCENE, "--threads", "0"], "--threads"),
        (["--model", "modal", "--period-ratio", "1.0"], "--amplitude"),
    ],
)
def test_bad_options_give_one_line_naming_the_option(tmp_path, capsys, args, option):
    with pytest.raises(SystemExit) if option in ("--model", "--period-ratio") else _no_raise():
        code = main(["run", *args, "--out", str(tmp_path / "r.nc")])
        assert code == 2
    line = _error_line(capsys)
    assert line.startswith("campaign run: error:") and option in line
    assert not (tmp_path / "r.nc").exists()


def test_unwritable_output_folder_is_refused_before_running(tmp_path, capsys):
    blocker = tmp_path / "afile"
    blocker.write_text("a file where the folder should be")
    code = main(["run", "--model", "modal", *SCENE, "--out", str(blocker / "r.nc")])
    assert code == 2
    assert "--out" in _error_line(capsys)


class _no_raise:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


class _Stream:
    def __init__(self, tty):
        self.tty, self.text = tty, []

    def isatty(self):
        return self.tty

    def write(self, text):
        self.text.append(text)

    def flush(self):
        pass


def _feed(reporter, n=101):
    from campaign.runner import ProgressInfo

    for k in range(n):
        reporter(ProgressInfo(time=10.0 * k / (n - 1), t_end=10.0, steps=20 * k, wall=0.1 * k + 0.01))
    reporter.close()


def test_progress_log_lines_every_few_percent_and_quiet(caplog):
    from campaign.cli.progress import ProgressReporter, format_duration

    with caplog.at_level("INFO", logger="campaign.progress"):
        _feed(ProgressReporter(stream=_Stream(tty=False), every_percent=10.0))
    lines = [r.getMessage() for r in caplog.records if r.name == "campaign.progress"]
    assert len(lines) == 11  # 0, 10, ..., 100 %
    assert lines[5].startswith("t = 5 of 10 s (50%)") and "steps/s" in lines[5] and "ETA" in lines[5]
    caplog.clear()
    stream = _Stream(tty=True)
    with caplog.at_level("INFO", logger="campaign.progress"):
        _feed(ProgressReporter(quiet=True, stream=stream))
    assert not caplog.records and not stream.text
    assert format_duration(3725) == "1h02m05s" and format_duration(65) == "1m05s" and format_duration(4.2) == "4s"


def test_progress_bar_on_a_terminal():
    from campaign.cli.progress import ProgressReporter

    stream = _Stream(tty=True)
    _feed(ProgressReporter(stream=stream))
    text = "".join(stream.text)
    assert "10.000/10.000 s 100%" in text and "steps/s" in text and "ETA" in text


def test_dry_run_prints_every_resolved_setting(tmp_path, capsys):
    import yaml

    out = tmp_path / "never.nc"
    assert main(["run", "--model", "modal", *SCENE, "--periods", "4", "--dry-run", "--out", str(out)]) == 0
    printed = yaml.safe_load(capsys.readouterr().out)
    config = build_run_config({"model": "modal", "amplitude": 0.01, "period_ratio": 1.044, "periods": 4})
    assert printed["settings"] == ModalSettings().to_dict()
    assert printed["fingerprint"] == config.fingerprint() and printed["periods"] == 4
    assert not out.exists()
    # the printed settings work as a --numerics section
    numerics = tmp_path / "n.yaml"
    numerics.write_text(yaml.safe_dump({"modal": printed["settings"]}))
    assert main(["run", "--model", "modal", *SCENE, "--periods", "4", "--numerics", str(numerics), "--dry-run",
                 "--out", str(out)]) == 0
    assert yaml.safe_load(capsys.readouterr().out)["fingerprint"] == config.fingerprint()
