"""Particle snapshot figure: the fluid particles coloured by pressure, inside the tank outline.

Drawn in the tank frame (x from the left wall, y from the bottom), like the reference paper's
figures 6 and 9; the still-water level is dashed. The marker area matches the particle spacing
dr = fill depth / resolution, so the fluid looks continuous at any resolution.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from campaign.io.atomic import write_atomic  # noqa: E402

__all__ = ["draw_snapshot", "save_figure"]

WIDTH_INCHES = 7.0


def draw_snapshot(snap: xr.Dataset) -> Figure:
    """Figure of one snapshot (``campaign.io.snapshots.select_snapshot``'s result)."""
    a = snap.attrs
    length, height, depth = float(a["tank_length"]), float(a["tank_height"]), float(a["fill_depth"])
    fig, ax = plt.subplots(figsize=(WIDTH_INCHES, WIDTH_INCHES * height / length * 0.8 + 0.6), layout="constrained")
    dr = depth / float(a.get("resolution", 40))
    axes_width_points = 0.8 * WIDTH_INCHES * 72.0
    size = (1.1 * dr / length * axes_width_points) ** 2
    pc = ax.scatter(snap["x"].values, snap["y"].values, c=snap["p"].values, s=size, marker="s", linewidths=0,
                    cmap="viridis", rasterized=True)
    fig.colorbar(pc, ax=ax, label="pressure p (Pa)", shrink=0.8)
    ax.add_patch(Rectangle((0.0, 0.0), length, height, fill=False, edgecolor="black", linewidth=1.5))
    ax.axhline(depth, color="grey", linestyle="--", linewidth=0.8, label=f"still level h = {depth:g} m")
    ax.set_xlim(-0.02 * length, 1.02 * length)
    ax.set_ylim(-0.02 * height, 1.1 * height)  # room for the legend above the roof
    ax.set_aspect("equal")
    ax.set_xlabel("x from the left wall (m)")
    ax.set_ylabel("y from the bottom (m)")
    t = float(snap["time"])
    period = float(a.get("period", float("nan")))
    ax.set_title(f"t = {t:.4g} s (t/T = {t / period:.3f}), A/L = {float(a['amplitude']):g}, "
                 f"T/T1 = {float(a['period_ratio']):.4g}, N = {a.get('resolution', '?')}", fontsize=10)
    ax.legend(loc="upper right", fontsize=8, frameon=False)
    return fig


def save_figure(fig: Figure, path: str | Path, dpi: int = 150) -> Path:
    """Save ``fig`` atomically in the format of ``path``'s suffix (png, pdf, svg) and close it."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower()
    try:
        return write_atomic(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=dpi))
    finally:
        plt.close(fig)
