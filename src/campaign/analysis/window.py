"""The post-transient analysis window of a probe series, cut into whole forcing periods.

docs/theory.md section 7: the window starts ``transient_periods`` forcing periods after the start of
motion (t = 0 of the run file's ``time``) and runs to the end of the series. It is cut into whole
periods [t0 + jT, t0 + (j + 1)T), j = 0 ... n - 1; a trailing partial period is dropped, so every
maximum and every spectrum is taken over an integer number of forcing periods. A sample belongs to
the period its time falls in; a sample within 1e-6 of a time step below a period boundary counts as
lying on it (sampled times such as k * dt accumulate rounding errors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from campaign.errors import InputError, WindowError

__all__ = ["DEFAULT_TRANSIENT_PERIODS", "Window", "select_window", "check_uniform"]

DEFAULT_TRANSIENT_PERIODS = 80.0
"""Forcing periods skipped before the window starts (the reference study's transient)."""

_BOUNDARY_TOLERANCE = 1e-6
"""Fraction of a time step by which a sample may fall short of a period boundary and still count on it."""


@dataclass(frozen=True)
class Window:
    """Whole forcing periods of a series after its transient.

    ``edges`` (n_periods + 1 sample indices) bound the periods: period j holds the samples
    ``edges[j]:edges[j + 1]``. ``t_start`` = transient_periods * period (s), ``duration`` is the
    time of the last sample of the series (s).
    """

    period: float
    transient_periods: float
    t_start: float
    duration: float
    edges: np.ndarray

    @property
    def n_periods(self) -> int:
        return int(self.edges.size - 1)

    @property
    def start(self) -> int:
        """Index of the first sample of the window."""
        return int(self.edges[0])

    @property
    def stop(self) -> int:
        """One past the index of the last sample of the window."""
        return int(self.edges[-1])


def _check_time(time: np.ndarray) -> np.ndarray:
    time = np.asarray(time, dtype=float)
    if time.ndim != 1 or time.size < 3:
        raise InputError("time", f"shape {time.shape}", "must be a 1D array of at least 3 sample times (s)")
    if not np.all(np.isfinite(time)):
        raise InputError("time", "non-finite values", "sample times must be finite (s)")
    if not np.all(np.diff(time) > 0):
        raise InputError("time", "not increasing", "sample times must increase strictly")
    return time


def select_window(
    time: np.ndarray,
    period: float,
    transient_periods: float = DEFAULT_TRANSIENT_PERIODS,
    min_periods: int = 1,
    field: str = "transient_periods",
) -> Window:
    """The window of ``time`` (s, from the start of motion) for forcing ``period`` (s).

    Raises WindowError (naming ``field``, the start of the window and the length of the run) when
    fewer than ``min_periods`` whole periods follow the transient.
    """
    time = _check_time(time)
    if not (isinstance(period, (int, float, np.floating)) and math.isfinite(period) and period > 0):
        raise InputError("period", period, "must be a finite forcing period > 0 s")
    if not (math.isfinite(transient_periods) and transient_periods >= 0):
        raise InputError(field, transient_periods, "must be a finite number of forcing periods >= 0")
    dt = float(np.median(np.diff(time)))
    t_start = float(transient_periods) * float(period)
    tol = _BOUNDARY_TOLERANCE * dt
    # the last sample at t_last closes the period that ends at t_last + dt
    n = int(math.floor((time[-1] + dt - t_start + tol) / period)) if time[-1] + dt > t_start else 0
    if n < min_periods:
        raise WindowError(
            field,
            float(transient_periods),
            f"the window starts at {transient_periods:g} periods ({t_start:.6g} s) and needs "
            f"{min_periods} whole forcing period(s) of {period:.6g} s, but the series ends at "
            f"{time[-1]:.6g} s ({time[-1] / period:.4g} periods)",
        )
    bounds = t_start + np.arange(n + 1) * float(period) - tol
    edges = np.searchsorted(time, bounds, side="left")
    if np.any(np.diff(edges) < 2):
        raise InputError("time", f"step {dt:.6g} s", f"needs at least 2 samples per forcing period of {period:.6g} s")
    return Window(float(period), float(transient_periods), t_start, float(time[-1]), edges)


def check_uniform(time: np.ndarray, field: str = "time") -> float:
    """Return the sampling step (s) of ``time``; InputError if steps differ by more than 1% of it.

    Spectra and centred differences need uniform sampling.
    """
    steps = np.diff(np.asarray(time, dtype=float))
    dt = float(np.median(steps))
    worst = float(np.max(np.abs(steps - dt)))
    if worst > 0.01 * dt:
        raise InputError(field, f"steps from {steps.min():.6g} to {steps.max():.6g} s", "must be uniformly sampled (within 1% of the step)")
    return dt
