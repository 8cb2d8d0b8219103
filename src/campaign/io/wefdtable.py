"""WEFD table: averaged maxima of eta over an (A/L, T/T1) grid, per probe.

Schema (docs/data.md 5, "WEFD table"): dims ``amplitude`` (A/L), ``period_ratio`` (T/T1),
``probe`` (plus ``branch`` for the Duffing steady state); data vars ``eta_max_mean``,
``eta_max_std``, ``n_maxima`` over (amplitude, period_ratio, [branch,] probe), ``regime`` and
``model`` (strings) over (amplitude, period_ratio); attributes give the window definition, the
fill depth and the tank length. Theory curves use the same schema, so an overlay is just another
dataset.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import xarray as xr

from campaign import __version__
from campaign.errors import RunFileError
from campaign.io.atomic import write_atomic
from campaign.io.runfile import load_netcdf, write_netcdf

__all__ = ["build_wefd_dataset", "write_wefd", "read_wefd", "wefd_to_csv_text"]

_VAR_ATTRS = {
    "eta_max_mean": {"long_name": "mean of the maxima of eta in the window", "units": "1"},
    "eta_max_std": {"long_name": "standard deviation of the maxima of eta in the window", "units": "1"},
    "n_maxima": {"long_name": "number of maxima in the window", "units": "1"},
    "regime": {"long_name": "dynamical regime label"},
    "model": {"long_name": "model that produced the point (linear, duffing, modal, sph)"},
}


def build_wefd_dataset(
    amplitude: Sequence[float],
    period_ratio: Sequence[float],
    probe: Sequence[str],
    probe_x: Sequence[float],
    eta_max_mean: np.ndarray,
    eta_max_std: np.ndarray,
    n_maxima: np.ndarray,
    regime: np.ndarray,
    model: np.ndarray,
    attrs: Mapping[str, Any],
    branch: Sequence[str] | None = None,
) -> xr.Dataset:
    """Assemble a WEFD table.

    The eta arrays have shape (amplitude, period_ratio, probe), or (amplitude, period_ratio,
    branch, probe) when ``branch`` is given; ``regime`` and ``model`` have shape (amplitude,
    period_ratio). ``attrs`` must state the window and maxima definitions.
    """
    dims = ("amplitude", "period_ratio") + (("branch",) if branch is not None else ()) + ("probe",)
    coords: dict[str, Any] = {
        "amplitude": ("amplitude", np.asarray(amplitude, float), {"long_name": "sway amplitude over tank length, A/L", "units": "1"}),
        "period_ratio": ("period_ratio", np.asarray(period_ratio, float), {"long_name": "sway period over first natural period, T/T1", "units": "1"}),
        "probe": ("probe", np.asarray(probe, dtype=object), {"long_name": "wave probe name (cm from the left wall)"}),
        "probe_x": ("probe", np.asarray(probe_x, float), {"long_name": "probe distance from the left wall", "units": "m"}),
    }
    if branch is not None:
        coords["branch"] = ("branch", np.asarray(branch, dtype=object), {"long_name": "steady-state solution branch"})
    data = {
        "eta_max_mean": (dims, np.asarray(eta_max_mean, float), _VAR_ATTRS["eta_max_mean"]),
        "eta_max_std": (dims, np.asarray(eta_max_std, float), _VAR_ATTRS["eta_max_std"]),
        "n_maxima": (dims, np.asarray(n_maxima, np.int64), _VAR_ATTRS["n_maxima"]),
        "regime": (("amplitude", "period_ratio"), np.asarray(regime, dtype=object), _VAR_ATTRS["regime"]),
        "model": (("amplitude", "period_ratio"), np.asarray(model, dtype=object), _VAR_ATTRS["model"]),
    }
    ds = xr.Dataset(data_vars=data, coords=coords)
    ds.attrs = {"Conventions": "CF-1.11", "campaign_version": __version__, **dict(attrs)}
    for key in ("fill_depth", "tank_length"):
        if key not in ds.attrs:
            raise RunFileError(f"WEFD table attributes lack {key!r}")
    return ds


def wefd_to_csv_text(ds: xr.Dataset) -> str:
    """One row per (amplitude, period_ratio, [branch,] probe), for spreadsheets."""
    table = ds[["eta_max_mean", "eta_max_std", "n_maxima"]].to_dataframe()
    per_point = ("regime", "model", "status", "validity", "fidelity_level", "bounds_broken")
    point_dims = [("amplitude", "period_ratio")]
    if "branch" in ds["eta_max_mean"].dims:
        point_dims.append(("amplitude", "period_ratio", "branch"))
    for dims in point_dims:  # labels per point (and per branch where they have one)
        names = [v for v in per_point if v in ds and ds[v].dims == dims]
        if names:
            table = table.join(ds[names].to_dataframe()[names], on=list(dims))
    keep = [c for c in ("probe_x", "eta_max_mean", "eta_max_std", "n_maxima") + per_point if c in table]
    return table[keep].to_csv(float_format="%.8g")


def write_wefd(ds: xr.Dataset, path: str | Path, csv: bool = True) -> Path:
    """Write the table as netCDF at ``path`` and, with ``csv``, as CSV beside it; both atomically."""
    path = Path(path)
    write_netcdf(ds, path)
    if csv:
        text = wefd_to_csv_text(ds)
        write_atomic(path.with_suffix(".csv"), lambda tmp: tmp.write_text(text))
    return path


def read_wefd(path: str | Path) -> xr.Dataset:
    """Open a WEFD table (loaded into memory); RunFileError if missing or not a WEFD table."""
    path = Path(path)
    ds = load_netcdf(path, "WEFD table")
    for var in ("eta_max_mean", "eta_max_std", "n_maxima"):
        if var not in ds:
            raise RunFileError(f"WEFD table {path} lacks the variable {var!r}")
    return ds
