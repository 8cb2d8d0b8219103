"""Error against cost: the Pareto figure of a speed-accuracy study and the presets it recommends.

Input: the convergence table of ``campaign.fidelity.convergence`` (one row per region and scene:
``eta_max_mean``, ``cost`` in CPU seconds per simulated second, ``error_finest``,
``error_richardson``, ``resolution`` (-1 outside the resolution series) ...).

The error of a row (``row_errors``) is |relative error| of the probe's WEFD mean against one
reference per scene: the Richardson extrapolation of the resolution series where it is finite,
else the finest resolution of the series. Against the finest resolution that row is the
reference itself: it has no measured error, so it is drawn as the reference (a hollow triangle at
the foot of the axis) and never recommended on its own merit.

A *configuration* is what a user picks: one region family, named by the region without its last
``_<suffix>`` (``n20_a01`` and ``n20_a03`` are configuration ``n20``; ``verlet_a01`` is
``verlet``). ``recommend_presets`` applies this rule for each error budget:

- a configuration is judged on the scenes where its error is measured (a finite error: the scenes
  it ran, less those without a reference, and, against the finest resolution, less the reference
  itself); with none it does not qualify. Its error is its worst |relative error| over those
  scenes; the preset records on how many of the study's scenes it rests (``scenes`` of
  ``scenes_total``), and a configuration measured on fewer than ``min_scenes`` (2) does not
  qualify: one scene says nothing about the others (in the 2-core study a Verlet run that
  failed at T/T1 = 0.55 left it one scene, where its error happened to be 0.3 %);
- its cost is the mean CPU seconds per simulated second over the same scenes (those with a known
  cost; with none it does not qualify);
- a configuration with a run that broke a stated stability bound (the table's ``bounds_broken``,
  campaign.analysis.bounds; at any scene, measured or not) does not qualify: a preset must keep
  the bounds the project states for a stable run. Tables without the column, and runs recorded
  as "not checked", exclude nothing;
- the preset is the cheapest configuration whose error is within the budget (ties: the smaller
  error, then the name), or None when none is.

``closest_candidate`` is the qualifying configuration with the smallest worst error (ties: the
cheaper, then the name): where no configuration meets a budget, ``presets_frame`` names it, its
worst error, the scene that sets it and its cost, so that "none" still says how far the study is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import xarray as xr  # noqa: E402

from campaign.analysis.bounds import broke_a_bound  # noqa: E402
from campaign.errors import InputError  # noqa: E402

__all__ = ["PRESET_BUDGETS", "Preset", "configuration_of", "row_errors", "preset_candidates", "recommend_presets",
           "closest_candidate", "presets_frame", "plot_convergence"]

PRESET_BUDGETS: dict[str, float] = {"quick look": 0.10, "engineering": 0.03, "paper quality": 0.01}
"""Error budgets of the presets: the worst scene's |relative error| of the WEFD mean (1 = 100 %)."""

SERIES = "resolution"
"""Label of the resolution series (reference settings) in the figure."""

_COLUMNS = ("region", "amplitude", "period_ratio", "resolution", "cost", "error_finest", "error_richardson",
            "observed_order")


@dataclass(frozen=True)
class Preset:
    """The configuration recommended for one error ``budget`` (fraction): its ``cost`` (mean CPU s
    per simulated s over its measured scenes), worst-scene |relative ``error``| and that scene
    (``worst_scene``: A/L, T/T1), its ``regions``, the ``references`` its errors were measured
    against (``richardson`` and/or ``finest``) and on how many ``scenes`` of the study's
    ``scenes_total`` they were measured."""

    name: str
    budget: float
    configuration: str
    regions: tuple[str, ...]
    cost: float
    error: float
    worst_scene: tuple[float, float]
    references: tuple[str, ...]
    scenes: int
    scenes_total: int


def configuration_of(region: str) -> str:
    """The configuration of ``region``: its name without the last ``_<suffix>`` (``n20_a01`` -> ``n20``)."""
    return region.rsplit("_", 1)[0] if "_" in region else region


