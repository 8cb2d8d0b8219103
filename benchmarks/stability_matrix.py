"""Stability at the extremes (issue 7): each SPH case runs stably or stops with a named reason.

Prints one line per case (nothing is asserted): the outcome ("stable" or the SolverDivergence
reason with its time, step and particle), the wall time, the fluid particle count at the start
and the end, the largest density deviation |rho/rho0 - 1|, the volume drift (last sample of the
``volume`` diagnostic over the first), the energy budget E_k + E_p + E_c - W_frame at the end
relative to its start-up scale (the largest E_k + E_c reached: what numerical dissipation removed)
and, for still water, the drift of the mean probe level in units of dr. Cases (``--resolution``,
default the coarsest N = 10, ``--periods`` forcing periods each):

A/L = 0.05 at T = T1 exactly; A/L = 0.03 at T/T1 = 0.5 and 1.6; fill depths 0.1 L and 0.6 L
(A/L = 0.01, T = T1); c0 at the weakly compressible limit (sound_speed_factor 10, the default)
and below it (3); the acoustic CFL at its limit (0.6, the reference) and beyond (1.5); water
reaching the roof (tank height 0.45 m, A/L = 0.05 at T1); still water for ``--long`` simulated
seconds (300 s is the reference record; ~5 minutes of one core at N = 10).

    python benchmarks/stability_matrix.py [--resolution 10] [--periods 8] [--long 0] [--only NAME] [--max-wall 120]

Measured here (N = 10, 3 periods, 2-core shared box, solver of 5bcecfb): A/L = 0.05 at T1,
A/L = 0.03 at T/T1 = 0.5 and c0 at 3 sqrt(g h) stop at t = 0.83 s, 0.13 s and 0.14 s with
"time step below 0.05 h/c0 (limited by the viscous bound)" (with LES off as well, before
5bcecfb); A/L = 0.03 at 1.6 ran stably (40 s wall for 6.1 s, 290 particles kept, density
deviation 0.9%, volume drift 2e-4, before 5bcecfb); the fill-depth-0.1 case used > 6 minutes
of wall time without finishing 3 periods (before --max-wall existed).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from campaign.errors import SolverDivergence
from campaign.scene import Scene, Tank
from campaign.sph.settings import SPHSettings
from campaign.sph.solver import Simulation

CASES = {
    "A0.05-T1": (dict(amplitude=0.05, period_ratio=1.0), {}),
    "A0.03-T0.5": (dict(amplitude=0.03, period_ratio=0.5), {}),
    "A0.03-T1.6": (dict(amplitude=0.03, period_ratio=1.6), {}),
    "fill0.1": (dict(amplitude=0.01, period_ratio=1.0, tank=Tank(fill_depth=0.1)), {}),
    "fill0.6": (dict(amplitude=0.01, period_ratio=1.0, tank=Tank(fill_depth=0.6)), {}),
    "c0-factor10": (dict(amplitude=0.03, period_ratio=1.0), {"sound_speed_factor": 10.0}),
    "c0-factor3": (dict(amplitude=0.03, period_ratio=1.0), {"sound_speed_factor": 3.0}),
    "cfl0.6": (dict(amplitude=0.03, period_ratio=1.0), {"cfl_acoustic": 0.6}),
    "cfl1.5": (dict(amplitude=0.03, period_ratio=1.0), {"cfl_acoustic": 1.5}),
    "roof": (dict(amplitude=0.05, period_ratio=1.0, tank=Tank(height=0.45)), {}),
}


class _WallLimit(Exception):
    """The case used up its wall-clock allowance (not a solver failure)."""


def _run(name: str, scene: Scene, settings: SPHSettings, duration: float, max_wall: float) -> None:
    sim = Simulation(scene, settings, scene.sway.period / 50)
    n0 = sim.n_fluid
    start = time.perf_counter()
    outcome = "stable"

    def watch(_sim):
        if time.perf_counter() - start > max_wall:
            raise _WallLimit

    try:
        sim.advance(duration, progress=watch)
    except SolverDivergence as exc:
        outcome = f"STOPPED: {exc.reason} at t = {exc.time:.4g} s, step {exc.step}, particle {exc.particle}"
    except _WallLimit:
        outcome = f"stable so far (wall limit {max_wall:g} s reached)"
    wall = time.perf_counter() - start
    d = {k: np.asarray(v) for k, v in sim.diagnostics().items()}
    budget = d["kinetic_energy"] + d["potential_energy"] + d["compressible_energy"] - d["frame_work"]
    scale = float(np.max(d["kinetic_energy"] + d["compressible_energy"])) if d["time"].size else np.nan
    drift = (budget[-1] - budget[0]) / scale if d["time"].size and scale > 0 else np.nan
    volume = d["volume"][-1] / d["volume"][0] - 1 if d["time"].size else np.nan
    line = (f"{name:>12}: {outcome}; {wall:.0f} s wall for {sim.time:.3g} s; particles {n0} -> {sim.n_fluid}; "
            f"max |rho/rho0-1| {np.max(d['max_density_deviation']) if d['time'].size else np.nan:.3g}; "
            f"volume drift {volume:.2e}; energy budget change / max(E_k + E_c) {drift:.3g}")
    if scene.sway.amplitude_ratio == 0.0:
        t, eta = sim.series()
        dr = scene.tank.fill_depth / settings.resolution
        level = eta.mean(axis=0) * scene.tank.length
        line += f"; mean level drift {(level[-1] - level[0]) / dr:.3g} dr"
    print(line, flush=True)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, default=10)
    p.add_argument("--periods", type=float, default=8.0)
    p.add_argument("--long", type=float, default=0.0, help="simulated seconds of the still-water case (0: skip)")
    p.add_argument("--only", action="append", choices=sorted(CASES), help="run only these cases")
    p.add_argument("--max-wall", type=float, default=120.0, help="wall seconds allowed per case (default 120)")
    args = p.parse_args()
    for name, (scene_kw, overrides) in CASES.items():
        if args.only and name not in args.only:
            continue
        scene = Scene.from_ratios(**scene_kw)
        settings = SPHSettings.preset("reference", resolution=args.resolution, **overrides)
        _run(name, scene, settings, args.periods * scene.sway.period, args.max_wall)
    if args.long > 0:
        scene = Scene.from_ratios(0.0, 1.0)
        _run("still-water", scene, SPHSettings.preset("reference", resolution=args.resolution), args.long,
             args.max_wall)


if __name__ == "__main__":
    main()
