"""Validity limits of the theories (docs/theory.md section 6), turned into flags on each result.

A theory result outside its limits is kept but marked: ``point_flags`` returns "ok" or a
";"-separated list of

- ``roof_impact``: eta_max above the freeboard (H_t - h)/L at some probe;
- ``beyond_weakly_nonlinear``: |beta1|/L > ``weakly_nonlinear_beta1`` (0.1; also k1 |beta1| ~ 0.3,
  the steepness where potential theory stops), ``outside_theory``: |beta1|/L > ``theory_beta1``;
- ``near_T3``, ``near_2T2``, ``near_3T3``: within ``resonance_tolerance`` (relative, in T/T1) of a
  resonance the Moiseev system does not describe (primary mode 3, secondary modes 2 and 3);
- ``near_T1`` (linear only): linear theory is singular/invalid at primary resonance;
- ``outside_secular_range`` (duffing only): T/T1 outside ``secular_range`` (m singular at 2 T2);
- ``band_spread``: the theory's own uncertainty band (forms or m evaluations) is wider than
  ``spread_tolerance`` of the response;
- ``not_finite``: the result is infinite or NaN (undamped exact resonance, or a failed run);
- ``invalid_run``: a modal run stopped (its status says why).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass

import numpy as np

from campaign.theory.linear import natural_periods

__all__ = ["ValidityLimits", "DEFAULT_LIMITS", "resonance_ratios", "point_flags", "band", "relative_spread"]


@dataclass(frozen=True)
class ValidityLimits:
    """Thresholds of the flags (dimensionless); recorded in every theory table."""

    weakly_nonlinear_beta1: float = 0.1
    theory_beta1: float = 0.3
    resonance_tolerance: float = 0.02
    secular_range: tuple[float, float] = (0.8, 1.24)
    spread_tolerance: float = 0.05

    def to_attrs(self) -> dict[str, str]:
        return {"validity_limits": json.dumps(asdict(self), sort_keys=True)}


DEFAULT_LIMITS = ValidityLimits()


def resonance_ratios(length: float, depth: float, gravity: float) -> dict[str, float]:
    """T/T1 of T3 (primary, mode 3), 2 T2 and 3 T3 (secondary) for the tank."""
    t = natural_periods(3, length, depth, gravity)
    return {"T3": t[2] / t[0], "2T2": 2 * t[1] / t[0], "3T3": 3 * t[2] / t[0]}


def band(first: np.ndarray, second: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper edges of the band spanned by two predictions (NaN ignored where one exists)."""
    with np.errstate(invalid="ignore"):
        return np.fmin(first, second), np.fmax(first, second)


def relative_spread(low: np.ndarray, high: np.ndarray) -> float:
    """Width of the band relative to the response: max over probes of (high - low) / max(high)."""
    top = np.nanmax(np.abs(high)) if np.any(np.isfinite(high)) else np.nan
    if not np.isfinite(top) or top == 0:
        return 0.0
    return float(np.nanmax(high - low) / top)


def point_flags(model: str, period_ratio: float, eta_max: np.ndarray, beta1_ratio: float,
                freeboard_ratio: float, resonances: dict[str, float],
                limits: ValidityLimits = DEFAULT_LIMITS, spread: float | None = None,
                status: str = "ok") -> str:
    """Validity flags of one theory result (see the module docstring); "ok" when there are none.

    ``eta_max`` over probes (dimensionless), ``beta1_ratio`` = max |beta1| / L, ``freeboard_ratio``
    = (H_t - h) / L, ``resonances`` from ``resonance_ratios``, ``spread`` from ``relative_spread``.
    """
    flags = []
    if status != "ok":
        flags.append("invalid_run")
    eta_max = np.asarray(eta_max, dtype=float)
    if status == "ok" and not (np.all(np.isfinite(eta_max)) and np.isfinite(beta1_ratio)):
        flags.append("not_finite")
    with np.errstate(invalid="ignore"):
        if np.any(eta_max > freeboard_ratio):
            flags.append("roof_impact")
    if beta1_ratio > limits.weakly_nonlinear_beta1:
        flags.append("beyond_weakly_nonlinear")
    if beta1_ratio > limits.theory_beta1:
        flags.append("outside_theory")
    for name, ratio in resonances.items():
        if abs(period_ratio - ratio) <= limits.resonance_tolerance * ratio:
            flags.append(f"near_{name}")
    if model == "linear" and abs(period_ratio - 1.0) <= limits.resonance_tolerance:
        flags.append("near_T1")
    lo, hi = limits.secular_range
    if model == "duffing" and not (lo <= period_ratio <= hi):
        flags.append("outside_secular_range")
    if spread is not None and spread > limits.spread_tolerance:
        flags.append("band_spread")
    return ";".join(flags) if flags else "ok"
