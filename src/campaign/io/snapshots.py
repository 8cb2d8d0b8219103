"""Particle snapshots: a netCDF file beside the run file, and VTK (.vtu / .pvd) for ParaView.

``RUN.nc`` -> ``RUN.snap.nc`` with dims ``snapshot`` and ``particle``: ``time(snapshot)`` (s, the
simulated time the particles were taken at: the probe sample time nearest ``requested_time``),
and per particle ``x``, ``y`` (m, tank frame), ``u``, ``v`` (m/s, relative to the tank), ``p``
(Pa) and ``rho`` (kg/m^3). The attributes repeat the scene, so a figure needs only this file.

The VTK files are XML UnstructuredGrid written by hand (ASCII, one vertex cell per particle), so
no VTK library is needed: ParaView opens a ``.vtu`` directly and a ``.pvd`` as a time series.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence
from xml.sax.saxutils import quoteattr

import numpy as np
import xarray as xr

from campaign import __version__
from campaign.errors import InputError, RunFileError
from campaign.io.atomic import write_atomic
from campaign.io.runfile import load_netcdf, write_netcdf

__all__ = [
    "PARTICLE_FIELDS",
    "snapshot_path",
    "build_snapshot_dataset",
    "write_snapshots",
    "read_snapshots",
    "select_snapshot",
    "vtu_text",
    "write_vtu",
    "write_pvd",
]

PARTICLE_FIELDS: dict[str, dict[str, str]] = {
    "x": {"long_name": "particle distance from the left wall (tank frame)", "units": "m"},
    "y": {"long_name": "particle height above the tank bottom (tank frame)", "units": "m"},
    "u": {"long_name": "particle horizontal velocity relative to the tank", "units": "m s-1"},
    "v": {"long_name": "particle vertical velocity relative to the tank", "units": "m s-1"},
    "p": {"long_name": "particle pressure", "units": "Pa"},
    "rho": {"long_name": "particle density", "units": "kg m-3"},
}
"""The particle arrays a snapshot holds, with their CF attributes."""


def snapshot_path(run_path: str | Path) -> Path:
    """``RUN.nc`` -> ``RUN.snap.nc`` (beside the run file)."""
    run_path = Path(run_path)
    stem = run_path.name[:-3] if run_path.name.endswith(".nc") else run_path.name
    return run_path.with_name(stem + ".snap.nc")


def build_snapshot_dataset(
    times: Sequence[float],
    requested: Sequence[float],
    particles: Sequence[Mapping[str, np.ndarray]],
    attrs: Mapping[str, Any],
) -> xr.Dataset:
    """Stack the snapshots (one dict of PARTICLE_FIELDS arrays each, same particle count) into a dataset."""
    if not particles:
        raise RunFileError("no particle snapshots to write")
    counts = {len(np.asarray(snap["x"])) for snap in particles}
    if len(counts) != 1:
        raise RunFileError(f"snapshots have different particle counts {sorted(counts)}")
    data = {
        name: (("snapshot", "particle"), np.stack([np.asarray(s[name], dtype=float) for s in particles]), dict(meta))
        for name, meta in PARTICLE_FIELDS.items()
    }
    ds = xr.Dataset(
        data_vars=data,
        coords={
            "time": ("snapshot", np.asarray(times, float), {
                "long_name": "simulated time of the snapshot (the probe sample time nearest the requested time)",
                "units": "s", "standard_name": "time",
            }),
            "requested_time": ("snapshot", np.asarray(requested, float), {
                "long_name": "snapshot time asked for", "units": "s",
            }),
        },
    )
    ds.attrs = {"Conventions": "CF-1.11", "title": "SPH particle snapshots", "campaign_version": __version__, **dict(attrs)}
    return ds


def write_snapshots(ds: xr.Dataset, path: str | Path) -> Path:
    """Write the snapshot dataset atomically (netCDF4, compressed)."""
    return write_netcdf(ds, path)


def read_snapshots(path: str | Path) -> xr.Dataset:
    """Open a snapshot file (loaded); RunFileError if missing or not a snapshot file."""
    path = Path(path)
    ds = load_netcdf(path, "snapshot file")
    missing = [name for name in PARTICLE_FIELDS if name not in ds]
    if missing or "time" not in ds.coords:
        raise RunFileError(f"{path} is not a snapshot file (lacks {', '.join(missing) or 'time'})")
    return ds


def select_snapshot(ds: xr.Dataset, time: float, option: str = "--time") -> xr.Dataset:
    """The snapshot nearest ``time`` (s); InputError naming ``option`` if none lies within one probe
    sampling interval (attribute ``output_interval``, else 1% of the period)."""
    times = ds["time"].values
    k = int(np.argmin(np.abs(times - time)))
    tolerance = float(ds.attrs.get("output_interval", 0.01 * float(ds.attrs.get("period", 1.0))))
    if not math.isfinite(time) or abs(times[k] - time) > tolerance:
        listed = ", ".join(f"{t:.6g}" for t in times[:12]) + (" ..." if times.size > 12 else "")
        raise InputError(option, time, f"no snapshot within {tolerance:.3g} s; the file holds t = {listed} s")
    return ds.isel(snapshot=k)


def _ascii(values: np.ndarray) -> str:
    return " ".join(f"{v:.9g}" for v in np.ravel(values))


def vtu_text(snap: xr.Dataset) -> str:
    """One snapshot as VTK XML UnstructuredGrid text: points (x, y, 0), vertex cells, point data."""
    x, y = snap["x"].values, snap["y"].values
    n = x.size
    points = np.column_stack([x, y, np.zeros(n)])
    velocity = np.column_stack([snap["u"].values, snap["v"].values, np.zeros(n)])
    return "\n".join([
        '<?xml version="1.0"?>',
        '<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">',
        "<UnstructuredGrid>",
        f'<Piece NumberOfPoints="{n}" NumberOfCells="{n}">',
        "<FieldData>",
        f'<DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{float(snap["time"]):.12g}</DataArray>',
        "</FieldData>",
        '<PointData Scalars="pressure" Vectors="velocity">',
        f'<DataArray type="Float64" Name="pressure" format="ascii">{_ascii(snap["p"].values)}</DataArray>',
        f'<DataArray type="Float64" Name="density" format="ascii">{_ascii(snap["rho"].values)}</DataArray>',
        f'<DataArray type="Float64" Name="velocity" NumberOfComponents="3" format="ascii">{_ascii(velocity)}</DataArray>',
        "</PointData>",
        "<Points>",
        f'<DataArray type="Float64" NumberOfComponents="3" format="ascii">{_ascii(points)}</DataArray>',
        "</Points>",
        "<Cells>",
        f'<DataArray type="Int64" Name="connectivity" format="ascii">{" ".join(map(str, range(n)))}</DataArray>',
        f'<DataArray type="Int64" Name="offsets" format="ascii">{" ".join(map(str, range(1, n + 1)))}</DataArray>',
        f'<DataArray type="UInt8" Name="types" format="ascii">{" ".join(["1"] * n)}</DataArray>',
        "</Cells>",
        "</Piece>",
        "</UnstructuredGrid>",
        "</VTKFile>",
        "",
    ])


def write_vtu(snap: xr.Dataset, path: str | Path) -> Path:
    """Write one snapshot (``select_snapshot``'s result) as a .vtu file, atomically."""
    text = vtu_text(snap)
    return write_atomic(Path(path), lambda tmp: tmp.write_text(text))


def write_pvd(ds: xr.Dataset, path: str | Path) -> Path:
    """Write every snapshot as ``<stem>_<k>.vtu`` beside ``path`` and the .pvd collection at ``path``."""
    path = Path(path)
    entries = []
    for k in range(ds.sizes["snapshot"]):
        snap = ds.isel(snapshot=k)
        name = f"{path.stem}_{k:04d}.vtu"
        write_vtu(snap, path.with_name(name))
        entries.append(f'<DataSet timestep="{float(snap["time"]):.12g}" part="0" file={quoteattr(name)}/>')
    text = "\n".join([
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "<Collection>",
        *entries,
        "</Collection>",
        "</VTKFile>",
        "",
    ])
    return write_atomic(path, lambda tmp: tmp.write_text(text))