def row_errors(table: xr.Dataset) -> pd.DataFrame:
    """One row per table row: region, configuration, scene, resolution, cost, ``error`` (|relative
    error| against the scene's ``reference``: ``richardson``, ``finest`` or ``none``), ``is_reference``
    (the finest resolution when the reference is the finest; its error is NaN), ``order`` and
    ``broke_bounds`` (the run broke a stated stability bound)."""
    missing = [c for c in _COLUMNS if c not in table]
    if missing:
        raise InputError("table", missing, "a convergence table (campaign.fidelity.convergence) holds these variables")
    frame = pd.DataFrame({c: np.asarray(table[c].values) for c in _COLUMNS})
    frame["region"] = frame["region"].astype(str)
    for c in _COLUMNS[1:]:
        frame[c] = frame[c].astype(float)
    frame["configuration"] = [configuration_of(r) for r in frame["region"]]
    flags = np.asarray(table["bounds_broken"].values, dtype=str) if "bounds_broken" in table else np.full(len(frame), "")
    frame["broke_bounds"] = [broke_a_bound(f) for f in flags]
    frame["error"], frame["reference"], frame["is_reference"] = math.nan, "none", False
    for _, rows in frame.groupby(["amplitude", "period_ratio"]):
        if np.isfinite(rows["error_richardson"]).any():
            frame.loc[rows.index, "error"] = rows["error_richardson"].abs()
            frame.loc[rows.index, "reference"] = "richardson"
        elif (rows["resolution"] > 0).any():
            finest = rows["resolution"].max()
            own = (rows["resolution"] == finest).to_numpy()
            frame.loc[rows.index, "error"] = np.where(own, math.nan, rows["error_finest"].abs())
            frame.loc[rows.index, "reference"] = "finest"
            frame.loc[rows.index[own], "is_reference"] = True
    return frame


def preset_candidates(table: xr.Dataset, min_scenes: int = 2) -> list[Preset]:
    """Every configuration that qualifies under the module docstring's rule, whatever its error
    (``name`` empty, ``budget`` NaN): measured on at least ``min_scenes`` scenes, with a known cost,
    none of its runs past a stated stability bound."""
    if isinstance(min_scenes, bool) or not isinstance(min_scenes, int) or min_scenes < 1:
        raise InputError("min_scenes", min_scenes, "an integer >= 1")
    frame = row_errors(table)
    total = len(set(zip(frame["amplitude"], frame["period_ratio"])))
    candidates = []
    for configuration, rows in frame.groupby("configuration"):
        measured = rows[np.isfinite(rows["error"])]
        costs = measured["cost"][np.isfinite(measured["cost"])]
        scenes = set(zip(measured["amplitude"], measured["period_ratio"]))
        if costs.empty or len(scenes) < min_scenes or rows["broke_bounds"].any():
            continue
        worst = measured.loc[measured["error"].idxmax()]
        candidates.append(Preset(
            name="", budget=math.nan, configuration=str(configuration), regions=tuple(sorted(rows["region"].unique())),
            cost=float(costs.mean()), error=float(worst["error"]),
            worst_scene=(float(worst["amplitude"]), float(worst["period_ratio"])),
            references=tuple(sorted(measured["reference"].unique())), scenes=len(scenes), scenes_total=total))
    return candidates


def recommend_presets(table: xr.Dataset, budgets: Mapping[str, float] = PRESET_BUDGETS,
                      min_scenes: int = 2) -> dict[str, Preset | None]:
    """The cheapest configuration within each error budget (the rule of the module docstring)."""
    for name, budget in budgets.items():
        if not (isinstance(budget, (int, float)) and math.isfinite(budget) and budget > 0):
            raise InputError(f"budgets[{name!r}]", budget, "must be a finite fraction > 0 (0.03 = 3 %)")
    candidates = preset_candidates(table, min_scenes)
    chosen: dict[str, Preset | None] = {}
    for name, budget in budgets.items():
        fits = sorted((c for c in candidates if c.error <= budget), key=lambda c: (c.cost, c.error, c.configuration))
        chosen[name] = replace(fits[0], name=name, budget=float(budget)) if fits else None
    return chosen


