"""Adaptive stopping: has a partial probe series already given its WEFD answer?

A run may stop once (all three hold, checked at whole forcing periods):

1. it has run at least ``min_periods`` (and never runs past ``max_periods``: then it stops
   whatever the state, with that reason);
2. the WEFD value it would report now, the mean of the per-period maxima over the trailing
   ``window_periods`` periods (campaign.analysis.maxima.per_period_maxima, the same maxima as
   ``campaign wefd``), has changed by less than ``tolerance`` (relative, at every probe whose
   mean is at least ``probe_floor`` of the largest one) over the last ``window_periods`` checks:
   the running mean of the maxima has converged;
3. the free-mode component has decayed, at the reference probe over the trailing
   ``spectral_periods`` (a multiple of 6): ``campaign.analysis.spectra.free_mode_check`` says
   steady (amplitude near f* = T/T1 below ``free_mode_limit`` of the forced line). Where that
   check cannot separate the free mode from a forced line (f* = T/T1 within 5 bins of some m/q,
   q <= 3: these lines are at most 1/6 apart, so below 60 spectral periods that is every T/T1), the
   non-periodic part is measured in the time domain instead: the series minus its mean period
   waveform over the same periods, sqrt(2) times its rms over the half range of that waveform,
   must be below ``free_mode_limit`` (free modes, beating and sub-harmonics all count, so a
   period-2 or chaotic run only stops at ``max_periods``).

A rule with ``noise_z > 0`` (the SPH rule: ``campaign run --adaptive-stop`` sets ``NOISE_Z`` for
SPH) judges 2 and 3 against the run's own noise, since an SPH probe's per-period maxima scatter by
a few per cent from particle noise (docs/fidelity.md, "The adaptive stop" and "A continued SPH
sweep and the adaptive stop"), far above a noise-free tolerance:

2'. the window grows to the ``w`` periods whose mean has a standard error of at most ``tolerance``
   (relative): ``w = max(window_periods, (s / tolerance)^2)``, with ``s`` the relative scatter of
   one period's maximum about a straight line through the last ``max(2 w, SCATTER_PERIODS)``
   maxima, inflated by ``(1 + r1) / (1 - r1)`` for their lag-1 autocorrelation ``r1`` (clipped to
   [0, 0.9]) so that
   ``s / sqrt(w)`` stays a standard error when neighbouring maxima are correlated; and the means of
   the last two ``w``-period windows differ by at most ``max(tolerance, noise_z s sqrt(2 / w))``
   (no drift that the noise does not explain). The WEFD window of the stopped run is the last ``w``;
3'. the free-mode ratio is below ``free_mode_limit``, or it has stopped falling: at least
   ``PLATEAU`` times the ratio over the ``spectral_periods`` before (a decaying free mode falls
   faster than that: by exp(-2 pi xi1 spectral_periods T / T1) per check, 0.24 at SPH's xi1 = 0.019
   over 12 periods at T = T1; what stays is the noise, or a steady non-periodic response whose
   maxima statistics 2' has already found steady).

``stop_decision`` evaluates this for one partial series; ``first_stop`` scans a complete series
period by period for the first time it would have stopped (what an adaptive run would have
produced, for measuring the saving and the error). ``StopDecision.mean`` is the WEFD value at
that point (the trailing window), which is what the stopped run's table holds when its transient
is set to ``stop - window_periods`` periods.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass

import numpy as np

from campaign.analysis.maxima import per_period_maxima
from campaign.analysis.spectra import FREE_MODE_LIMIT, amplitude_spectrum, free_mode_check, spectral_segment
from campaign.analysis.window import select_window
from campaign.errors import InputError

__all__ = ["StoppingRule", "DEFAULT_RULE", "CONTINUED_RULE", "NOISE_Z", "SCATTER_PERIODS", "PLATEAU", "StopDecision",
           "stop_decision", "first_stop"]

NOISE_Z = 2.0
"""``noise_z`` of the SPH rule: a drift between the last two windows counts once it exceeds two of
its standard errors (and the tolerance)."""

SCATTER_PERIODS = 24
"""2': the scatter ``s`` is measured over at least this many maxima (its own relative error is then
about 1 / sqrt(2 (24 - 2)) = 15 %), the last ``max(2 w, 24)``."""

PLATEAU = 0.9
"""3': a free-mode ratio that is still at least this fraction of the one a check window earlier
has stopped falling (module docstring)."""


@dataclass(frozen=True)
class StoppingRule:
    """Thresholds of the adaptive stop (periods are forcing periods T)."""

    tolerance: float = 0.005
    """Largest relative change of the trailing-window mean of the maxima over ``window_periods``."""
    window_periods: int = 20
    """Length of the trailing window of maxima (the WEFD window of the stopped run)."""
    min_periods: float = 40.0
    """Never stop before this many periods."""
    max_periods: float = 300.0
    """Always stop here (the reference study's 300 s record is ~237 periods at T = T1)."""
    spectral_periods: int = 24
    """Trailing periods of the free-mode check (a multiple of 6)."""
    free_mode_limit: float = FREE_MODE_LIMIT
    """Free-mode amplitude over the forced amplitude below which the window is steady."""
    probe_floor: float = 0.1
    """Probes whose mean maximum is below this fraction of the largest do not enter 2."""
    noise_z: float = 0.0
    """0: the noise-free rule (theory models). > 0: 2' and 3' of the module docstring, with a drift
    of more than ``noise_z`` standard errors counting as not steady (SPH: ``NOISE_Z``)."""

    def __post_init__(self) -> None:
        checks = {
            "tolerance": (self.tolerance, 0.0, 1.0),
            "free_mode_limit": (self.free_mode_limit, 0.0, 1.0),
            "probe_floor": (self.probe_floor, 0.0, 1.0),
            "min_periods": (self.min_periods, 0.0, 1e6),
            "max_periods": (self.max_periods, 0.0, 1e6),
        }
        for name, (value, lo, hi) in checks.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (lo < value <= hi):
                raise InputError(f"stop.{name}", value, f"must be a number in ({lo:g}, {hi:g}]")
        z = self.noise_z
        if isinstance(z, bool) or not isinstance(z, (int, float)) or not 0.0 <= z <= 10.0:
            raise InputError("stop.noise_z", z, "must be a number in [0, 10] (0: noise-free rule)")
        for name in ("window_periods", "spectral_periods"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 2:
                raise InputError(f"stop.{name}", value, "must be an integer >= 2")
        if self.spectral_periods % 6:
            raise InputError("stop.spectral_periods", self.spectral_periods, "must be a multiple of 6")
        need = 2 * self.window_periods
        if self.min_periods < max(need, self.spectral_periods):
            raise InputError("stop.min_periods", self.min_periods,
                             f"must be >= 2 window_periods ({need}) and >= spectral_periods ({self.spectral_periods})")
        if self.max_periods < self.min_periods:
            raise InputError("stop.max_periods", self.max_periods, f"must be >= min_periods = {self.min_periods:g}")

    def to_attrs(self) -> dict[str, str]:
        return {"adaptive_stop_rule": json.dumps(asdict(self), sort_keys=True)}


DEFAULT_RULE = StoppingRule()

CONTINUED_RULE = StoppingRule(window_periods=6, min_periods=12.0, spectral_periods=12)
"""The rule of a run continued from a neighbour's steady state (``campaign run --start-from``): the
same tolerance and free-mode limit, with a 6-period window and a 12-period free-mode check, since
such a run starts near its steady state and its transient is the decay of a small free mode. The
free-mode decay (criterion 3) is what ends it; over 12 periods that check is the time-domain one."""


@dataclass(frozen=True)
class StopDecision:
    """``stop`` or not after ``periods`` whole periods, why (``reason``), the trailing-window mean
    of the maxima per probe (``mean``), its largest relative change over the last window
    (``change``; noise-aware rule: between the last two windows; NaN before two windows), the
    free-mode ratio (spectral, or of the non-periodic part where the spectrum cannot separate it;
    NaN when not evaluated), the trailing window's length in periods (``window``) and the largest
    relative standard error of its mean from the maxima's scatter (``standard_error``; 0 for the
    noise-free rule, NaN before it is measured)."""

    stop: bool
    reason: str
    periods: int
    mean: np.ndarray
    change: float
    free_mode_ratio: float
    window: int
    standard_error: float


def _trailing_means(maxima: np.ndarray, window: int) -> np.ndarray:
    """Mean of ``window`` consecutive maxima ending at each period: (n_probes, n_periods - window + 1)."""
    c = np.cumsum(np.pad(maxima, ((0, 0), (1, 0))), axis=1)
    return (c[:, window:] - c[:, :-window]) / window


def _kept(now: np.ndarray, rule: StoppingRule) -> np.ndarray:
    """Probes whose mean maximum is at least ``probe_floor`` of the largest (all when none is > 0)."""
    scale = np.abs(now)
    return scale >= rule.probe_floor * scale.max() if scale.max() > 0 else np.ones(scale.size, bool)


def _relative_scatter(maxima: np.ndarray) -> np.ndarray:
    """Per probe: the relative scatter ``s`` of 2' (module docstring) of the maxima (n_probes, n)."""
    k = np.arange(maxima.shape[1], dtype=float)
    slope, offset = np.polyfit(k, maxima.T, 1)
    resid = maxima - (slope[:, None] * k + offset[:, None])
    power = np.sum(resid**2, axis=1)
    r1 = np.divide(np.sum(resid[:, 1:] * resid[:, :-1], axis=1), power, out=np.zeros_like(power), where=power > 0)
    r1 = np.clip(r1, 0.0, 0.9)
    var = power / max(maxima.shape[1] - 2, 1) * (1 + r1) / (1 - r1)
    return np.sqrt(var) / np.abs(maxima.mean(axis=1))


def _steady_mean(maxima, n, rule):
    """Criterion 2 (or 2') after ``n >= window_periods`` periods: (steady, reason if not, mean,
    change, window, standard error)."""
    w = rule.window_periods
    if rule.noise_z == 0:
        means = _trailing_means(maxima[:, :n], w)
        now = means[:, -1]
        if means.shape[1] <= w:
            return False, f"only {n} periods (< 2 windows of {w})", now, math.nan, w, 0.0
        keep = _kept(now, rule)
        recent = means[keep][:, -(w + 1):]
        change = float(np.max(np.abs(recent - now[keep, None]) / np.abs(now[keep, None])))
        if not change < rule.tolerance:
            return False, f"running mean still changing ({change:.3g} >= {rule.tolerance:g})", now, change, w, 0.0
        return True, "", now, change, w, 0.0
    keep = _kept(maxima[:, n - w:n].mean(axis=1), rule)
    while True:  # grow the window until its mean's standard error is within the tolerance
        span = max(2 * w, SCATTER_PERIODS)
        if span > n:  # not yet; the mean of the last window that fits (stopped at max_periods only)
            last = min(w, n)
            return (False, f"noise needs {span} periods (2 windows of {w}, >= {SCATTER_PERIODS} maxima; > {n})",
                    maxima[:, n - last:n].mean(axis=1), math.nan, last, math.nan)
        scatter = _relative_scatter(maxima[keep, n - span:n])
        need = max(rule.window_periods, math.ceil((float(scatter.max()) / rule.tolerance) ** 2))
        if need <= w:
            break
        w = need
    before, now = maxima[:, n - 2 * w:n - w].mean(axis=1), maxima[:, n - w:n].mean(axis=1)
    drift = np.abs(now[keep] - before[keep]) / np.abs(now[keep])
    allowed = np.maximum(rule.tolerance, rule.noise_z * scatter * math.sqrt(2.0 / w))
    change, error = float(drift.max()), float((scatter / math.sqrt(w)).max())
    if np.any(drift > allowed):
        worst = int(np.argmax(drift / allowed))
        return (False, f"mean drifting beyond its noise ({drift[worst]:.3g} > {allowed[worst]:.3g} between two "
                f"{w}-period windows)", now, change, w, error)
    return True, "", now, change, w, error


def _free_mode_ratio(time, eta_ref, period, first_natural_period, n, spectral_periods, limit):
    """(ratio, how) of criterion 3 over the ``spectral_periods`` before period ``n``."""
    t_end = n * period
    inside = time < t_end - 0.5 * (time[1] - time[0])
    segment = spectral_segment(time[inside], eta_ref[inside], period, n - spectral_periods,
                               min_periods=spectral_periods)
    free = free_mode_check(segment, amplitude_spectrum(segment), period / first_natural_period, limit)
    return (free.ratio, "spectral") if free.separable else (_non_periodic_ratio(segment), "non-periodic part")


def _decide(maxima, n, time, eta_ref, period, first_natural_period, rule) -> StopDecision:
    """Decision after ``n`` periods, from the per-period maxima of the first ``n`` periods."""
    w = rule.window_periods
    if n < w:
        nan = np.full(maxima.shape[0], np.nan)
        return StopDecision(False, f"only {n} periods (< window {w})", n, nan, math.nan, math.nan, w, math.nan)
    steady, why, now, change, w, error = _steady_mean(maxima, n, rule)
    if n >= rule.max_periods:
        return StopDecision(True, f"maximum duration {rule.max_periods:g} periods", n, now, change, math.nan, w,
                            error)
    if n < rule.min_periods:
        return StopDecision(False, f"{n} periods < minimum {rule.min_periods:g}", n, now, change, math.nan, w, error)
    if not steady:
        return StopDecision(False, why, n, now, change, math.nan, w, error)
    sp, limit = rule.spectral_periods, rule.free_mode_limit
    ratio, how = _free_mode_ratio(time, eta_ref, period, first_natural_period, n, sp, limit)
    settled = f"{how} {ratio:.3g} < {limit:g}"
    if not ratio < limit:
        earlier = math.nan
        if rule.noise_z > 0 and n - 2 * sp >= 0:
            earlier, _ = _free_mode_ratio(time, eta_ref, period, first_natural_period, n - sp, sp, limit)
        if not ratio >= PLATEAU * earlier:
            return StopDecision(False, f"free mode not decayed ({how} {ratio:.3g} >= {limit:g})", n, now, change,
                                ratio, w, error)
        settled = f"{how} {ratio:.3g} on its floor ({earlier:.3g} {sp} periods before)"
    noise = f" (standard error {error:.3g})" if rule.noise_z > 0 else ""
    return StopDecision(True, f"converged: change {change:.3g} over {w} periods{noise}, free mode {settled}", n, now,
                        change, ratio, w, error)


def _non_periodic_ratio(segment) -> float:
    """sqrt(2) rms of (eta - its mean period waveform) over the waveform's half range (module docstring)."""
    per = segment.eta.size // segment.n_periods
    if per * segment.n_periods != segment.eta.size or per < 2:
        return math.inf  # not an integer number of samples per period: cannot fold, never counts as steady
    folded = segment.eta.reshape(segment.n_periods, per)
    wave = folded.mean(axis=0)
    half = 0.5 * float(wave.max() - wave.min())
    rms = float(np.sqrt(np.mean((folded - wave) ** 2)))
    return math.sqrt(2.0) * rms / half if half > 0 else (0.0 if rms == 0 else math.inf)


def _prepare(time, eta, period, reference_probe):
    time = np.asarray(time, dtype=float)
    eta = np.atleast_2d(np.asarray(eta, dtype=float))
    if eta.shape[1] != time.size:
        raise InputError("eta", f"shape {eta.shape}", f"must be (n_probes, {time.size})")
    if not 0 <= reference_probe < eta.shape[0]:
        raise InputError("reference_probe", reference_probe, f"must be a probe index in [0, {eta.shape[0]})")
    window = select_window(time, period, 0.0, min_periods=1)
    maxima = np.stack([per_period_maxima(e, window.edges) for e in eta])
    return time, eta, maxima, window.n_periods


def stop_decision(time, eta, period: float, first_natural_period: float, rule: StoppingRule = DEFAULT_RULE,
                  reference_probe: int = 1) -> StopDecision:
    """Whether a run whose series so far is (``time``, ``eta``) may stop now (module docstring).

    ``eta`` is (n_probes, nt) or (nt,); ``reference_probe`` indexes the free-mode probe (1: eta5
    of the default probes). Only whole periods count.
    """
    time, eta, maxima, n = _prepare(time, eta, period, reference_probe)
    return _decide(maxima, n, time, eta[reference_probe], period, first_natural_period, rule)


def first_stop(time, eta, period: float, first_natural_period: float, rule: StoppingRule = DEFAULT_RULE,
               reference_probe: int = 1) -> StopDecision:
    """The first whole period at which an adaptive run of this series would have stopped.

    When the series ends before any stop, the decision at its end is returned (``stop`` False).
    """
    time, eta, maxima, n_total = _prepare(time, eta, period, reference_probe)
    start = int(math.ceil(rule.min_periods))
    decision = None
    for n in range(min(start, n_total), n_total + 1):
        decision = _decide(maxima, n, time, eta[reference_probe], period, first_natural_period, rule)
        if decision.stop:
            return decision
    return decision if decision is not None else _decide(maxima, n_total, time, eta[reference_probe], period,
                                                         first_natural_period, rule)

