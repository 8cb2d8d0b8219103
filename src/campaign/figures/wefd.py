"""WEFD figure of one amplitude: averaged maxima against T/T1 with theory overlays.

Like the reference paper's figures 2 and 5: the campaign's points (mean of the per-period maxima
of one probe, with bars of one standard deviation), marker and colour by regime label, over

- linear theory (thin solid line; singular at T1 and T3, so it is clipped to the plot),
- the Duffing-like steady branches (dashed where stable, dotted where unstable; a dotted arrow
  at each end of a stable branch where the response jumps to the other stable branch),
- the modal time integration (line, std band, and the spread of its two forms when the table
  carries ``eta_max_band_low/high``),

with vertical lines at T3, 2 T3, 2 T2 and T1 (docs/theory.md section 1). Theory points whose
``validity`` flags say the theory does not apply there (``INVALID_FLAGS``: roof impact, outside
the secular theory) are left out. Failed runs (a status other than ok, or no finite maxima) are
drawn as red crosses on the T/T1 axis.

A campaign table with a ``branch`` dimension (continuation sweeps, campaign.analysis.reduction)
draws its ``from_rest`` points by regime as above, and each sweep as a line through its points
with an arrowhead per point in the sweep's direction (``up``: T/T1 increasing, ``down``:
decreasing) and a vertical arrow where the sweep jumps (``sweep_jumps``: its WEFD changes by at
least JUMP_FACTOR between neighbouring points), so the hysteresis loop shows against the Duffing
branches.

Where ``fidelity: auto`` found two levels valid at a point (the table's ``fidelity_reason`` ends
with ``also valid: <levels>``, ``campaign.fidelity.choice.FidelityChoice.summary``), the figure
shows both: the run of the chosen level as the regime marker, and each other valid level's value
from its theory table (linear, modal; read off its curve at the point's T/T1) as a hollow circle
joined to it by a dotted line. A level without a theory curve here (SPH, never run at that point;
the Duffing branches, which are several values) is not drawn.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from campaign.fidelity.choice import valid_alternatives  # noqa: E402
from campaign.scene import STANDARD_GRAVITY, natural_angular_frequency  # noqa: E402

__all__ = ["INVALID_FLAGS", "REGIME_STYLES", "JUMP_FACTOR", "resonance_lines", "plot_wefd", "jump_segments",
           "sweep_jumps"]

REGIME_STYLES: dict[str, tuple[str, str]] = {
    "periodic-monochromatic": ("o", "tab:blue"),
    "periodic-non-monochromatic": ("s", "tab:green"),
    "doubling-frequency": ("D", "tab:purple"),
    "tripling-period": ("^", "tab:orange"),
    "period-doubling": ("v", "tab:olive"),
    "quasi-periodic": ("P", "tab:cyan"),
    "chaotic": ("*", "tab:red"),
    "transient": ("h", "tab:gray"),
    "unclassified": ("d", "black"),
}
"""Marker and colour of each regime label (analysis.regimes); unknown labels get a black dot."""

_FALLBACK_STYLE = (".", "black")


def resonance_lines(fill_depth: float, tank_length: float, gravity: float = STANDARD_GRAVITY) -> dict[str, float]:
    """T/T1 of the resonances marked on the figure: T3, 2 T3, 2 T2 and T1."""
    sigma = {n: natural_angular_frequency(n, tank_length, fill_depth, gravity) for n in (1, 2, 3)}
    ratio = {n: sigma[1] / sigma[n] for n in sigma}  # T_n / T1
    return {"T3": ratio[3], "2 T3": 2 * ratio[3], "2 T2": 2 * ratio[2], "T1": 1.0}


def _select(ds: xr.Dataset, amplitude: float, probe: str) -> xr.Dataset | None:
    """The table's slice at ``amplitude`` (nearest within 1e-9 relative) and ``probe``."""
    amps = np.asarray(ds["amplitude"].values, float)
    hit = np.flatnonzero(np.abs(amps - amplitude) <= 1e-9 * max(1.0, abs(amplitude)))
    if hit.size == 0 or probe not in list(ds["probe"].values):
        return None
    return ds.isel(amplitude=int(hit[0])).sel(probe=probe)