def closest_candidate(table: xr.Dataset, min_scenes: int = 2) -> Preset | None:
    """The qualifying configuration with the smallest worst error (ties: the cheaper, then the
    name), named "closest"; None when no configuration qualifies."""
    candidates = sorted(preset_candidates(table, min_scenes), key=lambda c: (c.error, c.cost, c.configuration))
    return replace(candidates[0], name="closest") if candidates else None


def _scene_text(scene: tuple[float, float]) -> str:
    """A scene as the docs write it: ``A/L 0.01, T/T1 1.044``."""
    return f"A/L {scene[0]:g}, T/T1 {scene[1]:g}"


def presets_frame(presets: Mapping[str, Preset | None], closest: Preset | None = None) -> pd.DataFrame:
    """The presets as a table (one row each; empty fields where no configuration meets the budget,
    whose ``closest`` column then names ``closest``: the configuration nearest to any budget, its
    worst error, the scene that sets it and its cost)."""
    rows = []
    for name, p in presets.items():
        near = ""
        if p is None and closest is not None:
            near = (f"{closest.configuration}: worst error {100 * closest.error:.1f} % at "
                    f"{_scene_text(closest.worst_scene)}, {closest.cost:.3g} CPU s per simulated s")
        rows.append({"preset": name, "budget": p.budget if p else math.nan,
                     "configuration": p.configuration if p else "none meets the budget",
                     "regions": " ".join(p.regions) if p else "", "cost_cpu_s_per_s": p.cost if p else math.nan,
                     "worst_error": p.error if p else math.nan,
                     "worst_scene": _scene_text(p.worst_scene) if p else "",
                     "reference": " ".join(p.references) if p else "",
                     "scenes": f"{p.scenes} of {p.scenes_total}" if p else "", "closest": near})
    return pd.DataFrame(rows)


def _colours(configurations) -> dict[str, str]:
    """One colour per knob configuration (black for the resolution series), the same in every panel;
    tab10 while it has enough colours, tab20 beyond (no two knobs share a colour up to 20)."""
    cycle = plt.get_cmap("tab10" if len(configurations) <= 10 else "tab20").colors
    return {c: matplotlib.colors.to_hex(cycle[i % len(cycle)]) for i, c in enumerate(sorted(configurations))}


