"""Spectra, phase maps and stroboscopic sections of a probe series (docs/theory.md section 8).

Frequencies are dimensionless, f* = f T (f* = 1 is the forcing). The spectrum is taken over the
last ``6 * floor(n / 6)`` whole forcing periods of the window (n whole periods after the
transient), so that f* = 1/2, 1/3 and 2/3 fall on frequency bins; its resolution is
1 / n_spectral periods in f*. The signal minus its mean is multiplied by a Hann window and the
amplitude is normalised by the window's sum, so a sine of amplitude a on a bin reads a.

The amplitude "at" a frequency f* is the largest amplitude within one bin of it (a Hann line on a
bin spreads over +-1 bin). The free-mode component is measured on a flat-top-windowed spectrum
(no scalloping: a line between bins reads its amplitude to 0.1%; main lobe +-5 bins, sidelobes
below 1e-4) as its largest amplitude within max(5 bins, 3% of f1*) of f1* = T/T1 (the nonlinear
natural frequency shifts with amplitude), leaving out the bins within 5 bins of the forced lines
m/q (q = 1, 2, 3). It must be below ``FREE_MODE_LIMIT`` of the f* = 1 amplitude for the window to
count as steady. When no bin is left (f1* within 5 bins of a forced line: a short window or T
near T1) the check cannot tell, says so (``separable`` false) and the window counts as steady.

Phase maps use d eta/dt by centred differences; the stroboscopic (Poincare) section samples eta
and d eta/dt at t_s + kT (t_s the start of the spectral window) by linear interpolation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from scipy.signal.windows import flattop

from campaign.analysis.window import DEFAULT_TRANSIENT_PERIODS, check_uniform, select_window
from campaign.errors import InputError

__all__ = [
    "FREE_MODE_LIMIT",
    "TRACKED_LINES",
    "Spectrum",
    "Segment",
    "spectral_segment",
    "amplitude_spectrum",
    "line_amplitudes",
    "FreeMode",
    "free_mode_check",
    "phase_map",
    "stroboscopic_section",
]

_FLATTOP_HALFWIDTH = 5
"""Half width of the flat-top window's main lobe (bins): beyond it a line leaks less than 1e-4."""

FREE_MODE_LIMIT = 0.01
"""The free-mode amplitude at f1* must be below this fraction of the f* = 1 amplitude (steady window)."""

TRACKED_LINES = (Fraction(1), Fraction(2), Fraction(3), Fraction(1, 2), Fraction(1, 3), Fraction(2, 3))
"""Forced lines whose amplitudes are reported: harmonics 1, 2, 3 and sub-harmonics 1/2, 1/3, 2/3."""


@dataclass(frozen=True)
class Segment:
    """Whole forcing periods of a uniformly sampled series: ``time`` (s), ``eta``, ``n_periods``."""

    time: np.ndarray
    eta: np.ndarray
    period: float
    n_periods: int

    @property
    def step(self) -> float:
        return float(self.time[1] - self.time[0])


@dataclass(frozen=True)
class Spectrum:
    """One-sided amplitude spectrum against f* = f T; ``resolution`` is the bin width in f*."""

    fstar: np.ndarray
    amplitude: np.ndarray
    resolution: float
    n_periods: int

    def bin_of(self, fstar: float) -> int:
        """Index of the bin nearest to ``fstar``."""
        return int(round(fstar / self.resolution))

    def at(self, fstar: float) -> float:
        """Largest amplitude within one bin of ``fstar`` (0 beyond the spectrum)."""
        k = self.bin_of(fstar)
        lo, hi = max(k - 1, 0), min(k + 2, self.amplitude.size)
        return float(self.amplitude[lo:hi].max()) if lo < hi else 0.0