def jump_segments(ratio: np.ndarray, branches: np.ndarray, stable: np.ndarray | None = None) -> list[tuple[float, float, float]]:
    """Vertical jumps of a multi-branch steady response: (T/T1, eta from, eta to).

    ``branches`` has shape (n_branch, n_ratio) with NaN where a branch does not exist; ``stable``
    (same shape, bool; default: all stable) says where a branch is stable. Where a stable branch
    ends (its next or previous point is missing or unstable) and another stable branch exists at
    that last point, the response jumps to the nearest such branch: one segment per branch end.
    """
    branches = np.asarray(branches, float)
    stable = np.isfinite(branches) if stable is None else (np.asarray(stable, bool) & np.isfinite(branches))
    out: list[tuple[float, float, float]] = []
    n_branch, n = branches.shape
    for b in range(n_branch):
        ok = stable[b]
        for i in np.flatnonzero(ok):
            if not ((i + 1 < n and not ok[i + 1]) or (i > 0 and not ok[i - 1])):
                continue
            others = [branches[o, i] for o in range(n_branch) if o != b and stable[o, i]]
            if others:
                target = min(others, key=lambda v: abs(v - branches[b, i]))
                out.append((float(ratio[i]), float(branches[b, i]), float(target)))
    return out


INVALID_FLAGS = ("roof_impact", "outside_theory")
"""Validity flags (campaign.theory.validity) under which a theory point is not drawn."""


def _valid_theory(point: xr.Dataset, values: np.ndarray) -> np.ndarray:
    """``values`` with NaN where the table's ``validity`` flags the theory as not applicable."""
    if "validity" not in point:
        return values
    flags = np.asarray(point["validity"].values).astype(str)
    if "branch" in point["validity"].dims and point["validity"].dims[0] != "branch":
        flags = np.asarray(point["validity"].transpose("branch", ...).values).astype(str)
    bad = np.zeros(flags.shape, bool)
    for flag in INVALID_FLAGS:
        bad |= np.char.find(flags, flag) >= 0
    return np.where(bad, np.nan, values)


def _failed(point: xr.Dataset) -> np.ndarray:
    """True where a point's run failed: a status variable other than ok, or no finite mean."""
    mean = np.asarray(point["eta_max_mean"].values, float)
    failed = ~np.isfinite(mean)
    if "status" in point:
        failed |= np.asarray(point["status"].values).astype(str) != "ok"
    return failed


def _draw_points(ax, point: xr.Dataset, label: str) -> float:
    """Campaign points by regime; returns the largest mean + std drawn (for the y range)."""
    ratio = np.asarray(point["period_ratio"].values, float)
    mean = np.asarray(point["eta_max_mean"].values, float)
    std = np.asarray(point["eta_max_std"].values, float)
    regimes = np.asarray(point["regime"].values).astype(str) if "regime" in point else np.full(ratio.shape, "")
    failed = _failed(point)
    simulated = "model" in point and (np.asarray(point["model"].values).astype(str) == "sph").any()
    size, edge = (9, "black") if simulated else (5, "none")  # SPH points stand out over the modal ones
    top = 0.0
    for regime in sorted(set(regimes[~failed])):
        sel = (regimes == regime) & ~failed
        marker, colour = REGIME_STYLES.get(regime, _FALLBACK_STYLE)
        ax.errorbar(ratio[sel], mean[sel], yerr=std[sel], fmt=marker, color=colour, ms=size, mec=edge, capsize=2,
                    lw=0.8, label=f"{label}: {regime or 'unlabelled'}", zorder=3 if simulated else 2)
        top = max(top, float(np.nanmax(mean[sel] + np.nan_to_num(std[sel]))))
    if failed.any():
        ax.plot(ratio[failed], np.zeros(int(failed.sum())), "x", color="red", ms=8, mew=2, clip_on=False,
                label=f"{label}: failed run")
    return top


_THEORY_COLOURS = {"linear": "0.35", "modal": "tab:olive"}
"""Colours of the theory curves, also those of the hollow markers of an alternative level."""


