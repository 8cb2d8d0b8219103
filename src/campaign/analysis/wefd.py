"""WEFD reduction of one run: mean and standard deviation of the maxima of eta in the window.

docs/theory.md section 7. The window (``campaign.analysis.window``) starts ``transient_periods``
forcing periods after the start of motion and holds whole periods up to the end of the series.
Maxima follow ``campaign.analysis.maxima`` (spike rule, "per_period" by default, or "local"); the
standard deviation is the population one (ddof = 0), so a period-T steady state gives exactly 0.
``reduce_run`` turns a run file's dataset into the per-probe statistics plus the regime label of
one probe (``campaign.analysis.regimes``); a run whose ``status`` attribute is not "ok" gives NaN
statistics, ``n_maxima`` = 0 and the regime ``unclassified`` instead of an error.
"""

from __future__ import annotations

import json

import logging
from dataclasses import dataclass

import numpy as np
import xarray as xr

from campaign.analysis.maxima import SPIKE_RULE, local_maxima, per_period_maxima, remove_spikes
from campaign.analysis.regimes import DEFAULT_THRESHOLDS, UNCLASSIFIED, RegimeThresholds, classify
from campaign.analysis.window import DEFAULT_TRANSIENT_PERIODS, Window, select_window
from campaign.errors import InputError, WindowError

__all__ = [
    "MAXIMA_METHODS",
    "DEFAULT_PROMINENCE",
    "DEFAULT_PROBE",
    "MaximaStats",
    "maxima_statistics",
    "run_probe_index",
    "probe_index",
    "first_natural_period",
    "regime_of",
    "reduce_run",
    "table_attrs",
]

log = logging.getLogger(__name__)

MAXIMA_METHODS = ("per_period", "local")
"""Maxima rules: one maximum per forcing period (default), or every prominent local peak."""

DEFAULT_PROMINENCE = 0.05
"""Least prominence of a "local" peak, as a fraction of the robust range of the window."""

DEFAULT_PROBE = "eta5"
"""Probe whose series labels the regime of a run (5 cm from the left wall)."""


@dataclass(frozen=True)
class MaximaStats:
    """Statistics of the maxima of each probe series (arrays over probes).

    ``eta_max_mean`` and ``eta_max_std`` are dimensionless like eta (NaN where a probe has no
    maximum), ``n_maxima`` counts them, ``n_spikes`` counts the samples the spike rule replaced,
    ``maxima`` holds the maxima themselves (one array per probe) and ``window`` the periods used.
    """

    eta_max_mean: np.ndarray
    eta_max_std: np.ndarray
    n_maxima: np.ndarray
    n_spikes: np.ndarray
    maxima: tuple[np.ndarray, ...]
    window: Window
    method: str


def maxima_statistics(
    time: np.ndarray,
    eta: np.ndarray,
    period: float,
    transient_periods: float = DEFAULT_TRANSIENT_PERIODS,
    method: str = "per_period",
    prominence: float = DEFAULT_PROMINENCE,
) -> MaximaStats:
    """Mean, std and number of the maxima of ``eta`` after the transient.

    ``time`` (s, from the start of motion, shape (nt,)); ``eta`` (dimensionless) of shape (nt,)
    or (n_probes, nt) (a 1D series is one probe: arrays of shape (1,)); ``period`` the forcing
    period T (s). Raises WindowError when no whole period follows ``transient_periods``.
    """
    if method not in MAXIMA_METHODS:
        raise InputError("method", method, f"must be one of {', '.join(MAXIMA_METHODS)}")
    if not (0.0 < prominence < 1.0):
        raise InputError("prominence", prominence, "must be a fraction of the signal range in (0, 1)")
    eta2 = np.atleast_2d(np.asarray(eta, dtype=float))
    time = np.asarray(time, dtype=float)
    if eta2.ndim != 2 or eta2.shape[1] != time.size:
        raise InputError("eta", f"shape {np.shape(eta)}", f"must be (nt,) or (n_probes, nt) with nt = {time.size}")
    window = select_window(time, period, transient_periods)
    if not np.all(np.isfinite(eta2[:, window.start:window.stop])):
        raise InputError("eta", "non-finite values", "the window of the series must be finite")
    clean, n_spikes = remove_spikes(eta2[:, window.start:window.stop], SPIKE_RULE)
    local_edges = window.edges - window.start
    if method == "per_period":
        maxima = tuple(per_period_maxima(row, local_edges) for row in clean)
    else:
        maxima = tuple(local_maxima(row, 0, row.size, prominence) for row in clean)
    n = np.array([m.size for m in maxima], dtype=np.int64)
    mean = np.array([m.mean() if m.size else np.nan for m in maxima])
    std = np.array([m.std() if m.size else np.nan for m in maxima])
    return MaximaStats(mean, std, n, np.asarray(n_spikes, dtype=np.int64), maxima, window, method)


