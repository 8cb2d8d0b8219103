"""Maxima of a probe series: the spike rule, per-period maxima and local peaks.

Spike rule (why: a splash crossing a wave probe can put one sample far above the free surface, and
one such sample would set the maximum of its forcing period). A sample i is a spike when it stands
above the larger of its two neighbours by more than both

* ``SPIKE_RULE.sigma_factor`` robust standard deviations of the second difference
  eta[i-1] - 2 eta[i] + eta[i+1] over the window (1.4826 x median absolute deviation), and
* ``SPIKE_RULE.range_fraction`` of the robust range of the signal (99th minus 1st percentile).

The first condition ignores the curvature of a smooth crest and measurement noise; the second
keeps legitimate sharp crests (a crest that climbs over several samples never qualifies). A spike
is replaced by the mean of its two neighbours before the maxima are taken, in one pass: only
single samples are spikes, so a crest of two equally high samples is real and kept.

Maxima ("per_period", the default): the largest sample of each whole forcing period of the window,
refined by the parabola through it and its two neighbours when it is a strict interior local
maximum (so a crest between samples is not under-read by up to 1 - cos(pi/samples per period)).
"local": every peak of scipy.signal.find_peaks with a prominence of at least ``prominence`` times
the robust range, refined the same way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

__all__ = ["SpikeRule", "SPIKE_RULE", "remove_spikes", "peak_offsets", "refine_peaks", "per_period_maxima", "local_maxima"]


@dataclass(frozen=True)
class SpikeRule:
    """Thresholds of the spike rule (module docstring)."""

    sigma_factor: float = 10.0
    """Spike height above the larger neighbour, in robust std of the second difference."""
    range_fraction: float = 0.05
    """Spike height above the larger neighbour, as a fraction of the robust signal range."""


SPIKE_RULE = SpikeRule()


def _robust_range(x: np.ndarray) -> np.ndarray:
    lo, hi = np.percentile(x, [1.0, 99.0], axis=-1)
    return hi - lo


def remove_spikes(eta: np.ndarray, rule: SpikeRule = SPIKE_RULE) -> tuple[np.ndarray, np.ndarray]:
    """Replace single-sample spikes along the last axis by the mean of their neighbours.

    Returns the cleaned copy and the number of spikes per series (shape ``eta.shape[:-1]``).
    """
    eta = np.array(eta, dtype=float, copy=True)
    left, mid, right = eta[..., :-2], eta[..., 1:-1], eta[..., 2:]
    d2 = left - 2.0 * mid + right
    med = np.median(d2, axis=-1, keepdims=True)
    sigma = 1.4826 * np.median(np.abs(d2 - med), axis=-1, keepdims=True)
    limit = np.maximum(rule.sigma_factor * sigma, rule.range_fraction * _robust_range(eta)[..., None])
    spike = (mid - np.maximum(left, right)) > limit
    # neighbours of a spike are never spikes themselves, so the replacement reads clean values
    mid[spike] = 0.5 * (left[spike] + right[spike])
    return eta, spike.sum(axis=-1)


def peak_offsets(y: np.ndarray, i: np.ndarray) -> np.ndarray:
    """Where the parabola through y[i-1], y[i], y[i+1] peaks, in samples from i (within +-0.5)
    where y[i] is a strict interior maximum; 0 elsewhere (an edge of the series, a flat top)."""
    i = np.asarray(i, dtype=np.int64)
    out = np.zeros(i.size)
    inner = (i > 0) & (i < y.size - 1)
    j = i[inner]
    y0, y1, y2 = y[j - 1], y[j], y[j + 1]
    strict = (y1 > y0) & (y1 > y2)
    curvature = np.where(strict, y0 - 2.0 * y1 + y2, -1.0)
    out[inner] = np.where(strict, 0.5 * (y0 - y2) / curvature, 0.0)
    return out


def refine_peaks(y: np.ndarray, i: np.ndarray) -> np.ndarray:
    """Heights of the parabolas through y[i-1], y[i], y[i+1] where y[i] is a strict interior maximum.

    Elsewhere y[i] itself (a maximum on the edge of the series, or a flat top of equal samples).
    """
    i = np.asarray(i, dtype=np.int64)
    offset = peak_offsets(y, i)
    out = y[i].astype(float)
    inner = (i > 0) & (i < y.size - 1)
    j = i[inner]
    out[inner] = y[j] - 0.25 * (y[j - 1] - y[j + 1]) * offset[inner]
    return out


def per_period_maxima(eta: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """The refined maximum of the 1D series ``eta`` within each period ``edges[j]:edges[j+1]``."""
    lengths = np.diff(edges)
    offsets = np.arange(int(lengths.max()))
    index = np.minimum(edges[:-1, None] + offsets[None, :], eta.size - 1)
    blocks = np.where(offsets[None, :] < lengths[:, None], eta[index], -np.inf)
    return refine_peaks(eta, edges[:-1] + np.argmax(blocks, axis=1))


def local_maxima(eta: np.ndarray, start: int, stop: int, prominence: float) -> np.ndarray:
    """Refined local peaks of the 1D series ``eta`` in ``start:stop`` with a relative prominence."""
    segment = eta[start:stop]
    scale = float(_robust_range(segment))
    peaks, _ = find_peaks(segment, prominence=prominence * scale if scale > 0 else None)
    return refine_peaks(eta, start + peaks)
