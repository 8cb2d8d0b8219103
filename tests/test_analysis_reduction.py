"""Campaign reduction with xarray + dask against a plain numpy reduction; failed and bad runs."""

import numpy as np
import pytest
import xarray as xr

from campaign.analysis.reduction import reduce_campaign, reduce_campaign_loop
from campaign.errors import InputError, RunFileError, WindowError
from campaign.io import build_run_dataset, read_wefd, write_netcdf
from campaign.scene import Scene

AMPLITUDES = [0.005, 0.01, 0.02, 0.03, 0.04]
RATIOS = [0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5]
SPP = 20  # samples per period (divisible by 4: crests on samples)
N_PERIODS = 32
TRANSIENT = 6
FAILED = (0.03, 1.2)


def _series(i, j, scene):
    """Five probes; each period k has its own crest a_pk (random), so every std differs from 0."""
    period = scene.sway.period
    t = np.arange(N_PERIODS * SPP) * (period / SPP)
    crest = np.random.default_rng(100 * i + j).uniform(0.5, 1.5, size=(5, N_PERIODS)) * scene.sway.amplitude_ratio
    return t, np.repeat(crest, SPP, axis=1) * np.sin(2 * np.pi * t / period)


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    folder = tmp_path_factory.mktemp("runs")
    for i, a in enumerate(AMPLITUDES):
        for j, r in enumerate(RATIOS):
            scene = Scene.from_ratios(a, r)
            t, eta = _series(i, j, scene)
            status = "diverged: particle left the tank at t = 2 s" if (a, r) == FAILED else "ok"
            ds = build_run_dataset(scene, "modal" if j % 2 else "linear", t, eta, status=status)
            write_netcdf(ds, folder / f"run_{i}_{j}.nc")
    return folder


def _numpy_reduction():
    """Plain numpy: the per-period maxima are a reshape + max, whatever the code under test does."""
    shape = (len(AMPLITUDES), len(RATIOS), 5)
    mean, std = np.empty(shape), np.empty(shape)
    for i, a in enumerate(AMPLITUDES):
        for j, r in enumerate(RATIOS):
            _, eta = _series(i, j, Scene.from_ratios(a, r))
            maxima = eta[:, TRANSIENT * SPP:].reshape(5, N_PERIODS - TRANSIENT, SPP).max(axis=2)
            mean[i, j], std[i, j] = maxima.mean(axis=1), maxima.std(axis=1)
    return mean, std


def test_dask_reduction_of_50_files_equals_a_numpy_reduction(campaign, tmp_path):
    out = tmp_path / "wefd.nc"
    table = reduce_campaign([campaign], out, transient_periods=TRANSIENT, workers=2)
    mean, std = _numpy_reduction()
    fi, fj = AMPLITUDES.index(FAILED[0]), RATIOS.index(FAILED[1])
    ok = np.ones(mean.shape[:2], dtype=bool)
    ok[fi, fj] = False
    np.testing.assert_allclose(table["amplitude"].values, AMPLITUDES)
    np.testing.assert_allclose(table["period_ratio"].values, RATIOS)
    np.testing.assert_allclose(table["eta_max_mean"].values[ok], mean[ok], rtol=1e-12)
    np.testing.assert_allclose(table["eta_max_std"].values[ok], std[ok], rtol=1e-9)
    assert np.all(table["n_maxima"].values[ok] == N_PERIODS - TRANSIENT)
    # the failed run is marked, not fatal
    assert np.all(np.isnan(table["eta_max_mean"].values[fi, fj])) and np.all(table["n_maxima"].values[fi, fj] == 0)
    assert table["status"].values[fi, fj].startswith("diverged")
    assert table["regime"].values[fi, fj] == "unclassified"
    assert (table["status"] == "ok").sum() == 49
    assert list(table["model"].values[0, :2]) == ["linear", "modal"]  # mixed models per point
    assert table.attrs["regime_probe"] == "eta5" and table.attrs["window_transient_periods"] == TRANSIENT
    on_disk = read_wefd(out)
    xr.testing.assert_identical(on_disk[["eta_max_mean", "regime", "status"]].load(), table[["eta_max_mean", "regime", "status"]])
    assert out.with_suffix(".csv").is_file()


def test_dask_and_loop_reductions_agree(campaign):
    files = [f for f in sorted(campaign.glob("*.nc")) if f.stem.split("_")[1] in ("0", "1")]  # 2 amplitudes x 10 ratios
    threads = reduce_campaign(files, transient_periods=TRANSIENT, workers=2)
    loop = reduce_campaign_loop(files, transient_periods=TRANSIENT)
    xr.testing.assert_identical(threads, loop)


def test_duplicate_points_short_runs_and_missing_files_are_named(campaign, tmp_path):
    dup = tmp_path / "copy.nc"
    dup.write_bytes((campaign / "run_0_0.nc").read_bytes())
    with pytest.raises(RunFileError, match="both hold A/L = 0.005, T/T1 = 0.6"):
        reduce_campaign([campaign / "run_0_0.nc", campaign / "run_0_1.nc", dup], transient_periods=TRANSIENT)
    with pytest.raises(WindowError, match=r"run file .*run_0_[01].nc.*window starts at 40 periods"):
        reduce_campaign([campaign / "run_0_0.nc", campaign / "run_0_1.nc"], transient_periods=40)
    with pytest.raises(InputError, match="RUN"):
        reduce_campaign([tmp_path / "nowhere"])
    with pytest.raises(RunFileError, match="do not combine"):
        reduce_campaign([campaign / "run_0_0.nc", campaign / "run_1_1.nc"], transient_periods=TRANSIENT)


