"""How much a model's error in the first natural period moves a forced scene's WEFD point.

A solver whose first sloshing period is T1' = (1 + eps) T1 (T1 of linear potential theory), forced
at T = R T1, answers as an exact model forced at T / T1' = R / (1 + eps): near resonance mode 1's
detuning sets the response, so eps is the solver's phase error seen by the WEFD. This script runs
the multimodal model (campaign.theory.modal; cheap, and within its validity for small eps the
detuning is its dominant dependence) at R / (1 + eps) over the convergence study's protocol (16
periods from rest, the maxima of the last 8, config/convergence.yaml) for several damping ratios,
and prints eta5 (the probe 5 cm from the left wall), its change against eps = 0, the local
sensitivity d ln(eta5) / d eps (central difference) and the period error that keeps eta5 within
10 %, 3 % and 1 %: what a solver's free-decay period (studies/mode_damping.py) must reach for
the resonant scene to be converged to a preset's budget. For comparison, the undamped linear
steady state eta ~ 1 / (sigma1'^2 - sigma^2) gives d ln(eta) / d eps = 2 / (1 - (T1/T)^2), +24 at
T/T1 = 1.044: a shorter solver period (eps < 0) moves the forcing away from resonance.

    python studies/resonance_detuning.py [--amplitude 0.01] [--period-ratio 1.044] \
        [--damping 0.00038 --damping 0.004 --damping 0.01] [--eps -0.005 --eps 0.005 ...]
"""

from __future__ import annotations

import argparse

import numpy as np

from campaign.analysis.wefd import maxima_statistics
from campaign.errors import InputError
from campaign.scene import Scene
from campaign.theory.damping import laminar_damping
from campaign.theory.modal import ModalSettings, integrate_many

PERIODS = 16
"""Forcing periods from rest (config/convergence.yaml ``periods``)."""
TRANSIENT = 8
"""Periods before the WEFD window (config/convergence.yaml ``transient_periods``)."""
PROBE = 1
"""Index of the probe at x = 0.05 m among the seed probes (eta5)."""
BUDGETS = (0.10, 0.03, 0.01)
"""The presets' error budgets: quick look, engineering, paper quality."""
STEP = 0.0025
"""Half-width of the central difference in eps for the local sensitivity."""


def eta5(amplitude: float, period_ratios: list[float], settings: ModalSettings) -> np.ndarray:
    """eta5 mean of maxima (dimensionless) of modal runs at each forcing ratio T/T1."""
    scenes = [Scene.from_ratios(amplitude, r) for r in period_ratios]
    results = integrate_many(scenes, settings, PERIODS)
    out = []
    for scene, result in zip(scenes, results):
        if result.status != "ok":
            raise SystemExit(f"modal run at T/T1 = {scene.period_ratio:.5f}, xi = {settings.damping} failed: {result.status}")
        stats = maxima_statistics(result.time, result.eta, scene.sway.period, transient_periods=TRANSIENT)
        out.append(stats.eta_max_mean[PROBE])
    return np.array(out)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--amplitude", type=float, default=0.01, help="A/L (default 0.01)")
    p.add_argument("--period-ratio", type=float, default=1.044, help="T/T1 of theory (default 1.044)")
    p.add_argument("--damping", type=float, action="append",
                   help="modal damping ratio xi (repeatable; default laminar, 0.004, 0.01)")
    p.add_argument("--eps", type=float, action="append",
                   help="relative error of the solver's T1 (repeatable; default -0.01 ... 0.01)")
    args = p.parse_args()
    if not (0 < args.amplitude < 0.2 and args.period_ratio > 0):
        p.error(f"--amplitude {args.amplitude} must be in (0, 0.2) and --period-ratio {args.period_ratio} > 0")
    eps = sorted(set(args.eps or [-0.01, -0.005, -0.0025, 0.0025, 0.005, 0.01]) | {0.0})
    if min(eps) <= -0.5:
        p.error(f"--eps {min(eps)} must be > -0.5 (a period error of less than 50 %)")
    dampings = args.damping or [float(laminar_damping(1)[0]), 0.004, 0.01]
    try:  # every damping ratio first: a bad --damping stops before any run
        settings = [ModalSettings(damping=xi) for xi in dampings]
    except InputError as err:
        p.error(f"--{err}")
    r = args.period_ratio
    print(f"A/L = {args.amplitude}, T/T1 = {r}, {PERIODS} periods from rest, maxima of the last "
          f"{PERIODS - TRANSIENT}; eta5 of the modal model at T/T1' = R / (1 + eps)")
    for xi, modal in zip(dampings, settings):
        values = eta5(args.amplitude, [r / (1 + e) for e in eps], modal)
        base = values[eps.index(0.0)]
        minus, plus = eta5(args.amplitude, [r / (1 - STEP), r / (1 + STEP)], modal)
        slope = (np.log(plus) - np.log(minus)) / (2 * STEP)
        row = ", ".join(f"{e:+.4f}: {v:.5f} ({v / base - 1:+.1%})" for e, v in zip(eps, values))
        tolerable = ", ".join(f"{b:.0%}: |eps| < {b / abs(slope):.2%}" for b in BUDGETS)
        print(f"xi = {xi:.5f}: eta5 = {base:.5f}; d ln(eta5)/d eps = {slope:+.1f}; tolerable {tolerable}")
        print(f"    {row}", flush=True)


if __name__ == "__main__":
    main()
