"""WEFD table of a campaign: the run files reduced with xarray + dask, in bounded batches, into one table.

``reduce_campaign`` takes the run files ``BATCH_FILES`` at a time. Each batch is opened with
``xarray.open_mfdataset`` (netCDF4 engine, no index built on ``time``, so opening reads metadata
only; every combine option explicit) whose preprocessing turns each file into a lazy per-run
record (one dask task per file that reads that file's series, takes its maxima and labels its
regime), combined ``nested`` along a new ``run`` dimension (a batch is not a grid). The batch is
then computed on ``workers`` threads (reads serialised by xarray's HDF5 lock), and only its small
computed numbers (statistics, regime code, model, status per run; about 1 kB a file) are kept;
its lazy records (about 50-70 kB a file of xarray objects and dask graph) are dropped before the
next batch is opened. So a run's series is in memory only while its task runs, at most
``_OPEN_FILES`` files are held open, and peak memory is bounded by one batch, whatever the number
of files. Within a batch files are opened and preprocessed one after the other (``parallel=True``
under dask's synchronous scheduler; opening netCDF files from several threads at once crashes
netCDF-C/HDF5). The (amplitude x period_ratio) grid is assembled from the kept numbers at the end.

A run whose ``status`` attribute is not "ok" is not read: its point gets NaN statistics,
``n_maxima`` = 0, the regime ``unclassified`` and its status in the table's ``status`` variable.
An SPH run that broke a stated stability bound (campaign.analysis.bounds) keeps its numbers and
names the bounds in ``bounds_broken`` ("none" when it kept them all; empty for theory points).
Mixed models are allowed; ``model`` says which produced each point. The runs must form a full
(amplitude x period_ratio) grid, share the probes and the tank, and have one file per grid point:
duplicates and different tanks are named before each batch is computed, different probes when
they meet (in a batch, or between batches), a grid with missing points once every batch is done.

Runs continued from another run's state (``campaign run --start-from``, run-file attribute
``branch`` up or down) are reduced over their own adaptive-stop window
(``campaign.analysis.wefd.run_transient``), branch by branch: the table then has a ``branch``
dimension (``from_rest``, ``up``, ``down``) after ``period_ratio``, and a point a branch lacks
(its chain ended before it) is NaN with the status ``not run``.

``reduce_campaign_loop`` does the same one file after the other without dask (reference and
benchmark baseline).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Iterable

import dask
import dask.array as da
import numpy as np
import xarray as xr

from campaign.analysis.bounds import NOT_CHECKED, broke_a_bound
from campaign.analysis.regimes import DEFAULT_THRESHOLDS, REGIMES, UNCLASSIFIED, RegimeThresholds
from campaign.analysis.wefd import (
    DEFAULT_PROBE,
    MAXIMA_METHODS,
    maxima_statistics,
    reduce_run,
    regime_of,
    run_transient,
    probe_index as _probe_index,
    table_attrs,
)
from campaign.analysis.window import DEFAULT_TRANSIENT_PERIODS
from campaign.errors import CampaignError, InputError, RunFileError, WindowError
from campaign.io import build_wefd_dataset, read_run, write_wefd
from campaign.io.runfile import BRANCHES, REQUIRED_RUN_ATTRS, run_file_header

__all__ = ["BATCH_FILES", "SCHEDULERS", "collect_run_files", "reduce_campaign", "reduce_campaign_loop"]

log = logging.getLogger(__name__)

SCHEDULERS = ("threads", "synchronous")
"""dask schedulers ``reduce_campaign`` accepts (``workers`` threads). Not "processes": HDF5 handles do not survive a fork."""

BATCH_FILES = 256
"""Run files ``reduce_campaign`` opens and computes per batch (its default ``batch_files``): bounds
the peak memory of the lazy records to one batch (~256 x 70 kB), while leaving the ``workers``
plenty of files to share."""

_TANK_ATTRS = ("tank_length", "tank_height", "fill_depth")
_RUN_TEXTS = ("fidelity_level", "fidelity_reason", "bounds_broken")
"""Text attributes of a run file carried into the table per point (``_run_texts``)."""
_RECORD_VARS = ("source", "amplitude", "period_ratio", "block", "probe_x", "model", "status") + _RUN_TEXTS
_OPEN_FILES = 16
"""Run files xarray keeps open at once while reducing (each holds its decompressed chunks, ~2 MB)."""
_CODES = {label: i for i, label in enumerate(REGIMES)}


def collect_run_files(paths: Iterable[str | Path], model: str | None = None) -> list[Path]:
    """Run files named by ``paths``, of ``model`` only when it is given.

    A file counts as given; a folder stands for every run file below it, at any depth (a
    campaign's ``runs/`` holds ``runs/<model>/*.nc``): particle snapshots (``*.snap.nc``) and other
    netCDF products there (a WEFD table written beside the runs) are left out. Each file's header
    is read here, so a missing file, a file that is not netCDF anywhere, or a netCDF file given by
    name that is not a run file stops with one line naming it before any reduction starts.
    """
    return [f for f, _ in _run_headers(paths, model)]


def _run_headers(paths: Iterable[str | Path], model: str | None) -> list[tuple[Path, tuple[str, str]]]:
    """``collect_run_files``'s files (in order) with their (model, branch), each header read once."""
    found: list[tuple[Path, tuple[str, str]]] = []
    for p in map(Path, paths):
        if p.is_dir():
            for f in sorted(p.rglob("*.nc")):
                if not f.name.endswith(".snap.nc") and (header := run_file_header(f)) is not None:
                    found.append((f, header))
        elif p.is_file():
            header = run_file_header(p)
            if header is None:
                raise RunFileError(f"{p} is netCDF but not a run file: it has no 'model' attribute")
            found.append((p, header))
        else:
            raise InputError("RUN", str(p), "no such file or folder")
    if not found:
        raise InputError("RUN", [str(p) for p in paths], "no run files (*.nc) found")
    if model is not None:
        kept = [(f, h) for f, h in found if h[0] == model]
        if not kept:
            held = ", ".join(sorted({h[0] for _, h in found}))
            raise InputError("--model", model, f"no run file of this model among {len(found)} (they hold: {held})")
        found = kept
    return found


def _check_options(transient_periods: float, method: str, scheduler: str, workers: int) -> None:
    if method not in MAXIMA_METHODS:
        raise InputError("method", method, f"must be one of {', '.join(MAXIMA_METHODS)}")
    if scheduler not in SCHEDULERS:
        raise InputError("scheduler", scheduler, f"must be one of {', '.join(SCHEDULERS)}")
    if not (isinstance(workers, int) and workers >= 1):
        raise InputError("workers", workers, "must be an integer >= 1")
    if not (np.isfinite(transient_periods) and transient_periods >= 0):
        raise InputError("transient_periods", transient_periods, "must be a finite number of forcing periods >= 0")


def _reduce_series(time, eta, attrs, transient_periods, method, index, thresholds, source) -> np.ndarray:
    """One run's (n_probes, 4) block: mean, std and number of maxima, and the regime code (column 3)."""
    try:
        stats = maxima_statistics(time, eta, float(attrs["period"]), transient_periods, method)
    except WindowError as exc:
        raise WindowError(f"{exc.field} (run file {source})", exc.value, exc.allowed) from None
    label = regime_of(time, eta[index], attrs, transient_periods, thresholds)
    code = _CODES.get(label, -1)
    return np.column_stack([stats.eta_max_mean, stats.eta_max_std, stats.n_maxima, np.full(eta.shape[0], code)])


def _run_texts(attrs) -> tuple[str, ...]:
    """The run's ``_RUN_TEXTS``: its automatic fidelity level and reason (empty when its model was
    fixed) and the stability bounds it broke (campaign.analysis.bounds; empty for a theory model,
    "not checked" for an SPH run file written before runs recorded them)."""
    unchecked = NOT_CHECKED if attrs.get("model") == "sph" else ""
    return (str(attrs.get("fidelity_level", "")), str(attrs.get("fidelity_reason", "")),
            str(attrs.get("bounds_broken", unchecked)))


def _point(amplitude, ratio, probes, probe_x, block, model, status, tank, texts) -> xr.Dataset:
    """One grid point: its (n_probes, 4) block (mean, std, n_maxima, regime code) on (amplitude, period_ratio),
    with the run's ``_run_texts``."""
    point = ("amplitude", "period_ratio")
    return xr.Dataset(
        data_vars={
            "eta_max_mean": (point + ("probe",), block[None, None, :, 0]),
            "eta_max_std": (point + ("probe",), block[None, None, :, 1]),
            "n_maxima": (point + ("probe",), block[None, None, :, 2]),
            "regime_code": (point, block[None, None, 0, 3]),
            "model": (point, np.array([[model]], dtype=object)),
            "status": (point, np.array([[status]], dtype=object)),
            **{name: (point, np.array([[text]], dtype=object)) for name, text in zip(_RUN_TEXTS, texts)},
        },
        coords={
            "amplitude": [amplitude],
            "period_ratio": [ratio],
            "probe": [str(p) for p in probes],
            "probe_x": ("probe", np.asarray(probe_x, dtype=float)),
        },
        attrs=dict(zip(_TANK_ATTRS, tank)),
    )


def _record(source, amplitude, ratio, probes, probe_x, block, model, status, texts) -> xr.Dataset:
    """One run as a batch member: its (n_probes, 4) block (lazy or not) and scalars, no grid dimension."""

    def text(value: str):
        return (), np.array(value, dtype=object)

    return xr.Dataset(
        data_vars={
            "source": text(source),
            "amplitude": ((), float(amplitude)),
            "period_ratio": ((), float(ratio)),
            "block": (("probe", "stat"), block),
            "probe_x": ("probe", np.asarray(probe_x, dtype=float)),
            "model": text(model),
            "status": text(status),
            **{name: text(value) for name, value in zip(_RUN_TEXTS, texts)},
        },
        coords={"probe": [str(p) for p in probes]},
    )


def _diagnose(seen: list[tuple[str, float, float, tuple]]) -> None:
    """Raise RunFileError for duplicated grid points or different tanks among (source, A/L, T/T1, tank)."""
    points: dict[tuple[float, float], str] = {}
    for source, amplitude, ratio, _ in seen:
        other = points.setdefault((amplitude, ratio), source)
        if other != source:
            models = sorted({run_file_header(other)[0], run_file_header(source)[0]})
            advice = (f"they are runs of {' and '.join(models)}: reduce one model at a time (--model {models[0]})"
                      if len(models) > 1 else "one file per grid point")
            raise RunFileError(f"run files {other} and {source} both hold A/L = {amplitude:g}, "
                               f"T/T1 = {ratio:g}: {advice}")
    tanks = {tank: source for source, _, _, tank in seen}
    if len(tanks) > 1:
        (t1, s1), (t2, s2) = list(tanks.items())[:2]
        raise RunFileError(f"run files {s1} and {s2} have different tanks (L, H, h) = {t1} and {t2}")


class _Preprocess:
    """Turns one opened run file into its lazy per-run record; records what each file says for checks."""

    def __init__(self, transient_periods, method, probe, thresholds):
        self.options = (transient_periods, method, thresholds)
        self.probe = probe
        self.seen: list[tuple[str, float, float, tuple]] = []

    def __call__(self, ds: xr.Dataset) -> xr.Dataset:
        source = ds.encoding.get("source", "?")
        missing = [a for a in REQUIRED_RUN_ATTRS if a not in ds.attrs]
        if missing or "eta" not in ds:
            raise RunFileError(f"run file {source} lacks {', '.join(missing) or 'the variable eta'}")
        # the scalar coords equal these attributes (campaign.io.build_run_dataset): no read needed
        amplitude, ratio = float(ds.attrs["amplitude"]), float(ds.attrs["period_ratio"])
        probes, probe_x = dask.compute(ds["probe"].data, ds["probe_x"].data, scheduler="synchronous")
        self.seen.append((source, amplitude, ratio, tuple(float(ds.attrs[a]) for a in _TANK_ATTRS)))
        index = _probe_index(probes, self.probe)
        n_probes = ds.sizes["probe"]
        status = str(ds.attrs["status"])
        if status == "ok":
            attrs = {k: ds.attrs[k] for k in ("period", "period_ratio", "amplitude", "first_natural_period",
                                              "start_from_fingerprint") if k in ds.attrs}
            transient_periods, method, thresholds = self.options
            transient_periods = run_transient(ds.attrs, transient_periods)
            block = dask.delayed(_reduce_series, pure=True)(
                ds["time"].chunk({"time": -1}).data,
                ds["eta"].transpose("probe", "time").chunk({"probe": -1, "time": -1}).data,
                attrs, transient_periods, method, index, thresholds, source,
            )
            out = da.from_delayed(block, shape=(n_probes, 4), dtype=float)
        else:
            out = np.column_stack([np.full((n_probes, 2), np.nan), np.zeros(n_probes), np.full(n_probes, -1.0)])
        return _record(source, amplitude, ratio, probes, probe_x, out, str(ds.attrs["model"]), status,
                       _run_texts(ds.attrs))

    def diagnose(self) -> None:
        _diagnose(self.seen)


def _not_a_grid(n_files: int, detail) -> RunFileError:
    return RunFileError(f"the {n_files} run files do not combine into one (amplitude x period_ratio) grid "
                        f"with the same probes: {detail}")


def _reduce_batch(batch: list[Path], prep: _Preprocess, scheduler: str, workers: int, n_files: int) -> dict:
    """One batch opened (file by file), checked and computed: its runs' numbers as numpy arrays along ``run``."""
    try:
        # open + preprocess file by file (synchronous): each opened file is dropped as soon as
        # it is reduced to its lazy record, and netCDF-C never opens two files at once
        with dask.config.set(scheduler="synchronous"):
            lazy = xr.open_mfdataset(
                [str(f) for f in batch], engine="netcdf4", chunks=None, create_default_indexes=False,
                preprocess=prep, parallel=True, combine="nested", concat_dim="run", compat="equals",
                data_vars="all", coords="different", join="exact", combine_attrs="drop",
            )
    except CampaignError:
        raise
    except ValueError as exc:  # from the nested combine: different probes within the batch
        prep.diagnose()
        raise _not_a_grid(n_files, exc) from exc
    try:
        prep.diagnose()
        with dask.config.set(scheduler=scheduler, num_workers=workers):
            done = lazy.compute()
    finally:
        lazy.close()
    return {"probe": done["probe"].values, **{name: done[name].values for name in _RECORD_VARS}}


def _grid(batches: list[dict], tank: tuple, n_files: int) -> xr.Dataset:
    """The computed runs of every batch placed on their (amplitude x period_ratio) grid (ascending, as
    ``xr.combine_by_coords`` orders it); RunFileError unless they fill it with the same probes."""
    first = batches[0]
    for b in batches[1:]:
        if list(b["probe"]) != list(first["probe"]):
            raise _not_a_grid(n_files, f"run files {first['source'][0]} and {b['source'][0]} have probes "
                                       f"{', '.join(map(str, first['probe']))} and {', '.join(map(str, b['probe']))}")
    runs = {name: np.concatenate([b[name] for b in batches]) for name in _RECORD_VARS}
    moved = np.flatnonzero(np.any(runs["probe_x"] != runs["probe_x"][0], axis=1))
    if moved.size:
        raise _not_a_grid(n_files, f"run files {runs['source'][0]} and {runs['source'][moved[0]]} place the probes "
                                   f"at x = {runs['probe_x'][0].tolist()} and {runs['probe_x'][moved[0]].tolist()} m")
    amplitudes, i = np.unique(runs["amplitude"], return_inverse=True)
    ratios, j = np.unique(runs["period_ratio"], return_inverse=True)
    shape = (amplitudes.size, ratios.size)
    runs_at = np.zeros(shape, dtype=int)
    np.add.at(runs_at, (i, j), 1)
    if runs_at.max() > 1:  # _diagnose rejected two files on one point: this is one file named twice
        twice = int(np.flatnonzero(runs_at[i, j] > 1)[0])
        raise _not_a_grid(n_files, f"run file {runs['source'][twice]} is given more than once")
    filled = runs_at == 1
    if not filled.all():
        missing = ", ".join(f"A/L = {amplitudes[a]:g}, T/T1 = {ratios[r]:g}" for a, r in np.argwhere(~filled)[:3])
        raise _not_a_grid(n_files, f"{shape[0]} amplitudes x {shape[1]} period ratios need {filled.size} runs, "
                                   f"{int(filled.sum())} given; no run at {missing}"
                                   f"{' ...' if filled.size - filled.sum() > 3 else ''}")

    def on_grid(values, fill, dtype):
        grid = np.full(shape + values.shape[1:], fill, dtype=dtype)
        grid[i, j] = values
        return grid

    block = runs["block"].astype(float)
    point = ("amplitude", "period_ratio")
    return xr.Dataset(
        data_vars={
            "eta_max_mean": (point + ("probe",), on_grid(block[..., 0], np.nan, float)),
            "eta_max_std": (point + ("probe",), on_grid(block[..., 1], np.nan, float)),
            "n_maxima": (point + ("probe",), on_grid(block[..., 2], np.nan, float)),
            "regime_code": (point, on_grid(block[:, 0, 3], np.nan, float)),
            **{name: (point, on_grid(runs[name], "", object))
               for name in ("model", "status") + _RUN_TEXTS},
        },
        coords={"amplitude": amplitudes, "period_ratio": ratios, "probe": first["probe"],
                "probe_x": ("probe", runs["probe_x"][0])},
        attrs=dict(zip(_TANK_ATTRS, tank)),
    )


def _table(combined: xr.Dataset, attrs: dict) -> xr.Dataset:
    """The WEFD table (``campaign.io.build_wefd_dataset``) plus ``status``, from computed reductions."""
    codes = np.asarray(combined["regime_code"].values, dtype=float)
    labels = np.array([[REGIMES[int(c)] if c >= 0 else UNCLASSIFIED for c in row] for row in codes], dtype=object)
    n_maxima = np.asarray(combined["n_maxima"].values, dtype=float)
    table = build_wefd_dataset(
        combined["amplitude"].values, combined["period_ratio"].values,
        combined["probe"].values, combined["probe_x"].values,
        eta_max_mean=combined["eta_max_mean"].values, eta_max_std=combined["eta_max_std"].values,
        n_maxima=n_maxima.astype(np.int64), regime=labels, model=combined["model"].values,
        attrs={**{a: combined.attrs[a] for a in _TANK_ATTRS}, **attrs},
    )
    table["status"] = (("amplitude", "period_ratio"), np.asarray(combined["status"].values, dtype=object),
                       {"long_name": "run status: ok, or why the run failed (then the point is NaN)"})
    levels = np.asarray(combined["fidelity_level"].values, dtype=object)
    if any(levels.ravel()):
        table["fidelity_level"] = (("amplitude", "period_ratio"), levels,
                                   {"long_name": "fidelity level chosen automatically for the run (campaign.fidelity)"})
        table["fidelity_reason"] = (("amplitude", "period_ratio"),
                                    np.asarray(combined["fidelity_reason"].values, dtype=object),
                                    {"long_name": "why that level: the criteria that failed for the cheaper levels"})
    bounds = np.asarray(combined["bounds_broken"].values, dtype=object)
    if any(bounds.ravel()):
        table["bounds_broken"] = (("amplitude", "period_ratio"), bounds,
                                  {"long_name": "stated stability bounds the SPH run broke (campaign.analysis.bounds): "
                                                "none, their names, or empty for a theory model"})
        flagged = [b for b in bounds.ravel() if broke_a_bound(b)]
        if flagged:
            log.warning("%d of %d runs broke a stated stability bound; their points are kept and flagged "
                        "(see the bounds_broken variable)", len(flagged), bounds.size)
    failed = int((table["status"] != "ok").sum())
    if failed:
        log.warning("%d of %d runs failed; their points are NaN (see the status variable)", failed, table["status"].size)
    return table


def _combine(datasets: list[xr.Dataset]) -> xr.Dataset:
    return xr.combine_by_coords(
        datasets, compat="equals", data_vars="all", coords="different", join="exact",
        combine_attrs="drop_conflicts",
    )


def reduce_campaign(
    paths: Iterable[str | Path],
    out: str | Path | None = None,
    transient_periods: float = DEFAULT_TRANSIENT_PERIODS,
    method: str = "per_period",
    *,
    probe: str = DEFAULT_PROBE,
    thresholds: RegimeThresholds = DEFAULT_THRESHOLDS,
    workers: int = 2,
    scheduler: str = "threads",
    csv: bool = True,
    batch_files: int = BATCH_FILES,
    model: str | None = None,
) -> xr.Dataset:
    """WEFD table of the run files (or folders of them) in ``paths``, written to ``out`` if given.

    ``model`` keeps the runs of that model only (``collect_run_files``).

    ``probe`` labels each point's regime; dask runs with ``workers`` threads of ``scheduler``,
    ``batch_files`` files at a time (peak memory bounded by one batch). Writes netCDF (and CSV
    beside it with ``csv``) atomically; returns the table.
    """
    _check_options(transient_periods, method, scheduler, workers)
    if not (isinstance(batch_files, int) and batch_files >= 1):
        raise InputError("batch_files", batch_files, "must be an integer >= 1")
    headers = _run_headers(paths, model)

    def reduce_group(group: list[Path]) -> xr.Dataset:
        prep = _Preprocess(transient_periods, method, probe, thresholds)
        with xr.set_options(file_cache_maxsize=_OPEN_FILES):
            batches = [_reduce_batch(group[start:start + batch_files], prep, scheduler, workers, len(group))
                       for start in range(0, len(group), batch_files)]
        combined = _grid(batches, prep.seen[0][3], len(group))
        return _table(combined, table_attrs(transient_periods, method, probe, thresholds))

    table = _by_branch(headers, reduce_group)
    if out is not None:
        write_wefd(table, out, csv=csv)
    return table


def reduce_campaign_loop(
    paths: Iterable[str | Path],
    out: str | Path | None = None,
    transient_periods: float = DEFAULT_TRANSIENT_PERIODS,
    method: str = "per_period",
    *,
    probe: str = DEFAULT_PROBE,
    thresholds: RegimeThresholds = DEFAULT_THRESHOLDS,
    csv: bool = True,
    model: str | None = None,
) -> xr.Dataset:
    """``reduce_campaign`` one file after the other with ``read_run`` + ``reduce_run``, no dask."""
    _check_options(transient_periods, method, "synchronous", 1)
    table = _by_branch(_run_headers(paths, model),
                       lambda group: _loop_group(group, transient_periods, method, probe, thresholds))
    if out is not None:
        write_wefd(table, out, csv=csv)
    return table


def _loop_group(files, transient_periods, method, probe, thresholds) -> xr.Dataset:
    reduced, seen = [], []
    for f in files:
        ds = read_run(f)
        tank = tuple(float(ds.attrs[a]) for a in _TANK_ATTRS)
        seen.append((str(f), float(ds["amplitude"]), float(ds["period_ratio"]), tank))
        r = reduce_run(ds, transient_periods, method, probe=probe, thresholds=thresholds)
        code = float(_CODES.get(str(r["regime"].values), -1))
        block = np.column_stack([r["eta_max_mean"].values, r["eta_max_std"].values,
                                 r["n_maxima"].values.astype(float), np.full(r.sizes["probe"], code)])
        reduced.append(_point(float(r["amplitude"]), float(r["period_ratio"]), r["probe"].values,
                              r["probe_x"].values, block, str(r["model"].values), str(r["status"].values), tank,
                              _run_texts(ds.attrs)))
    _diagnose(seen)
    try:
        combined = _combine(reduced)
    except ValueError as exc:
        raise RunFileError(f"the {len(files)} run files do not combine into one grid with the same probes: {exc}") from exc
    return _table(combined, table_attrs(transient_periods, method, probe, thresholds))


NOT_RUN = "not run"
"""Status of a (point, branch) of a branch table that no run file holds (the chain ended before it)."""


def _by_branch(headers: list[tuple[Path, tuple[str, str]]], reduce_group) -> xr.Dataset:
    """``reduce_group(files)`` of the files of ``headers`` (``_run_headers``), or, when some runs were
    continued (run-file ``branch`` up or down), one
    table per branch stacked along a ``branch`` dimension (BRANCHES order) on the union of their
    grids: each branch's runs must fill their own grid; a point a branch lacks is NaN with the status
    NOT_RUN."""
    files = [f for f, _ in headers]
    groups: dict[str, list[Path]] = {}
    for f, (_, branch) in headers:
        groups.setdefault(branch, []).append(f)
    unknown = set(groups) - set(BRANCHES)
    if unknown:
        raise RunFileError(f"run file {groups[sorted(unknown)[0]][0]} has branch {sorted(unknown)[0]!r}: "
                           f"known are {', '.join(BRANCHES)}")
    if set(groups) == {BRANCHES[0]}:
        return reduce_group(files)
    labels = [b for b in BRANCHES if b in groups]
    tables = [reduce_group(groups[b]) for b in labels]
    stacked = xr.concat(tables, dim="branch", join="outer", data_vars="all", coords="different", compat="equals",
                        combine_attrs="drop_conflicts")
    stacked = stacked.assign_coords(branch=("branch", np.array(labels, dtype=object), {
        "long_name": "how the runs started: from rest, or continued in an up or down sweep"}))
    for name in list(stacked.data_vars):
        var = stacked[name]
        if var.dtype == object:
            fill = NOT_RUN if name == "status" else (UNCLASSIFIED if name == "regime" else "")
            values = np.asarray(var.values, dtype=object)
            missing = np.array([not isinstance(v, str) for v in values.ravel()]).reshape(values.shape)
            stacked[name] = var.copy(data=np.where(missing, fill, values))
        elif name == "n_maxima":
            stacked[name] = var.fillna(0).astype(np.int64)
        order = [d for d in ("amplitude", "period_ratio", "branch", "probe") if d in stacked[name].dims]
        stacked[name] = stacked[name].transpose(*order)
        stacked[name].attrs = tables[0][name].attrs if name in tables[0] else var.attrs
    return stacked
