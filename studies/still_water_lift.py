"""Still water under particle shifting (issue 7): where the potential-energy gain of still-300s goes.

Runs the stability matrix's still-water scene (campaign.fidelity.stability.CASES["still-300s"],
reference preset) at one resolution, with optional setting overrides, and prints at a few times:
the probe level (mean of the probes, change from t = 0, in dr), the volume sum m/rho (relative
change), the particles' mass-mean height (change, in dr: M g times it is the potential-energy
gain), the number of particles in the top band (the highest dr of the still column) against the
start, the kinetic energy (J/m) and the energy budget's change over its scale (the stability
matrix's measure: analysis.bounds.energy_budget_fraction, bound +0.05). At the end, per initial row (0 = bottom): mean vertical
displacement (dr) and mean rho/rho0 - 1. Nothing is asserted.

A lift of the mass-mean height with the probe level and the volume unchanged means the particles'
positions no longer follow their volumes m/rho: the band at the surface packs tighter.

    NUMBA_NUM_THREADS=1 python studies/still_water_lift.py [--resolution 10] [--duration 50] \
        [--numerics '{"surface_shifting": "none"}']

Measured (2026-12-15, one thread beside a two-thread run on the shared 2-core box, solver of
2ba41ee), 50 s: N = 10 (42 s wall): lift +0.018 dr, top band 29 -> 38 particles, probe level -0.009
dr, volume -7.6e-5; N = 20 (275 s wall): +0.015 dr, 57 -> 75, +0.016 dr, -3.4e-5, middle rows
displaced up to 2.8 dr. At N = 10: les false +0.017 dr, shifting_clip 0.05 +0.013 dr,
surface_shifting none +0.0085 dr, vicinity_shifting tangential +0.078 dr (top band 29 -> 51),
quasi_lagrangian false +0.007 dr (volume +0.19 %), density_diffusion molteni: the column comes apart
(+2.4 dr, volume -0.56 %).
2026-12-15 (solver of 05da24e, beside a two-thread run), 300 s at N = 10: shifting
sun2019_balanced lift +0.043 dr, energy budget +0.439 (the reference: +0.080 dr, +0.82).
2026-12-16 (solver of 962f39d, beside two N = 40 runs), N = 10, shifting sun2019_flow: 50 s lift
-0.0003 dr, top band 29 -> 29, budget -0.002; 100 s (411 s wall) -0.0027 dr, 29 -> 29, -0.027.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from campaign.cli.options import json_object
from campaign.analysis.bounds import energy_budget_fraction
from campaign.fidelity.stability import CASES, SAMPLES_PER_PERIOD
from campaign.sph import Simulation, SPHSettings

REPORT_TIMES = (1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 50.0, 100.0, 200.0, 300.0)
"""Simulated times (s) at which a line is printed (those up to --duration, plus --duration)."""


def _state_line(sim: Simulation, start: dict, level0: float, dr: float, top_count0: int, top_edge: float) -> str:
    """One progress line: level, volume, lift, top-band count, kinetic energy at the simulation's time."""
    _, eta = sim.series()
    d = sim.diagnostics()
    p = sim.particles()
    mass = p["mass"]
    level = float(np.mean(eta[:, -1])) * sim.model.length
    lift = float(np.sum(mass * (p["y"] - start["y"])) / np.sum(mass)) / dr
    top = int(np.count_nonzero(p["y"] >= top_edge))
    budget = energy_budget_fraction(d, float(np.sum(mass)), sim.scene.gravity, dr)
    return (f"t = {sim.time:6.1f} s: probe level {(level - level0) / dr:+.4f} dr, "
            f"volume {d['volume'][-1] / d['volume'][0] - 1:+.2e}, mass-mean lift {lift:+.4f} dr, "
            f"top band {top_count0} -> {top}, kinetic energy {d['kinetic_energy'][-1]:.2e} J/m, "
            f"energy budget {budget:+.3f} of its scale")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, default=10, help="N = h/dr (default 10)")
    p.add_argument("--duration", type=float, default=50.0, help="simulated seconds (default 50)")
    p.add_argument("--numerics", type=json_object, default="{}",
                   help="JSON object of SPH settings over the reference preset")
    args = p.parse_args()
    case = CASES["still-300s"]
    overrides = args.numerics
    settings = SPHSettings.preset("reference", resolution=args.resolution, **overrides)
    scene = case.scene()
    sim = Simulation(scene, settings, scene.sway.period / SAMPLES_PER_PERIOD)
    dr = sim.model.dr
    start = sim.particles()
    _, eta = sim.series()
    level0 = float(np.mean(eta[:, 0])) * sim.model.length
    top_edge = scene.tank.fill_depth - dr
    top_count0 = int(np.count_nonzero(start["y"] >= top_edge))
    print(f"still water, N = {args.resolution}, {sim.n_fluid} fluid particles, dr = {dr:.4g} m, "
          f"overrides {overrides or 'none'}", flush=True)
    wall0 = time.perf_counter()
    for t in sorted({t for t in REPORT_TIMES if t < args.duration} | {args.duration}):
        sim.advance(t)
        print(_state_line(sim, start, level0, dr, top_count0, top_edge)
              + f" ({time.perf_counter() - wall0:.0f} s wall)", flush=True)
    end = sim.particles()
    row = np.round(start["y"] / dr - 0.5).astype(int)
    rows = range(int(row.max()) + 1)
    print("per initial row, mean dy (dr):",
          " ".join(f"{k}:{np.mean(end['y'][row == k] - start['y'][row == k]) / dr:+.3f}" for k in rows))
    print("per initial row, mean rho/rho0 - 1 (x1e3):",
          " ".join(f"{k}:{(np.mean(end['rho'][row == k]) / settings.density - 1) * 1e3:+.2f}" for k in rows))


if __name__ == "__main__":
    main()