def _draw_alternatives(ax, point: xr.Dataset, theory: Mapping[str, xr.Dataset], amplitude: float, probe: str) -> float:
    """Hollow markers: the other valid levels' theory values where auto found two levels valid (module
    docstring); returns the largest value drawn (for the y range)."""
    top = 0.0
    if "fidelity_reason" not in point:
        return top
    ratio = np.asarray(point["period_ratio"].values, float)
    mean = np.asarray(point["eta_max_mean"].values, float)
    failed = _failed(point)
    curves = {}
    for name, table in theory.items():
        if name in _THEORY_COLOURS and (curve := _select(table, amplitude, probe)) is not None and "branch" not in curve.dims:
            curves[name] = (np.asarray(curve["period_ratio"].values, float),
                            _valid_theory(curve, np.asarray(curve["eta_max_mean"].values, float)))
    for i, reason in enumerate(np.asarray(point["fidelity_reason"].values).astype(str)):
        for name in valid_alternatives(reason):
            if failed[i] or name not in curves:
                continue
            value = float(np.interp(ratio[i], *curves[name], left=np.nan, right=np.nan))
            if not math.isfinite(value):
                continue
            ax.plot([ratio[i], ratio[i]], [mean[i], value], ":", color=_THEORY_COLOURS[name], lw=0.8, zorder=2)
            label = f"also valid there: {name} (its theory value)"
            ax.plot(ratio[i], value, "o", mfc="none", mec=_THEORY_COLOURS[name], mew=1.5, ms=9, zorder=4,
                    label=None if label in ax.get_legend_handles_labels()[1] else label)
            top = max(top, value)
    return top


JUMP_FACTOR = 1.5
"""Ratio of neighbouring WEFD values of a sweep counted as a jump between branches."""

_SWEEP_STYLES = {"up": ("tab:red", ">"), "down": ("tab:blue", "<")}


def sweep_jumps(ratio: np.ndarray, values: np.ndarray, direction: str) -> list[tuple[float, float, float, float]]:
    """Jumps of a sweep: (T/T1 before, T/T1 after, eta before, eta after) in the sweep's order
    (``direction`` "up": T/T1 increasing, "down": decreasing), where neighbouring finite values
    differ by a factor JUMP_FACTOR or more."""
    ratio, values = np.asarray(ratio, float), np.asarray(values, float)
    keep = np.isfinite(values) & (values > 0)
    r, v = ratio[keep], values[keep]
    order = np.argsort(r) if direction == "up" else np.argsort(r)[::-1]
    r, v = r[order], v[order]
    return [(float(r[i]), float(r[i + 1]), float(v[i]), float(v[i + 1])) for i in range(r.size - 1)
            if max(v[i], v[i + 1]) >= JUMP_FACTOR * min(v[i], v[i + 1])]


def _draw_sweeps(ax, point: xr.Dataset, label: str) -> float:
    """The ``up`` and ``down`` sweeps of a branch table: lines, direction arrowheads, jump arrows."""
    top = 0.0
    ratio = np.asarray(point["period_ratio"].values, float)
    for direction, (colour, marker) in _SWEEP_STYLES.items():
        if direction not in list(point["branch"].values):
            continue
        sweep = point.sel(branch=direction)
        mean = np.asarray(sweep["eta_max_mean"].values, float)
        mean = np.where(_failed(sweep), np.nan, mean)
        ax.plot(ratio, mean, marker, color=colour, ms=5, label=f"{label}: {direction} sweep", zorder=3)
        jumps = sweep_jumps(ratio, mean, direction)
        done = np.isfinite(mean)
        r, v = ratio[done], mean[done]
        for i in range(r.size - 1):  # the sweep's path, broken where it jumps
            if not any(min(a, b) == r[i] and max(a, b) == r[i + 1] for a, b, _, _ in jumps):
                ax.plot(r[i:i + 2], v[i:i + 2], "-", color=colour, lw=0.9, zorder=3)
        for before, after, start, stop in jumps:
            ax.annotate("", xy=(after, stop), xytext=(after, start),
                        arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.2})
            ax.plot([before, after], [start, start], ":", color=colour, lw=0.9)
        if np.isfinite(mean).any():
            top = max(top, float(np.nanmax(mean)))
    return top


def _draw_duffing(ax, point: xr.Dataset) -> float:
    """Stable branch points dashed, unstable ones dotted, jumps between stable branches."""
    ratio = np.asarray(point["period_ratio"].values, float)
    values = _valid_theory(point, np.asarray(point["eta_max_mean"].transpose("branch", "period_ratio").values, float))
    if "stable" in point:
        stable = np.asarray(point["stable"].transpose("branch", "period_ratio").values, bool)
    else:
        stable = np.isfinite(values)
    for b in range(values.shape[0]):
        ax.plot(ratio, np.where(stable[b], values[b], np.nan), "--", color="tab:brown", lw=1.2,
                label="Duffing branches (stable)" if b == 0 else None)
        if (~stable[b] & np.isfinite(values[b])).any():
            ax.plot(ratio, np.where(~stable[b], values[b], np.nan), ":", color="tab:brown", lw=0.8)
    for r, start, stop in jump_segments(ratio, values, stable):
        ax.annotate("", xy=(r, stop), xytext=(r, start),
                    arrowprops={"arrowstyle": "->", "color": "tab:brown", "lw": 0.8, "ls": ":"})
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else 0.0


