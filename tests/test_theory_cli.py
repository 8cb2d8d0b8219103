"""``campaign periods`` and ``campaign theory``: output, table schema, validity flags, bad options."""


import numpy as np
import pytest

from campaign.cli import main
from campaign.io import read_run, read_wefd
from campaign.io.runfile import settings_from_attrs
from campaign.theory.modal import ModalSettings


def test_periods_prints_modes_and_critical_depth(capsys):
    assert main(["periods", "--modes", "3"]) == 0
    out = capsys.readouterr().out
    assert "1.26512" in out and "0.81021" in out and "0.51721" in out
    assert "0.336801" in out


def test_periods_rejects_bad_depth(capsys):
    assert main(["periods", "--fill-depth", "1.5"]) == 2
    err = capsys.readouterr().err
    assert "tank.fill_depth = 1.5" in err and len(err.strip().splitlines()) == 1


def test_linear_table_schema_and_symmetry(tmp_path, capsys):
    out = tmp_path / "lin.nc"
    assert main(["theory", "--model", "linear", "--amplitude", "0.01", "--amplitude", "0.03",
                 "--period-ratio", "0.5:1.6:0.1", "--out", str(out)]) == 0
    ds = read_wefd(out)
    assert out.with_suffix(".csv").is_file()
    assert ds.sizes == {"amplitude": 2, "period_ratio": 12, "probe": 5}
    e = ds["eta_max_mean"]
    np.testing.assert_allclose(e.sel(probe="eta5"), e.sel(probe="eta95"), rtol=1e-12)
    np.testing.assert_allclose(e.sel(probe="eta50"), 0.0, atol=1e-12)
    assert (ds["eta_max_std"] == 0).all()
    assert ds.attrs["damping"] == 0.01 and ds.attrs["model"] == "linear"
    validity = ds["validity"].sel(amplitude=0.01)
    assert "near_T1" in str(validity.sel(period_ratio=1.0).item())
    assert str(validity.sel(period_ratio=0.7).item()) == "ok"


def test_duffing_table_has_branches_folds_and_band(tmp_path, capsys):
    out = tmp_path / "duf.nc"
    assert main(["theory", "--model", "duffing", "--amplitude", "0.01", "--m-at", "natural",
                 "--period-ratio", "0.7:1.3:0.01", "--out", str(out)]) == 0
    ds = read_wefd(out)
    assert list(ds["branch"].values) == ["upper", "lower", "unstable"]
    e = ds["eta_max_mean"].sel(amplitude=0.01, probe="eta5")
    # outside the secular range: NaN and flagged
    assert np.isnan(e.sel(period_ratio=0.7)).all()
    assert ds["validity"].sel(amplitude=0.01, period_ratio=0.7, branch="upper").item() == "outside_secular_range"
    # a hysteresis loop at T > T1: three branches between the two folds
    folds = ds["fold_period_ratio"].sel(amplitude=0.01).values
    assert np.isfinite(folds).sum() == 2 and (folds > 1).all()
    mid = float(np.round(folds.mean(), 2))
    assert np.isfinite(e.sel(period_ratio=mid)).all()
    assert ds["stable"].sel(amplitude=0.01, period_ratio=mid).values.tolist() == [1, 1, 0]
    assert (ds["eta_max_band_low"] <= ds["eta_max_band_high"]).where(np.isfinite(ds["eta_max_band_low"]), True).all()
    assert ds.attrs["m_at"] == "natural"


def test_modal_table_and_run_files(tmp_path, capsys):
    out = tmp_path / "modal.nc"
    runs = tmp_path / "runs"
    assert main(["theory", "--model", "modal", "--amplitude", "0.001", "--period-ratio", "0.8,1.5",
                 "--periods", "40", "--transient-periods", "10", "--damping", "0.05", "--form", "explicit",
                 "--runs-dir", str(runs), "--out", str(out)]) == 0
    ds = read_wefd(out)
    assert (ds["n_maxima"] == 30).all()
    assert ds.attrs["modal_form"] == "explicit" and ds.attrs["modal_damping"] == 0.05
    assert ds.attrs["window_transient_periods"] == 10.0
    assert (ds["status"] == "ok").all() and (ds["validity"] == "ok").all()
    # the band spans both forms; at A/L = 0.001 they coincide closely
    width = (ds["eta_max_band_high"] - ds["eta_max_band_low"]) / ds["eta_max_mean"]
    assert float(width.sel(probe="eta5").max()) < 1e-3
    files = sorted(runs.glob("*.nc"))
    assert len(files) == 2
    run = read_run(files[0])
    assert run.attrs["model"] == "modal" and run.attrs["status"] == "ok"
    assert ModalSettings.from_dict(settings_from_attrs(run.attrs)).form == "explicit"
    # the table's maxima are the per-period maxima of the run file's series after the transient
    t = run["time"].values
    eta5 = run["eta"].sel(probe="eta5").values[t >= 10 * run.attrs["period"] - 1e-9][:3000].reshape(30, 100)
    row = ds["eta_max_mean"].sel(amplitude=0.001, probe="eta5").sel(
        period_ratio=float(run.attrs["period_ratio"]), method="nearest")
    assert float(row) == pytest.approx(eta5.max(axis=1).mean(), rel=2e-3)


@pytest.mark.parametrize("argv, option", [
    (["--amplitude", "-0.01"], "--amplitude"),
    (["--damping", "1.5"], "--damping"),
    (["--samples-per-period", "3"], "--samples-per-period"),
    (["--modes", "2"], "--modes"),
    (["--transient-periods", "500"], "--transient-periods"),
    (["--fill-depth", "0"], "--fill-depth"),
])
def test_bad_options_give_one_line_naming_the_option(tmp_path, capsys, argv, option):
    base = ["theory", "--model", "modal", "--amplitude", "0.01", "--period-ratio", "0.9", "--out", str(tmp_path / "x.nc")]
    try:
        code = main(base + argv)
    except SystemExit as exc:  # argparse rejects the value while parsing
        code = exc.code
    err = capsys.readouterr().err.strip()
    assert code == 2 and option in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.nc").exists()


def test_write_modal_run_records_settings(tmp_path):
    from campaign.cli.theorytable import write_modal_run
    from campaign.scene import Scene

    scene = Scene.from_ratios(0.01, 1.2, ramp_periods=3.0)
    settings = ModalSettings(damping=0.03, n_modes=7)
    result = write_modal_run(scene, settings, 5, tmp_path / "m.nc", samples_per_period=40)
    run = read_run(tmp_path / "m.nc")
    assert run.attrs["model"] == "modal" and run.attrs["ramp_periods"] == 3.0
    assert ModalSettings.from_dict(settings_from_attrs(run.attrs)) == settings
    np.testing.assert_array_equal(run["eta"].values, result.eta)
    assert run.sizes["time"] == 201