def _panel(ax, rows: pd.DataFrame, colours: Mapping[str, str], resolutions: Mapping[str, int | None]) -> int:
    """Draw one scene; return the number of rows not drawn (no finite positive cost or error)."""
    errors = rows["error"].to_numpy()
    positive = errors[np.isfinite(errors) & (errors > 0)]
    floor = float(positive.min()) / 3 if positive.size else 1e-3
    y = {i: (floor if row.is_reference else row.error) for i, row in rows.iterrows()}
    drawable = {i for i, row in rows.iterrows()
                if math.isfinite(row.cost) and row.cost > 0 and math.isfinite(y[i]) and y[i] > 0}
    series = rows[rows["resolution"] > 0].sort_values("resolution")
    at = {int(row.resolution): i for i, row in series.iterrows() if i in drawable}
    line = [i for i in series.index if i in drawable and not rows.loc[i, "is_reference"]]
    if line:
        ax.plot(rows.loc[line, "cost"], [y[i] for i in line], "o-", color="black", lw=1.4, ms=5, zorder=3,
                label=f"{SERIES} series (reference settings), by N")
    for i in (i for i in series.index if i in drawable):
        reference = bool(rows.loc[i, "is_reference"])
        if reference:  # at the foot of the axis, not joined: its error is not measured
            ax.plot(rows.loc[i, "cost"], y[i], "v", mfc="white", mec="black", ms=8, zorder=4,
                    label="finest N: the reference itself (no error)")
        ax.annotate(f"N={int(rows.loc[i, 'resolution'])}" + (" (reference)" if reference else ""),
                    (rows.loc[i, "cost"], y[i]), textcoords="offset points", xytext=(-4, 4) if reference else (4, 4),
                    ha="right" if reference else "left", fontsize=7)
    for i, row in rows[rows["resolution"] <= 0].iterrows():
        if i not in drawable:
            continue
        colour = colours[row.configuration]
        ax.plot(row.cost, y[i], "s", color=colour, ms=6, zorder=3, label=row.configuration)
        base = at.get(resolutions.get(row.region) or -1)
        if base is not None:
            ax.plot([rows.loc[base, "cost"], row.cost], [y[base], y[i]], "-", color=colour, lw=0.7, zorder=2)
    broke = [i for i in sorted(drawable) if rows.loc[i, "broke_bounds"]]
    if broke:
        ax.plot(rows.loc[broke, "cost"], [y[i] for i in broke], "x", color="red", ms=10, mew=1.4, zorder=5,
                label="run broke a stated stability bound (never a preset)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    costs = rows.loc[sorted(drawable), "cost"].to_numpy()
    if costs.size:  # whole decades: labelled major ticks at both ends, no crowded minor labels
        ax.set_xlim(10 ** math.floor(math.log10(costs.min())), 10 ** math.ceil(math.log10(costs.max()) + 1e-9))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.grid(alpha=0.3, which="both")
    return len(rows) - len(drawable)


def plot_convergence(table: xr.Dataset, resolutions: Mapping[str, int | None] | None = None, title: str | None = None):
    """The Pareto figure (module docstring): one panel per scene (A/L, T/T1); return the Figure.

    ``resolutions`` maps a knob region to the resolution N it ran at (None for a theory model):
    its point is joined to the resolution series' point at that N, so the thin line shows what the
    knob saves and costs. Rows without a finite positive cost or error are counted under the panel.
    """
    frame = row_errors(table)
    resolutions = dict(resolutions or {})
    probe = str(table.attrs.get("probe", "eta5"))
    scenes = sorted(set(zip(frame["amplitude"], frame["period_ratio"])))
    ncols = min(2, len(scenes))
    nrows = math.ceil(len(scenes) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(max(7.5, 5.2 * ncols), 4.2 * nrows + 0.8), layout="constrained",
                             squeeze=False)
    colours = _colours(set(frame.loc[frame["resolution"] <= 0, "configuration"]))
    for ax, (amplitude, ratio) in zip(axes.flat, scenes):
        rows = frame[(frame["amplitude"] == amplitude) & (frame["period_ratio"] == ratio)]
        left_out = _panel(ax, rows, colours, resolutions)
        reference = rows["reference"].iloc[0]
        if reference == "richardson":
            against = f"against Richardson extrapolation (p = {rows['observed_order'].iloc[0]:.2f})"
        elif reference == "finest":
            against = f"against the finest resolution N = {int(rows['resolution'].max())}"
        else:
            against = "no resolution series: no error"
        ax.set_title(f"A/L = {amplitude:g}, T/T1 = {ratio:g}\n{against}", fontsize=9)
        ax.set_xlabel("cost: CPU s per simulated s")
        ax.set_ylabel(f"|relative error| of the {probe} WEFD mean")
        if left_out:
            ax.text(0.99, 0.01, f"{left_out} row(s) not drawn (no cost or error)", transform=ax.transAxes,
                    ha="right", va="bottom", fontsize=7, color="0.3")
    for ax in list(axes.flat)[len(scenes):]:
        ax.set_visible(False)
    handles: dict[str, object] = {}
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    if handles:
        fig.legend(handles.values(), handles.keys(), loc="outside lower center", ncol=3, fontsize=8)
    fig.suptitle(title or "Error against cost per knob\n(thin line: to the reference settings at the same N)",
                 fontsize=10)
    return fig