def test_dask_reduction_in_batches_equals_the_loop(campaign):
    """50 files in batches of 7 (the last one short) and of 1: the same table as the loop, the failed run included."""
    loop = reduce_campaign_loop([campaign], transient_periods=TRANSIENT)
    for batch in (7, 1):
        xr.testing.assert_identical(reduce_campaign([campaign], transient_periods=TRANSIENT, batch_files=batch), loop)
    # a grid point missing, the two halves of the grid in different batches, a bad batch size: all named
    files = sorted(campaign.glob("*.nc"))
    with pytest.raises(RunFileError, match="do not combine.*49 given; no run at A/L = 0.04, T/T1 = 1.5"):
        reduce_campaign([f for f in files if f.stem != "run_4_9"], transient_periods=TRANSIENT, batch_files=7)
    with pytest.raises(RunFileError, match="run_0_0.nc is given more than once"):
        reduce_campaign([*files, files[0]], transient_periods=TRANSIENT, batch_files=7)
    with pytest.raises(InputError, match="batch_files"):
        reduce_campaign([campaign], batch_files=0)


def test_sph_points_carry_the_bounds_their_runs_broke(tmp_path, caplog):
    """Every SPH run file records the stability bounds it broke (campaign.analysis.bounds); the table
    keeps the numbers and flags the point. Theory points have none to record; an SPH file from before
    the record says it was not checked."""
    runs = tmp_path / "runs"
    runs.mkdir()
    broken = {(0.01, 0.6): "none", (0.01, 0.7): "energy_budget_fraction", (0.02, 0.6): None, (0.02, 0.7): "theory"}
    for k, ((a, r), flag) in enumerate(broken.items()):
        scene = Scene.from_ratios(a, r)
        t, eta = _series(k, k, scene)
        model = "linear" if flag == "theory" else "sph"
        extra = {"bounds_broken": flag} if flag not in (None, "theory") else {}
        write_netcdf(build_run_dataset(scene, model, t, eta, extra_attrs=extra), runs / f"run_{k}.nc")
    out = tmp_path / "wefd.nc"
    with caplog.at_level("WARNING", logger="campaign.analysis.reduction"):
        table = reduce_campaign([runs], out, transient_periods=TRANSIENT)
    assert table["bounds_broken"].values.tolist() == [["none", "energy_budget_fraction"], ["not checked", ""]]
    assert np.all(np.isfinite(table["eta_max_mean"].values))  # flagged, not dropped
    assert "1 of 4 runs broke a stated stability bound" in caplog.text
    xr.testing.assert_identical(reduce_campaign_loop([runs], transient_periods=TRANSIENT), table)
    assert read_wefd(out)["bounds_broken"].values.tolist() == table["bounds_broken"].values.tolist()
    csv = out.with_suffix(".csv").read_text().splitlines()
    assert csv[0].endswith(",bounds_broken") and sum(line.endswith(",energy_budget_fraction") for line in csv) == 5


def test_a_campaign_runs_folder_is_searched_by_model(campaign, tmp_path):
    """results/<name>/runs/<model>/*.nc: the folder works at any depth; --model picks one model where
    two models hold the same point; snapshots are skipped."""
    runs = tmp_path / "runs"
    for model in ("modal", "sph"):
        (runs / model).mkdir(parents=True)
    for j, r in enumerate(RATIOS[:3]):
        for model in ("modal", "sph"):
            ds = build_run_dataset(Scene.from_ratios(0.01, r), model, *_series(1, j, Scene.from_ratios(0.01, r)))
            write_netcdf(ds, runs / model / f"A0.01-T{r}.nc")
    (runs / "sph" / "A0.01-T0.6.snap.nc").write_bytes(b"a particle snapshot, not a run file")
    xr.Dataset({"eta_max_mean": ("period_ratio", [0.1])}).to_netcdf(runs / "wefd.nc")  # a table beside the runs
    with pytest.raises(RunFileError, match=r"runs of modal and sph: reduce one model at a time \(--model modal\)"):
        reduce_campaign([runs], transient_periods=TRANSIENT)
    for model in ("modal", "sph"):
        table = reduce_campaign([runs], transient_periods=TRANSIENT, model=model)
        assert table.sizes["period_ratio"] == 3 and set(table["model"].values.ravel()) == {model}
    with pytest.raises(InputError, match=r"--model = 'linear': no run file of this model among 6 \(they hold: modal, sph\)"):
        reduce_campaign([runs], transient_periods=TRANSIENT, model="linear")


def test_a_file_that_is_not_a_run_file_is_named_in_one_line(tmp_path):
    text = tmp_path / "notes.nc"
    text.write_text("not netCDF")
    with pytest.raises(RunFileError, match=r"notes.nc is not a netCDF run file"):
        reduce_campaign([text])
    other = tmp_path / "other.nc"
    xr.Dataset({"x": ("t", np.arange(3.0))}).to_netcdf(other)
    with pytest.raises(RunFileError, match=r"other.nc is netCDF but not a run file"):
        reduce_campaign([other])
    with pytest.raises(InputError, match=r"RUN = '.*missing.nc': no such file or folder"):
        reduce_campaign([tmp_path / "missing.nc"])