def spectral_segment(
    time: np.ndarray,
    eta: np.ndarray,
    period: float,
    transient_periods: float = DEFAULT_TRANSIENT_PERIODS,
    min_periods: int = 6,
) -> Segment:
    """The last 6 * floor(n / 6) whole periods of the window of the 1D series ``eta``.

    Raises WindowError when fewer than ``min_periods`` (rounded up to a multiple of 6) whole
    periods follow the transient, InputError when the series is not uniformly sampled or finite.
    """
    eta = np.asarray(eta, dtype=float)
    time = np.asarray(time, dtype=float)
    if eta.ndim != 1 or eta.size != time.size:
        raise InputError("eta", f"shape {eta.shape}", f"must be one series of {time.size} samples")
    need = 6 * max(1, math.ceil(min_periods / 6))
    window = select_window(time, period, transient_periods, min_periods=need)
    n = 6 * (window.n_periods // 6)
    start, stop = int(window.edges[-1 - n]), window.stop
    check_uniform(time[start:stop])
    segment = eta[start:stop]
    if not np.all(np.isfinite(segment)):
        raise InputError("eta", "non-finite values", "the window of the series must be finite")
    return Segment(time[start:stop], segment, float(period), n)


def amplitude_spectrum(segment: Segment) -> Spectrum:
    """Hann-windowed amplitude spectrum of a segment (module docstring)."""
    x = segment.eta - segment.eta.mean()
    # periodic ("DFT-even") Hann: a line on a bin leaks into exactly its two neighbour bins
    w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(x.size) / x.size)
    amp = 2.0 * np.abs(np.fft.rfft(x * w)) / w.sum()
    n_samples = x.size
    resolution = segment.period / (n_samples * segment.step)
    return Spectrum(np.arange(amp.size) * resolution, amp, resolution, segment.n_periods)


def line_amplitudes(spectrum: Spectrum) -> dict[str, float]:
    """Amplitudes at the tracked lines, keyed ``A(1)``, ``A(2)``, ``A(1/2)`` ..."""
    return {f"A({line})": spectrum.at(float(line)) for line in TRACKED_LINES}


def _forced_mask(fstar: np.ndarray, resolution: float, halfwidth: float) -> np.ndarray:
    """True where ``fstar`` lies within ``halfwidth`` bins of a line m/q, q = 1, 2, 3, m >= 1."""
    mask = np.zeros(fstar.size, dtype=bool)
    for q in (1, 2, 3):
        m = np.maximum(np.round(fstar * q), 1.0)
        mask |= np.abs(fstar - m / q) <= halfwidth * resolution
    return mask


@dataclass(frozen=True)
class FreeMode:
    """The free-mode check: amplitude near f1*, its ratio to A(1), whether it was measurable, steady."""

    amplitude: float
    ratio: float
    separable: bool
    steady: bool


def _flattop_spectrum(segment: Segment) -> np.ndarray:
    """Amplitude spectrum with a periodic flat-top window: amplitudes within 0.1% wherever a line falls."""
    x = segment.eta - segment.eta.mean()
    w = flattop(x.size, sym=False)
    return 2.0 * np.abs(np.fft.rfft(w * x)) / w.sum()


def free_mode_check(
    segment: Segment, spectrum: Spectrum, first_natural_fstar: float, limit: float = FREE_MODE_LIMIT
) -> FreeMode:
    """Largest amplitude near f1* off the forced lines, against ``limit`` times A(1) (module docstring)."""
    if not (math.isfinite(first_natural_fstar) and first_natural_fstar > 0):
        raise InputError("first_natural_period", first_natural_fstar, "T/T1 must be a finite number > 0")
    res = spectrum.resolution
    half = max(_FLATTOP_HALFWIDTH * res, 0.03 * first_natural_fstar)
    band = np.flatnonzero((np.abs(spectrum.fstar - first_natural_fstar) <= half) & (spectrum.fstar > _FLATTOP_HALFWIDTH * res))
    band = band[~_forced_mask(spectrum.fstar[band], res, _FLATTOP_HALFWIDTH)]
    if band.size == 0:
        return FreeMode(0.0, 0.0, False, True)
    free = float(_flattop_spectrum(segment)[band].max())
    forced = spectrum.at(1.0)
    ratio = free / forced if forced > 0 else (math.inf if free > 0 else 0.0)
    return FreeMode(free, ratio, True, ratio < limit)


def phase_map(segment: Segment) -> tuple[np.ndarray, np.ndarray]:
    """Phase-map data (eta, d eta/dt in 1/s) of a segment, d eta/dt by centred differences."""
    return segment.eta, np.gradient(segment.eta, segment.time)


def stroboscopic_section(segment: Segment, phase: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times t_s + (k + phase) T, k = 0 ... n_periods - 1, and eta and d eta/dt there."""
    if not (0.0 <= phase < 1.0):
        raise InputError("phase", phase, "must be a fraction of the forcing period in [0, 1)")
    t = segment.time[0] + (np.arange(segment.n_periods) + phase) * segment.period
    eta, deta = phase_map(segment)
    return t, np.interp(t, segment.time, eta), np.interp(t, segment.time, deta)

