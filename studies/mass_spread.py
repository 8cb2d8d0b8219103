"""How far the particle masses drift apart with the mass flux (issue 7): one stability-matrix case, run on.

Runs a case of campaign.fidelity.stability.CASES (its scene and numerics over the reference preset,
with optional overrides, e.g. ``mass_flux: true``) for a number of sway periods and prints, every
few periods, each particle's mass over its own start mass (the ratio the solver's diagnostics
``mass_ratio_min|max`` sample): the range, the 1st and 99th percentiles, the standard deviation,
the largest change |ratio - 1| (analysis.bounds.mass_deviation's measure, bound 0.5) and the
relative change of the total mass. With fixed masses every ratio stays 1. Nothing is asserted:
the question is whether the spread levels off or keeps growing.

    NUMBA_NUM_THREADS=1 python studies/mass_spread.py A0.05-T0.5 [--resolution 10] [--periods 8] \
        [--every 2] [--numerics '{"shifting": "sun2019_flow", "mass_flux": true}']

Measured 2026-12-17 (N = 10, one thread beside another run, solver of bab46d7; the figures are
those after 8 periods, 5.06 s, unless said), A0.05-T0.5 with the flow law and the mass flux
(``'{"shifting": "sun2019_flow", "mass_flux": true}'``): 0.656 ... 1.675, std 0.144 (90 s wall);
with ``vicinity_shifting`` full 0.377 ... 2.166 (std 0.306), tangential 0.619 ... 1.854 (0.149);
with ``surface_shifting: none`` 0.885 ... 1.110 (0.036), after 64 periods (``--periods 64
--every 4``) 0.617 ... 1.831 (0.256; 0.26 ... 3.72, std 0.42 with the band's tangential shift):
the band's shift drives most of the drift, but without it the spread still grows.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from campaign.cli.options import json_object
from campaign.fidelity.stability import CASES, SAMPLES_PER_PERIOD
from campaign.sph import Simulation


def _spread_line(period: int, sim: Simulation, start_mass: np.ndarray, wall: float) -> str:
    """One line: the masses over their start masses after ``period`` sway periods."""
    mass = sim.particles()["mass"]
    ratio = mass / start_mass
    p1, p99 = np.percentile(ratio, (1.0, 99.0))
    return (f"period {period:4d} (t = {sim.time:7.2f} s): mass ratio {ratio.min():.3f} ... {ratio.max():.3f}, "
            f"1st-99th percentile {p1:.3f} ... {p99:.3f}, std {ratio.std():.3f}, "
            f"largest change {np.max(np.abs(ratio - 1.0)):.3f}, total {mass.sum() / start_mass.sum() - 1.0:+.1e} "
            f"({time.perf_counter() - wall:.0f} s wall)")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("case", choices=sorted(CASES), help="a stability-matrix case (its scene and numerics)")
    p.add_argument("--resolution", type=int, default=10, help="N = h/dr where the case sets none (default 10)")
    p.add_argument("--periods", type=int, default=8, help="sway periods to run (default 8)")
    p.add_argument("--every", type=int, default=2, help="print every this many periods (default 2)")
    p.add_argument("--numerics", type=json_object, default="{}",
                   help="JSON object of SPH settings over the reference preset (the case's own win)")
    args = p.parse_args()
    if args.periods < 1 or args.every < 1:
        p.error(f"--periods {args.periods} and --every {args.every}: both must be >= 1")
    case = CASES[args.case]
    scene = case.scene()
    settings = case.settings(args.resolution, args.numerics)
    period = scene.sway.period
    sim = Simulation(scene, settings, period / SAMPLES_PER_PERIOD)
    start_mass = sim.particles()["mass"]
    print(f"{args.case}: N = {settings.resolution}, {sim.n_fluid} fluid particles, T = {period:.4g} s, "
          f"overrides {args.numerics or 'none'}, mass flux {'on' if settings.mass_flux else 'off'}", flush=True)
    wall = time.perf_counter()
    for k in range(args.every, args.periods + 1, args.every):
        sim.advance(k * period)
        print(_spread_line(k, sim, start_mass, wall), flush=True)


if __name__ == "__main__":
    main()
