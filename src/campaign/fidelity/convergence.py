"""Error against cost: the convergence table of a speed-accuracy study (config/convergence.yaml).

Each region of the study is one knob value (``n40_a01``: resolution 40; ``verlet_a01``: the
Verlet integrator at the reference resolution ...), its WEFD table one value per scene. The
table built here has one row per (region, scene):

- ``eta_max_mean`` / ``eta_max_std`` / ``regime`` at the study's probe, from the region's table,
  and ``bounds_broken``: the stated stability bounds the run broke (campaign.analysis.bounds;
  empty for theory runs), so that a point from a run that gained energy is not read unflagged;
- ``cost``: CPU seconds per simulated second and ``peak_memory`` (MB) of the run: the CPU seconds
  of all its sessions (``run_cpu_seconds``: a resumed run's Snakemake benchmark holds its last
  job only), the peak memory from the benchmark (``max_rss``); ``work``: fluid particles x
  right-hand-side evaluations per simulated second (SPH runs, from the run file), the cost that
  does not depend on the machine or its load (NaN for theory runs);
- ``error_finest``: relative difference to the finest resolution of the resolution series
  (regions named ``n<N>_<suffix>``, reference settings), and ``error_richardson``: to the
  Richardson extrapolation of the three finest resolutions, whose observed order p is
  ``observed_order`` per scene:

      p = ln(|f2 - f1| / |f3 - f2|) / ln r,   f_inf = f3 + (f3 - f2) / (r^p - 1)

  for N1 < N2 < N3 with N2/N1 = N3/N2 = r (NaN when the series is not monotone in N).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np
import xarray as xr

from campaign.errors import InputError

__all__ = ["Richardson", "richardson", "RESOLUTION_REGION", "run_cpu_seconds", "convergence_table"]

RESOLUTION_REGION = re.compile(r"^n(?P<resolution>\d+)_(?P<suffix>\w+)$")
"""Region names of the resolution series: ``n<N>_<suffix>`` (suffix: the scene group)."""


@dataclass(frozen=True)
class Richardson:
    """Observed ``order`` p, ``extrapolated`` value f_inf and grid ``ratio`` r of three resolutions."""

    order: float
    extrapolated: float
    ratio: float


def run_cpu_seconds(attrs: Mapping[str, Any], benchmark_cpu: float, benchmark_wall: float) -> tuple[float, str]:
    """CPU seconds a run cost over all its sessions, and where the figure comes from.

    ``attrs``: the run file's attributes (empty for a run with no file); ``benchmark_cpu`` and
    ``benchmark_wall``: the Snakemake benchmark's ``cpu_time`` and ``s`` (s) of the run's last job.
    A run resumed from a checkpoint (``resumed_from_time`` > 0) ran in several jobs, and the
    benchmark holds the last one only (at N = 40 it read 36 instead of about 160 CPU s per
    simulated second). The run file's ``cpu_time`` counts every session (campaign.runner.sph);
    a resumed run file written before that was recorded is estimated as its all-session
    ``wall_time`` times the last job's CPU share (benchmark CPU over benchmark wall seconds).
    Returns (CPU s, "run file" | "estimated from the wall time" | "benchmark").
    """
    cpu = float(attrs.get("cpu_time", math.nan))
    if math.isfinite(cpu):
        return cpu, "run file"
    resumed = float(attrs.get("resumed_from_time", 0.0)) > 0.0
    wall = float(attrs.get("wall_time", math.nan))
    if resumed and math.isfinite(wall) and benchmark_wall > 0.0:
        return wall * benchmark_cpu / benchmark_wall, "estimated from the wall time"
    return float(benchmark_cpu), "benchmark"


def richardson(resolutions: Sequence[int], values: Sequence[float]) -> Richardson:
    """Observed order and extrapolated value from the three finest of ``resolutions`` (module docstring)."""
    pairs = sorted(zip(resolutions, values))
    if len(pairs) < 3:
        raise InputError("resolutions", list(resolutions), "needs at least three resolutions")
    (n1, f1), (n2, f2), (n3, f3) = pairs[-3:]
    r = n2 / n1
    if not math.isclose(n3 / n2, r, rel_tol=1e-9) or r <= 1:
        raise InputError("resolutions", [n1, n2, n3], "the three finest must have one refinement ratio > 1")
    d1, d2 = f2 - f1, f3 - f2
    if d1 == 0 or d2 == 0 or d1 * d2 < 0 or not (math.isfinite(d1) and math.isfinite(d2)):
        return Richardson(math.nan, math.nan, r)
    p = math.log(abs(d1) / abs(d2)) / math.log(r)
    if p <= 0:
        return Richardson(p, math.nan, r)
    return Richardson(p, f3 + d2 / (r**p - 1), r)


def convergence_table(tables: Mapping[str, xr.Dataset], costs: Mapping[tuple[str, float, float], tuple[float, ...]],
                      probe: str = "eta5") -> xr.Dataset:
    """The convergence table (module docstring) from region WEFD tables and per-run costs.

    ``tables``: region name -> its WEFD table; ``costs``: (region, A/L, T/T1) -> (CPU s per
    simulated s, peak memory MB[, particle evaluations per simulated s]), missing entries give NaN.
    """
    rows = []
    for region, table in tables.items():
        if probe not in table["probe"].values:
            raise InputError("probe", probe, f"not a probe of region {region}'s table")
        for a in table["amplitude"].values:
            for r in table["period_ratio"].values:
                point = table.sel(amplitude=a, period_ratio=r)
                mean = float(point["eta_max_mean"].sel(probe=probe))
                if not math.isfinite(mean):
                    continue
                m = RESOLUTION_REGION.match(region)
                cost, memory, work = (tuple(costs.get((region, float(a), float(r)), ())) + (math.nan,) * 3)[:3]
                rows.append({"region": region, "amplitude": float(a), "period_ratio": float(r),
                             "resolution": int(m["resolution"]) if m else -1, "suffix": m["suffix"] if m else "",
                             "eta_max_mean": mean, "eta_max_std": float(point["eta_max_std"].sel(probe=probe)),
                             "regime": str(point["regime"].values),
                             "bounds_broken": str(point["bounds_broken"].values) if "bounds_broken" in point else "",
                             "cost": cost, "peak_memory": memory, "work": work})
    if not rows:
        raise InputError("tables", list(tables), "hold no finite WEFD point")
    series: dict[tuple[float, float], dict[int, float]] = {}
    for row in rows:
        if row["resolution"] > 0:
            series.setdefault((row["amplitude"], row["period_ratio"]), {})[row["resolution"]] = row["eta_max_mean"]
    studies = {k: (max(v), v[max(v)], richardson(list(v), list(v.values())) if len(v) >= 3 else None)
               for k, v in series.items()}
    for row in rows:
        finest, value, rich = studies.get((row["amplitude"], row["period_ratio"]), (0, math.nan, None))
        row["error_finest"] = row["eta_max_mean"] / value - 1 if finest else math.nan
        ext = rich.extrapolated if rich else math.nan
        row["error_richardson"] = row["eta_max_mean"] / ext - 1 if math.isfinite(ext) else math.nan
        row["observed_order"] = rich.order if rich else math.nan
    names = list(rows[0])
    data = {k: ("row", np.array([row[k] for row in rows], dtype=object if isinstance(rows[0][k], str) else None))
            for k in names}
    ds = xr.Dataset(data, coords={"row": np.arange(len(rows))})
    units = {"eta_max_mean": "1", "eta_max_std": "1", "cost": "s s-1 (CPU seconds per simulated second)",
             "peak_memory": "MB", "work": "s-1 (fluid particle right-hand-side evaluations per simulated second)",
             "error_finest": "1", "error_richardson": "1", "observed_order": "1"}
    for k, u in units.items():
        ds[k].attrs["units"] = u
    ds.attrs.update({"title": "convergence table: WEFD error against cost per knob", "probe": probe,
                     "richardson_definition": "three finest resolutions of the n<N>_<suffix> regions, one ratio r"})
    return ds
