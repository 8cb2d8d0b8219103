"""Wall time of one 111-point WEFD theory curve (A/L = 0.01, T/T1 = 0.50 ... 1.60) per model.

Prints the median of a few repeats for linear, duffing (with and without the m band) and modal
(integration alone, and the full table: integration + WEFD reduction + regime labels, with and
without the form band), after one warm-up call that compiles the numba kernels. No assertions.
"""

from __future__ import annotations

import logging
import statistics
import time

import numpy as np

from campaign.cli.theorytable import duffing_table, linear_table, modal_table
from campaign.scene import Scene, Tank, default_probes
from campaign.theory.modal import ModalSettings, integrate_many

RATIOS = np.round(np.arange(0.5, 1.6001, 0.01), 4)
TANK = Tank()
PROBES = default_probes()
PERIODS = 120.0


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    logging.disable(logging.WARNING)
    settings = ModalSettings()
    scenes = [Scene.from_ratios(0.01, r, TANK) for r in RATIOS]
    start = time.perf_counter()
    integrate_many(scenes[:1], settings, 1)
    print(f"numba warm-up (compile or cache load): {time.perf_counter() - start:.2f} s")
    cases = [
        ("linear (201 modes)", lambda: linear_table([0.01], RATIOS, TANK, 9.81, PROBES, 0.01), 5),
        ("duffing (m at forcing, band with m at natural)", lambda: duffing_table([0.01], RATIOS, TANK, 9.81, PROBES, 0.01), 3),
        ("duffing (no band)", lambda: duffing_table([0.01], RATIOS, TANK, 9.81, PROBES, 0.01, with_band=False), 3),
        (f"modal integration only ({settings.n_modes} modes, {PERIODS:g} periods, "
         f"{settings.steps_per_period} RK4 steps/period)", lambda: integrate_many(scenes, settings, PERIODS), 3),
        ("modal table (no band)", lambda: modal_table([0.01], RATIOS, TANK, 9.81, PROBES, settings, PERIODS,
                                                      with_band=False), 3),
        ("modal table (band: both forms)", lambda: modal_table([0.01], RATIOS, TANK, 9.81, PROBES, settings, PERIODS), 3),
    ]
    print(f"111-point WEFD curve, A/L = 0.01, damping 0.01; median wall time of repeats:")
    for name, fn, repeats in cases:
        print(f"  {name:<95s} {median_time(fn, repeats):8.3f} s  (median of {repeats})")


if __name__ == "__main__":
    main()
