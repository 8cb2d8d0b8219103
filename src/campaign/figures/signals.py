"""Figures of one run: probe time series with their spectra, and phase maps.

- ``plot_signals``: the whole series of one probe (transient shaded), a zoom on the last periods,
  and the Hann amplitude spectrum of the window against f* = f T, with the forced lines
  f* = 1, 2, 3 and the free mode f1* = T/T1 marked (its amplitude and whether it decayed below
  ``campaign.analysis.spectra.FREE_MODE_LIMIT`` of the f* = 1 amplitude are written on it).
- ``plot_phase``: the phase map (eta, d eta/dt) of the window and its stroboscopic (Poincare)
  section eta(t_s + kT).

Every number comes from ``campaign.analysis.spectra``; this module only draws.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from campaign.analysis.spectra import (  # noqa: E402
    FREE_MODE_LIMIT,
    amplitude_spectrum,
    free_mode_check,
    phase_map,
    spectral_segment,
    stroboscopic_section,
)

__all__ = ["run_title", "plot_signals", "plot_phase"]


def run_title(ds: xr.Dataset) -> str:
    """One line saying what was run: model, A/L, T/T1, resolution (SPH), duration, wall time, status."""
    a = ds.attrs
    parts = [f"{a.get('model', '?')}", f"A/L = {float(a['amplitude']):g}", f"T/T1 = {float(a['period_ratio']):.4g}"]
    if "setting_resolution" in a:
        parts.append(f"N = {a['setting_resolution']}")
    parts.append(f"{float(ds['time'].values[-1]) / float(a['period']):.0f} periods")
    if "wall_time" in a:
        parts.append(f"{float(a['wall_time']):.1f} s wall")
    if a.get("status", "ok") != "ok":
        parts.append(f"status: {a['status']}")
    return ", ".join(parts)


def _series(ds: xr.Dataset, probe: str) -> tuple[np.ndarray, np.ndarray, float, float]:
    time = np.asarray(ds["time"].values, float)
    eta = np.asarray(ds["eta"].sel(probe=probe).values, float)
    return time, eta, float(ds.attrs["period"]), float(ds.attrs["period_ratio"])


def plot_signals(ds: xr.Dataset, probe: str = "eta5", transient_periods: float = 80.0, zoom_periods: int = 10):
    """Time series and spectrum of ``probe`` in run dataset ``ds``; returns the Figure."""
    time, eta, period, ratio = _series(ds, probe)
    fig, axes = plt.subplots(3, 1, figsize=(8.0, 8.0), layout="constrained")
    ax = axes[0]
    ax.plot(time / period, eta, lw=0.5, color="tab:blue")
    ax.axvspan(0.0, transient_periods, color="0.9", label="transient (left out of the window)")
    ax.set_xlabel("t / T")
    ax.set_ylabel(probe)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title(run_title(ds), fontsize=9)
    last = time >= time[-1] - zoom_periods * period
    axes[1].plot(time[last] / period, eta[last], lw=0.9, color="tab:blue")
    axes[1].set_xlabel("t / T (last periods)")
    axes[1].set_ylabel(probe)
    ax = axes[2]
    segment = spectral_segment(time, eta, period, transient_periods)
    spectrum = amplitude_spectrum(segment)
    keep = spectrum.fstar <= 4.0
    ax.plot(spectrum.fstar[keep], spectrum.amplitude[keep], lw=0.9, color="black")
    for line in (1.0, 2.0, 3.0):
        ax.axvline(line, color="0.75", lw=0.8, ls=":")
    free = free_mode_check(segment, spectrum, ratio)
    verdict = ("decayed" if free.steady else "not decayed") if free.separable else "on a forced line"
    ax.axvline(ratio, color="tab:red", lw=1.0, ls="--",
               label=f"free mode f1* = T/T1 = {ratio:.3g}: {free.ratio:.2%} of A(1), {verdict} "
                     f"(limit {FREE_MODE_LIMIT:.0%})")
    ax.set_yscale("log")
    floor = max(float(spectrum.amplitude[keep].max()) * 1e-6, 1e-12)
    ax.set_ylim(floor, None)
    ax.set_xlabel(f"f* = f T (resolution {spectrum.resolution:.3g}, {spectrum.n_periods} periods, Hann)")
    ax.set_ylabel(f"amplitude of {probe}")
    ax.legend(fontsize=7, loc="upper right")
    return fig


def plot_phase(ds: xr.Dataset, probe: str = "eta5", transient_periods: float = 80.0):
    """Phase map and stroboscopic section of ``probe`` over the window; returns the Figure."""
    time, eta, period, _ = _series(ds, probe)
    segment = spectral_segment(time, eta, period, transient_periods)
    x, dx = phase_map(segment)
    _, sx, sdx = stroboscopic_section(segment)
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 4.2), layout="constrained")
    axes[0].plot(x, dx, lw=0.4, color="tab:blue")
    axes[0].plot(sx, sdx, "o", ms=3, color="tab:red", label="eta(t_s + kT)")
    axes[0].set_xlabel(probe)
    axes[0].set_ylabel(f"d {probe} / dt (1/s)")
    axes[0].legend(fontsize=7)
    axes[0].set_title("phase map over the window", fontsize=9)
    axes[1].plot(np.arange(sx.size), sx, "o", ms=3, color="tab:red")
    axes[1].set_xlabel("k (forcing periods into the window)")
    axes[1].set_ylabel(f"{probe}(t_s + kT)")
    axes[1].set_title("stroboscopic section", fontsize=9)
    fig.suptitle(run_title(ds), fontsize=10)
    return fig