def plot_wefd(
    amplitude: float,
    tables: Mapping[str, xr.Dataset],
    theory: Mapping[str, xr.Dataset],
    probe: str = "eta5",
    fill_depth: float = 0.35,
    tank_length: float = 1.0,
    gravity: float = STANDARD_GRAVITY,
    title: str | None = None,
    lines: Sequence[str] = ("T3", "2 T3", "2 T2", "T1"),
    note: str | None = None,
):
    """Draw the WEFD of ``probe`` at A/L = ``amplitude``; return the matplotlib Figure.

    ``tables`` maps a label (region name) to a campaign WEFD table, ``theory`` maps ``linear``,
    ``duffing`` and ``modal`` to theory tables (same schema; Duffing with a ``branch`` dim).
    Tables without this amplitude or probe are skipped; ``note`` (what the runs cost, say) is
    printed under the axes.
    """
    fig, ax = plt.subplots(figsize=(8.0, 4.8), layout="constrained")
    top = 0.0
    modal = theory.get("modal")
    if modal is not None and (point := _select(modal, amplitude, probe)) is not None:
        ratio = np.asarray(point["period_ratio"].values, float)
        mean = _valid_theory(point, np.asarray(point["eta_max_mean"].values, float))
        std = np.nan_to_num(np.asarray(point["eta_max_std"].values, float))
        ax.plot(ratio, mean, "-", color="tab:olive", lw=1.2, label="modal (time integration)")
        ax.fill_between(ratio, mean - std, mean + std, color="tab:olive", alpha=0.25, lw=0)
        if "eta_max_band_low" in point and "eta_max_band_high" in point:
            ax.fill_between(ratio, _valid_theory(point, point["eta_max_band_low"].values),
                            _valid_theory(point, point["eta_max_band_high"].values),
                            color="tab:olive", alpha=0.12, lw=0, label="modal: spread of the two forms")
        if np.isfinite(mean).any():
            top = max(top, float(np.nanmax(mean)))
    duffing = theory.get("duffing")
    if duffing is not None and (point := _select(duffing, amplitude, probe)) is not None and "branch" in point.dims:
        top = max(top, _draw_duffing(ax, point))
    for label, table in tables.items():
        if (point := _select(table, amplitude, probe)) is None:
            continue
        if "branch" in point.dims:  # continuation sweeps beside the points from rest
            top = max(top, _draw_sweeps(ax, point, label))
            point = point.sel(branch="from_rest") if "from_rest" in list(point["branch"].values) else None
            if point is None:
                continue
            if "status" in point:  # points no run from rest holds are not failures
                ran = np.asarray(point["status"].values).astype(str) != "not run"
                point = point.isel(period_ratio=np.flatnonzero(ran))
        top = max(top, _draw_points(ax, point, label))
        top = max(top, _draw_alternatives(ax, point, theory, amplitude, probe))
    top = top if top > 0 and math.isfinite(top) else 0.1
    linear = theory.get("linear")
    if linear is not None and (point := _select(linear, amplitude, probe)) is not None:
        ratio = np.asarray(point["period_ratio"].values, float)
        mean = np.asarray(point["eta_max_mean"].values, float)
        ax.plot(ratio, np.where(mean <= 1.5 * top, mean, np.nan), "-", color="0.35", lw=1.0, label="linear theory")
    ax.set_ylim(0.0, 1.15 * top)
    positions = resonance_lines(fill_depth, tank_length, gravity)
    for name in lines:
        ax.axvline(positions[name], color="0.6", lw=0.8, ls="-.")
        ax.text(positions[name], 0.01, f"{name} ", transform=ax.get_xaxis_transform(), rotation=90,
                va="bottom", ha="right", fontsize=8, color="0.3")
    ax.set_xlabel("T / T1")
    ax.set_ylabel(f"{probe}: mean of the per-period maxima (eta = (h_probe - h) / L)")
    ax.set_title(title or f"WEFD at A/L = {amplitude:g}, probe {probe}")
    if note:
        fig.supxlabel(note, fontsize=7, color="0.3")
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[1]:
        ax.legend(fontsize=7, loc="upper left", ncol=2, framealpha=0.8)
    return fig