def table_attrs(transient_periods: float, method: str, probe: str, thresholds: RegimeThresholds) -> dict:
    """Attributes that define a WEFD table's window, maxima rule and regime labels."""
    return {
        "window_transient_periods": float(transient_periods),
        "window_definition": (
            "from window_transient_periods forcing periods after the start of motion to the end of "
            "the series, whole forcing periods only"
        ),
        "maxima_method": method,
        "maxima_definition": (
            "largest sample of each forcing period, parabola-refined" if method == "per_period"
            else f"local peaks with prominence >= {DEFAULT_PROMINENCE:g} of the signal range, parabola-refined"
        ),
        "maxima_std": "population standard deviation (ddof = 0)",
        "spike_rule": (
            f"a single sample above both neighbours by more than {SPIKE_RULE.sigma_factor:g} robust std of "
            f"the second difference and {SPIKE_RULE.range_fraction:g} of the 1-99 percentile range is "
            "replaced by the mean of its neighbours"
        ),
        "regime_probe": probe,
        "regime_thresholds": thresholds.to_json(),
    }


def run_probe_index(ds: xr.Dataset, probe: str) -> int:
    """Position of ``probe`` in a run file's ``probe`` coordinate; InputError naming the choices."""
    return probe_index(ds["probe"].values, probe)


def probe_index(probes, probe: str) -> int:
    """Position of ``probe`` among the names ``probes``; InputError naming the choices."""
    names = [str(p) for p in probes]
    if probe not in names:
        raise InputError("probe", probe, f"must be one of the run's probes {', '.join(names)}")
    return names.index(probe)


def first_natural_period(attrs) -> float:
    """T1 (s) of a run file: its attribute, or period / period_ratio."""
    if "first_natural_period" in attrs:
        return float(attrs["first_natural_period"])
    return float(attrs["period"]) / float(attrs["period_ratio"])


def run_transient(attrs, transient_periods: float) -> float:
    """The transient (forcing periods) a run is reduced with: ``transient_periods``, except for a run
    continued from another run's state (attribute ``start_from_fingerprint``) that stopped
    adaptively: its own stop window (``adaptive_stop_window_start``; the noise-aware rule records
    it at the maximum duration too), or, when it ran to the end, its last ``window_periods`` of the
    rule. Such a run starts near its steady state and is as long as
    its adaptive stop needed, so a from-rest transient would not fit in it."""
    if "start_from_fingerprint" not in attrs:
        return transient_periods
    if "adaptive_stop_window_start" in attrs:
        return float(attrs["adaptive_stop_window_start"])
    if "adaptive_stop_rule" in attrs:
        window = json.loads(str(attrs["adaptive_stop_rule"]))["window_periods"]
        return max(0.0, float(attrs["duration_periods"]) - window)
    return transient_periods


def reduce_run(
    ds: xr.Dataset,
    transient_periods: float = DEFAULT_TRANSIENT_PERIODS,
    method: str = "per_period",
    *,
    probe: str = DEFAULT_PROBE,
    thresholds: RegimeThresholds = DEFAULT_THRESHOLDS,
) -> xr.Dataset:
    """WEFD statistics of one run file's dataset (``campaign.io.read_run``).

    Returns ``eta_max_mean``, ``eta_max_std``, ``n_maxima`` over ``probe`` and the scalars
    ``regime`` (label of ``probe``'s series; ``unclassified`` when the window is shorter than the
    classifier needs or the run failed), ``model`` and ``status``, with the scalar coords
    ``amplitude`` and ``period_ratio``.
    """
    index = run_probe_index(ds, probe)
    transient_periods = run_transient(ds.attrs, transient_periods)
    status = str(ds.attrs.get("status", "ok"))
    n_probes = ds.sizes["probe"]
    if status != "ok":
        mean = std = np.full(n_probes, np.nan)
        n = np.zeros(n_probes, dtype=np.int64)
        regime = UNCLASSIFIED
    else:
        time = ds["time"].values
        eta = ds["eta"].transpose("probe", "time").values
        stats = maxima_statistics(time, eta, float(ds.attrs["period"]), transient_periods, method)
        mean, std, n = stats.eta_max_mean, stats.eta_max_std, stats.n_maxima
        regime = regime_of(time, eta[index], ds.attrs, transient_periods, thresholds)
    return xr.Dataset(
        data_vars={
            "eta_max_mean": ("probe", mean),
            "eta_max_std": ("probe", std),
            "n_maxima": ("probe", n),
            "regime": ((), regime),
            "model": ((), str(ds.attrs["model"])),
            "status": ((), status),
        },
        coords={
            "probe": ds["probe"].values,
            "probe_x": ("probe", ds["probe_x"].values),
            "amplitude": float(ds["amplitude"]),
            "period_ratio": float(ds["period_ratio"]),
        },
    )


def regime_of(time, eta, attrs, transient_periods: float, thresholds: RegimeThresholds) -> str:
    """Regime label of one series, ``unclassified`` (logged) when its window is too short to classify.

    A continued run (``run_transient``) is classified over its last ``thresholds.min_periods``
    periods when its stop window is shorter, and left unclassified quietly when it is shorter
    than that (it stopped as soon as its maxima were steady)."""
    if "start_from_fingerprint" in attrs:
        periods = int(round(float(time[-1]) / float(attrs["period"]))) if len(time) else 0
        if periods < thresholds.min_periods:
            return UNCLASSIFIED
        transient_periods = min(transient_periods, float(periods - thresholds.min_periods))
    try:
        return classify(time, eta, float(attrs["period"]), first_natural_period(attrs),
                        transient_periods, thresholds).label
    except WindowError as exc:
        log.warning("A/L = %s, T/T1 = %s: %s; regime left unclassified",
                    attrs.get("amplitude"), attrs.get("period_ratio"), exc)
        return UNCLASSIFIED
