"""Regime label of a probe series from its spectrum and stroboscopic section (docs/theory.md section 8).

Every threshold lives in ``RegimeThresholds`` (frozen; ``DEFAULT_THRESHOLDS``), recorded with each
label. Energies are sums of the squared Hann amplitude spectrum (``campaign.analysis.spectra``)
over the bins above the mean (f* >= 2 bins); a "line" m/q is its nearest bin +-1 bin. Decision, in
order (the first rule that holds gives the label):

1. ``chaotic``: the continuous background (the energy more than 2 bins away from every discrete
   line, a line being a local maximum of the power ``line_contrast`` times above the running
   median of the power over ``background_width`` in f*) holds more than ``chaotic_background``
   of the energy. Decided first: a broadband signal has no free-mode line to check.
2. ``transient``: the free-mode amplitude near f1* = T/T1 is at least ``free_mode_ratio`` of the
   f* = 1 amplitude (the free mode has not decayed: the window is not steady).
3. periodic with period qT, for the least q in 1, 2, 3 with more than ``periodic_line_fraction`` of
   the energy on the lines m/q, and stroboscopic samples eta(t_s + kT) that, grouped by k mod q,
   spread (std) by less than ``strobe_spread`` of the signal range:
   q = 1: ``doubling-frequency`` if A(2)/A(1) >= ``doubling_ratio`` (two crests per period),
   else ``periodic-non-monochromatic`` if max_j>=2 A(j)/A(1) > ``harmonic_ratio``, else
   ``periodic-monochromatic``; q = 2: ``doubling-period``; q = 3: ``tripling-period``.
4. ``quasi-periodic``: discrete lines (low background) that are not all at multiples of 1/q.

The window must hold at least ``min_periods`` whole forcing periods (a multiple of 6 is used).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np
from scipy.ndimage import median_filter

from campaign.analysis.spectra import (
    FREE_MODE_LIMIT,
    Segment,
    Spectrum,
    amplitude_spectrum,
    free_mode_check,
    line_amplitudes,
    spectral_segment,
    stroboscopic_section,
)
from campaign.analysis.window import DEFAULT_TRANSIENT_PERIODS
from campaign.errors import InputError

__all__ = [
    "REGIMES",
    "UNCLASSIFIED",
    "RegimeThresholds",
    "DEFAULT_THRESHOLDS",
    "RegimeResult",
    "classify",
    "classify_segment",
]

REGIMES = (
    "periodic-monochromatic",
    "periodic-non-monochromatic",
    "doubling-frequency",
    "doubling-period",
    "tripling-period",
    "quasi-periodic",
    "chaotic",
    "transient",
)
"""Labels ``classify`` returns."""

UNCLASSIFIED = "unclassified"
"""Label a WEFD table gives a failed run, or a window too short to classify."""


@dataclass(frozen=True)
class RegimeThresholds:
    """Thresholds of the regime rules (module docstring), dimensionless unless stated."""

    periodic_line_fraction: float = 0.95
    """Least share of the energy on the lines m/q for a period-qT signal."""
    strobe_spread: float = 0.02
    """Largest std of the grouped stroboscopic samples, as a fraction of the signal range."""
    harmonic_ratio: float = 0.10
    """A(j)/A(1), j >= 2, above which a periodic signal is non-monochromatic."""
    doubling_ratio: float = 0.5
    """A(2)/A(1) from which a period-T signal is doubling-frequency (two crests appear near 0.5)."""
    chaotic_background: float = 0.10
    """Share of the energy in the continuous background above which a signal is chaotic.

    docs/theory.md 8 notes the original proposal of ~0.2; a strongly forced chaotic response keeps
    most of its energy in the forced lines (Ueda's attractor x'' + 0.05 x' + x^3 = 7.5 cos t
    measures 0.20-0.27 over 60-120 periods), while quasi-periodic and periodic signals with 2%
    noise stay below 0.002.
    """
    free_mode_ratio: float = FREE_MODE_LIMIT
    """A(f1*)/A(1) from which the free mode counts as not decayed (transient)."""
    line_contrast: float = 30.0
    """Least ratio of a discrete line's power to the running median of the power around it."""
    background_width: float = 0.5
    """Width of the running median of the power, in f*."""
    min_periods: int = 24
    """Least number of whole forcing periods in the window (f* resolution 1/24)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "min_periods":
                if not (isinstance(value, int) and value >= 6):
                    raise InputError(f"thresholds.{f.name}", value, "must be an integer >= 6")
            elif not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InputError(f"thresholds.{f.name}", value, "must be a finite number > 0")
        for name in ("periodic_line_fraction", "chaotic_background", "strobe_spread"):
            if getattr(self, name) >= 1:
                raise InputError(f"thresholds.{name}", getattr(self, name), "must be a fraction < 1")

    def to_dict(self) -> dict[str, float | int]:
        return asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)

    @classmethod
    def from_dict(cls, d: dict) -> "RegimeThresholds":
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise InputError("thresholds", unknown[0], f"unknown key; allowed: {', '.join(sorted(known))}")
        return cls(**d)


DEFAULT_THRESHOLDS = RegimeThresholds()


@dataclass(frozen=True)
class RegimeResult:
    """A label (one of ``REGIMES``), the features that decided it, and the thresholds used."""

    label: str
    features: dict = field(default_factory=dict)
    thresholds: RegimeThresholds = DEFAULT_THRESHOLDS


def _energies(spectrum: Spectrum, th: RegimeThresholds) -> tuple[np.ndarray, float, float]:
    """Power per bin (DC lobe zeroed), total energy and energy of the continuous background.

    A discrete line is a local maximum of the power more than ``th.line_contrast`` times the
    running median around it; the background is everything outside +-2 bins of a line (the
    Hann main lobe of a line between bins).
    """
    power = spectrum.amplitude**2
    power[:2] = 0.0
    size = max(3, int(round(th.background_width / spectrum.resolution)) | 1)
    floor = median_filter(power, size=size, mode="nearest")
    peak = np.zeros(power.size, dtype=bool)
    peak[1:-1] = (power[1:-1] >= power[:-2]) & (power[1:-1] >= power[2:]) & (power[1:-1] > th.line_contrast * floor[1:-1])
    lines = np.zeros(power.size, dtype=bool)
    for k in np.flatnonzero(peak):
        lines[max(k - 2, 0):k + 3] = True
    total = float(power.sum())
    return power, total, total - float(power[lines].sum())


def _line_fraction(spectrum: Spectrum, power: np.ndarray, total: float, q: int) -> float:
    on = np.zeros(power.size, dtype=bool)
    for m in range(1, int(spectrum.fstar[-1] * q) + 1):
        k = spectrum.bin_of(m / q)
        on[max(k - 1, 0):k + 2] = True
    return float(power[on].sum() / total) if total > 0 else 1.0


def _strobe_groups(samples: np.ndarray, q: int, scale: float) -> tuple[float, int]:
    """Largest std of the samples grouped by k mod q (fraction of ``scale``), and distinct group count."""
    groups = [samples[r::q] for r in range(q)]
    spread = max(float(g.std()) for g in groups) / scale
    means = np.sort([g.mean() for g in groups])
    distinct = 1 + int(np.sum(np.diff(means) > 2.0 * spread * scale + 1e-12 * scale))
    return spread, distinct


def classify_segment(segment: Segment, period_ratio: float, thresholds: RegimeThresholds = DEFAULT_THRESHOLDS) -> RegimeResult:
    """Label a steady segment (``spectra.spectral_segment``); ``period_ratio`` = T/T1 = f1*."""
    th = thresholds
    spectrum = amplitude_spectrum(segment)
    power, total, background = _energies(spectrum, th)
    amps = line_amplitudes(spectrum)
    a1 = amps["A(1)"]
    scale = float(segment.eta.max() - segment.eta.min())
    _, strobe, _ = stroboscopic_section(segment)
    free = free_mode_check(segment, spectrum, period_ratio, th.free_mode_ratio)
    features: dict = {
        "n_periods": segment.n_periods,
        "resolution_fstar": spectrum.resolution,
        "signal_range": scale,
        "background_fraction": background / total if total > 0 else 0.0,
        **amps,
        "A(f1)": free.amplitude,
        "free_mode_ratio": free.ratio,
        "free_mode_separable": free.separable,
        "harmonic_ratio": max(amps["A(2)"], amps["A(3)"]) / a1 if a1 > 0 else math.inf,
        "doubling_ratio": amps["A(2)"] / a1 if a1 > 0 else math.inf,
    }
    for q in (1, 2, 3):
        features[f"line_fraction_q{q}"] = _line_fraction(spectrum, power, total, q)
        spread, distinct = _strobe_groups(strobe, q, scale) if scale > 0 else (0.0, 1)
        features[f"strobe_spread_q{q}"] = spread
        features[f"strobe_clusters_q{q}"] = distinct

    def result(label: str, rule: str) -> RegimeResult:
        return RegimeResult(label, {**features, "decided_by": rule}, th)

    if features["background_fraction"] > th.chaotic_background:
        return result("chaotic", f"background_fraction > {th.chaotic_background:g}")
    if not free.steady:
        return result("transient", f"free_mode_ratio >= {th.free_mode_ratio:g}")
    for q in (1, 2, 3):
        if features[f"line_fraction_q{q}"] > th.periodic_line_fraction and features[f"strobe_spread_q{q}"] < th.strobe_spread:
            rule = f"line_fraction_q{q} > {th.periodic_line_fraction:g} and strobe_spread_q{q} < {th.strobe_spread:g}"
            if q == 2:
                return result("doubling-period", rule)
            if q == 3:
                return result("tripling-period", rule)
            if features["doubling_ratio"] >= th.doubling_ratio:
                return result("doubling-frequency", rule + f" and doubling_ratio >= {th.doubling_ratio:g}")
            if features["harmonic_ratio"] > th.harmonic_ratio:
                return result("periodic-non-monochromatic", rule + f" and harmonic_ratio > {th.harmonic_ratio:g}")
            return result("periodic-monochromatic", rule + f" and harmonic_ratio <= {th.harmonic_ratio:g}")
    return result("quasi-periodic", f"background_fraction <= {th.chaotic_background:g}, no period qT (q <= 3)")


def classify(
    time: np.ndarray,
    eta: np.ndarray,
    period: float,
    first_natural_period: float,
    transient_periods: float = DEFAULT_TRANSIENT_PERIODS,
    thresholds: RegimeThresholds = DEFAULT_THRESHOLDS,
) -> RegimeResult:
    """Regime of one probe series ``eta`` (dimensionless, shape (nt,)) sampled at ``time`` (s).

    ``period`` is the forcing period T and ``first_natural_period`` T1 (s). Raises WindowError
    when fewer than ``thresholds.min_periods`` whole periods follow ``transient_periods``.
    """
    if not (math.isfinite(first_natural_period) and first_natural_period > 0):
        raise InputError("first_natural_period", first_natural_period, "must be a finite T1 > 0 s")
    segment = spectral_segment(time, eta, period, transient_periods, min_periods=thresholds.min_periods)
    return classify_segment(segment, period / first_natural_period, thresholds)
