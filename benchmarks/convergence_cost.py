"""What a campaign's SPH runs cost here, before running them (prints, asserts nothing).

For every distinct SPH setting (numerics + resolution N) of the campaign config the solver takes
``--warmup`` untimed steps (compile, first neighbour build) and ``--steps`` timed ones on that
region's first scene, from rest; the wall seconds per simulated second it measures, times each
run's simulated duration (periods x T), give the region's estimated wall time on one core of
this machine. The early steps of a run from rest have the same c0-limited time step as the rest
of the run, so the estimate holds while the flow stays below the velocity scale; a violent run
that shortens its step costs more. Theory runs (seconds) are not estimated.

    python benchmarks/convergence_cost.py [config/convergence.yaml] [--steps 20]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import yaml

from campaign.config import build_run_config
from campaign.grid import expand_runs


def _defaults(config: dict) -> dict:
    """The schema defaults expand_runs relies on (periods, transient)."""
    return {"periods": 100, "transient_periods": 80, "scene": {}, **config}


def _wall_per_sim_second(spec, steps: int, warmup: int) -> tuple[float, int]:
    from campaign.sph.solver import Simulation

    values = {"model": "sph", "amplitude": float(spec.amplitude), "period_ratio": float(spec.period_ratio),
              **spec.options}
    run = build_run_config(values, spec.numerics)
    sim = Simulation(run.scene, run.settings, run.output_interval)
    for _ in range(warmup):
        sim.step()
    t0 = sim.time
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    return (time.perf_counter() - start) / (sim.time - t0), int(sim.n_fluid)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("config", nargs="?", type=Path, default=Path("config/convergence.yaml"))
    p.add_argument("--steps", type=int, default=20)
    p.add_argument("--warmup", type=int, default=3)
    args = p.parse_args()
    config = _defaults(yaml.safe_load(args.config.read_text()))
    specs = [s for s in expand_runs(config) if s.model == "sph"]
    measured: dict[str, tuple[float, int]] = {}
    regions: dict[str, list[float]] = {}
    for s in specs:
        key = json.dumps({"numerics": s.numerics, "resolution": s.options.get("resolution")}, sort_keys=True)
        if key not in measured:
            measured[key] = _wall_per_sim_second(s, args.steps, args.warmup)
            print(f"measured {key}: {measured[key][0]:.3g} wall-s per simulated s, {measured[key][1]} fluid particles",
                  flush=True)
        regions.setdefault(s.region, []).append(float(s.options["periods"]) * s.period * measured[key][0])
    total = 0.0
    print(f"{'region':>14} {'runs':>4} {'wall h (1 core)':>16}")
    for name, walls in regions.items():
        total += sum(walls)
        print(f"{name:>14} {len(walls):>4} {sum(walls) / 3600:>16.2f}")
    print(f"total SPH: {len(specs)} runs, {total / 3600:.1f} h on one core ({total / 7200:.1f} h on two)")


if __name__ == "__main__":
    main()
