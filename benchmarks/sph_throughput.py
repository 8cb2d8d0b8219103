"""SPH throughput on the seed scene (A/L = 0.01, T = 1.044 T1): prints figures, asserts nothing.

For each configuration (settings preset x resolution N x numba threads) the solver first takes a
few warm-up steps (numba compile time and the first neighbour build are excluded), then a fixed
number of steps is timed. Printed per configuration: fluid and ghost particles, neighbours per
particle (within the support, ghosts included), RHS evaluations per step, particle-steps per
second (fluid particles x steps / wall s), pair interactions per second, wall seconds per
simulated second, bytes per particle (the arrays a step holds) and the process CPU seconds per
wall second (below the thread count when the machine is shared: the figures are then pessimistic). ``--json`` prints one JSON
object per line instead. ``--side-by-side`` also runs two one-thread processes at once and reports
their combined throughput against one run (how a campaign uses two cores). ``--variant JSON``
(repeatable) measures settings over the preset, such as a shifting law, against the first variant
(default ``{}``, the preset itself): with ``--repeat K`` the variants run alternately K times in this
one invocation, and a summary line per variant gives the median particle-steps/s and its ratio to
the first variant's median (a noisy shared host moves both alike). The variant key
``"energy_budget": false`` is not a setting: it runs the solver without the term-resolved energy
budget (sph.budget, on by default), so ``--variant '{}' --variant '{"energy_budget": false}'``
measures the budget's cost.

    python benchmarks/sph_throughput.py
    python benchmarks/sph_throughput.py --settings reference --resolution 40 --threads 1 --steps 200 --json
    python benchmarks/sph_throughput.py --settings reference --resolution 40 --threads 1 --spinup 1 \
        --variant '{}' --variant '{"shifting": "sun2019_flow"}' --repeat 5

Measured on the 2-core box when it was quiet (20:27 UTC, load < 1, cpu/wall 1.0; one run of 100
steps from rest per line, solver of 5bcecfb): N = 40, 4,560 fluid + 808 ghost particles, 43.5
neighbours per particle. Reference (RK4): 152,000 particle-steps/s on one thread, 29.4 wall-s per
simulated second at the acoustic dt 1.0e-3 s; two threads 281,000 (1.85x), two one-thread runs
side by side 2.00x. Fast (Verlet): 484,000 particle-steps/s, 13.6 wall-s/sim-s at dt 7.0e-4 s; two
threads 888,000 (1.84x), side by side 1.97x. Under load (other sessions, cpu/wall ~0.5) the same
figures halve. In motion, before the reference preset capped the dynamic density diffusion
(c_delta_cap, c90c0c1), its dt was set by the diffusion bound (nu_delta = (6 R)^2 |D|): after
--spinup 2 of the seed scene 3.3e-4 s (~100 wall-s/sim-s on a free core). With the cap it stays
acoustic: 16 periods of the seed scene at N = 40 averaged dt = 9.8e-4 s (the convergence study's
n40 run), i.e. ~31 wall-s/sim-s at the figure above; fast stays acoustic.
N = 80 (18,320 particles): 145,000 (reference) and 467,000 (fast) particle-steps/s, but that
"one-thread" run used 1.8 CPUs, so take it as two threads. About 780 bytes per particle
(reference): N = 200 (114,000 particles) holds ~90 MB. That estimate counted 9 arrays per kept Rates;
it now counts Rates' own fields (11 since the mass flux's dm), 64 bytes per particle more for RK4.
2026-12-16, 20:00 UTC, the same box at cpu/wall 0.99 (`--settings reference --resolution 40
--threads 1 --steps 200`, solvers of f10b0c3 and c475b6a alternated in one shell, three and three
runs): 33,800 / 36,500 / 34,400 against 39,800 / 36,900 / 33,300 particle-steps/s (medians 34,400
and 36,900, ~130 wall-s per simulated second): no regression between them, but a host 2.5-4 times
slower than the figures above, though the process had its CPU; costs quoted in wall or CPU seconds
hold for the host and hour they were measured on.
2026-12-17, 02:15 UTC, cpu/wall 0.99-1.00, another one-thread run beside it (`--settings reference
--resolution 40 --threads 1 --steps 100 --variant '{}' --variant '{"shifting": "sun2019_flow"}'
--variant '{"shifting": "sun2019_balanced"}' --variant '{"mass_flux": true}' --repeat 3`, from
rest, solver of 7b56d3f): medians 43,400 (reference law), 47,800 (flow law, 1.10x), 44,000
(balanced, 1.01x) and 46,800 (mass flux, 1.08x) particle-steps/s, each variant's three runs
spreading +-10 % (39,800-46,600 for the reference): the laws and the mass flux cost the same within
the host's noise, as expected of one O(n) pass or one more sum per pair.
2026-12-22, 08:50-09:00 UTC, the box otherwise idle (load < 1.3), solver of d1f92b5 plus the frame
work's np.sum (`--settings reference --resolution 40 --resolution 80 --threads 1 --threads 2 --steps 40
--repeat 3`, and `--resolution 80 --threads 2 --threads 1 --steps 40 --repeat 3`): N = 40, one thread
92,400 and two threads 162,100 particle-steps/s (medians, 1.75x; a single pair of runs 1.89x, two
one-thread runs side by side 1.99x); N = 80, 89,500 and 156,000 (1.74x; runs of 115,000 to 163,000).
Before the frame work's BLAS dot was replaced, N = 80 on two threads read 1.28-1.32x and the
one-thread run used 1.5 CPUs: OpenBLAS starts its own threads for a dot of 18,000 numbers, and
their busy-waiting competed with numba's; OPENBLAS_NUM_THREADS=1 gave 1.85x with the old code.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time

import numpy as np

from campaign.cli.options import json_object


def measure(settings_name: str, resolution: int, threads: int, steps: int, warmup: int, spinup: float = 0.0,
            variant: dict | None = None) -> dict:
    """One timed configuration: ``variant`` (SPHSettings fields) over the preset ``settings_name``."""
    import numba

    from campaign.scene import Scene
    from campaign.sph import Simulation, SPHSettings
    from campaign.sph.integrators import INTEGRATORS

    numba.set_num_threads(threads)
    scene = Scene.from_ratios(0.01, 1.044)
    fields_over_preset = dict(variant or {})
    budget = bool(fields_over_preset.pop("energy_budget", True))
    settings = SPHSettings.preset(settings_name, resolution=resolution, **fields_over_preset)
    sim = Simulation(scene, settings, output_interval=scene.sway.period / 100.0, energy_budget=budget)
    for _ in range(warmup):
        sim.step()
    if spinup > 0:
        sim.advance(spinup)
    t0, steps0, evals0 = sim.time, sim.steps, sim.evaluations
    start = time.perf_counter()
    cpu0 = time.process_time()
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu0
    nl = sim._system.nlist
    x, y = sim.particles()["x"], sim.particles()["y"]
    from campaign.sph.neighbours import points_with_ghosts

    X, Y = points_with_ghosts(x, y, nl.parent, nl.mx, nl.my, nl.length, nl.height)
    counts = np.diff(nl.start)
    owner = np.repeat(np.arange(x.size), counts)
    within = (X[nl.nbr] - X[owner]) ** 2 + (Y[nl.nbr] - Y[owner]) ** 2 < sim.model.support**2
    neighbours = within.sum() / x.size
    n, ng = sim.n_fluid, nl.n_ghosts
    evals = (sim.evaluations - evals0) / steps
    kept_rates = 4 if settings.integrator == "rk4" else 2
    held = (
        6 * 8 * n  # state and mass
        + 15 * 8 * (n + ng)  # fluid-then-ghost work arrays of one evaluation
        + kept_rates * sum(a.nbytes for a in sim._system.last_rates.as_dict().values())  # rates the integrator keeps
        + 5 * 8 * n  # stage state
        + nl.nbr.nbytes + nl.start.nbytes + nl.parent.nbytes + 2 * ng + 2 * 8 * n  # lists, built positions
    )
    return {
        "settings": settings_name,
        "variant": json.dumps(variant or {}, sort_keys=True),
        "resolution": resolution,
        "threads": threads,
        "integrator": settings.integrator,
        "fluid_particles": n,
        "ghost_particles": ng,
        "neighbours_per_particle": round(float(neighbours), 2),
        "rhs_evaluations_per_step": evals,
        "steps": steps,
        "mean_dt": (sim.time - t0) / (sim.steps - steps0),
        "wall_s": wall,
        "particle_steps_per_s": n * steps / wall,
        "pair_interactions_per_s": n * neighbours * evals * steps / wall,
        "wall_s_per_sim_s": wall / (sim.time - t0),
        "bytes_per_particle": held / n,
        "cpu_s_per_wall_s": cpu / wall,
        "particle_steps_per_cpu_s": n * steps / cpu,
        "spinup_s": spinup,
        "dt_limited_by": sim._system.bound.limiting,
        "evaluations_per_step_nominal": INTEGRATORS[settings.integrator].evaluations_per_step,
    }


def _worker(args, queue):
    queue.put(measure(*args))


def side_by_side(settings_name: str, resolution: int, steps: int, warmup: int, spinup: float) -> dict:
    """Two one-thread runs at once: combined particle-steps/s over one run alone."""
    ctx = mp.get_context("spawn")
    alone = measure(settings_name, resolution, 1, steps, warmup, spinup)
    queue = ctx.Queue()
    procs = [ctx.Process(target=_worker, args=((settings_name, resolution, 1, steps, warmup, spinup), queue))
             for _ in range(2)]
    for p in procs:
        p.start()
    results = [queue.get() for _ in procs]
    for p in procs:
        p.join()
    combined = sum(r["particle_steps_per_s"] for r in results)
    return {"settings": settings_name, "resolution": resolution, "threads": "2x1",
            "fluid_particles": alone["fluid_particles"], "particle_steps_per_s": combined,
            "speedup_over_one_run": combined / alone["particle_steps_per_s"],
            "pair_interactions_per_s": sum(r["pair_interactions_per_s"] for r in results),
            "wall_s_per_sim_s": float(np.mean([r["wall_s_per_sim_s"] for r in results]))}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", choices=["reference", "fast"], action="append",
                        help="preset (repeatable; default both)")
    parser.add_argument("--resolution", type=int, action="append", help="N = h/dr (repeatable; default 20 40 80)")
    parser.add_argument("--threads", type=int, action="append", help="numba threads (repeatable; default 1 2)")
    parser.add_argument("--steps", type=int, default=100, help="timed steps per configuration (default 100)")
    parser.add_argument("--warmup", type=int, default=3, help="untimed steps first (compile, first build)")
    parser.add_argument("--spinup", type=float, default=0.0,
                        help="simulated seconds before timing (the time step of a sloshing tank, not of one at rest)")
    parser.add_argument("--side-by-side", action="store_true", help="also two one-thread runs at once")
    parser.add_argument("--variant", type=json_object, action="append",
                        help="JSON object of SPH settings over the preset (repeatable; the first is the baseline)")
    parser.add_argument("--repeat", type=int, default=1, help="alternating runs of the variants (default 1)")
    parser.add_argument("--json", action="store_true", help="one JSON object per line")
    args = parser.parse_args(argv)
    if args.steps < 1 or args.warmup < 1 or args.repeat < 1:
        parser.error("--steps, --warmup and --repeat must be >= 1")
    variants = args.variant or [{}]
    for name in args.settings or ["reference", "fast"]:
        for n in args.resolution or [20, 40, 80]:
            for t in args.threads or [1, 2]:
                runs = {i: [] for i in range(len(variants))}
                for _ in range(args.repeat):
                    for i, variant in enumerate(variants):
                        row = measure(name, n, t, args.steps, args.warmup, args.spinup, variant)
                        runs[i].append(row["particle_steps_per_s"])
                        _print(row, name, n, args.json)
                if len(variants) > 1 or args.repeat > 1:
                    _summary(variants, runs, name, n, t, args.json)
            if args.side_by_side:
                _print(side_by_side(name, n, args.steps, args.warmup, args.spinup), name, n, args.json)
    return 0


def _summary(variants: list[dict], runs: dict[int, list[float]], name: str, n: int, threads: int, as_json: bool) -> None:
    """Median particle-steps/s of each variant and its ratio to the first variant's median."""
    base = float(np.median(runs[0]))
    for i, variant in enumerate(variants):
        median = float(np.median(runs[i]))
        row = {"summary": True, "settings": name, "resolution": n, "threads": threads,
               "variant": json.dumps(variant, sort_keys=True), "runs": len(runs[i]),
               "median_particle_steps_per_s": median, "ratio_to_first": median / base}
        if as_json:
            print(json.dumps(row), flush=True)
        else:
            print(f"{name:9s} N={n:3d} threads={threads} variant {row['variant']}: median of {row['runs']} "
                  f"{median:9.0f} particle-steps/s = {row['ratio_to_first']:.3f}x the first variant", flush=True)


def _print(row: dict, name: str, n: int, as_json: bool) -> None:
    """One measured configuration as a line of text (or JSON)."""
    if as_json:
        print(json.dumps(row), flush=True)
    elif "speedup_over_one_run" in row:
        print(f"{name:9s} N={n:3d} 2 one-thread runs side by side: {row['particle_steps_per_s']:10.0f} "
              f"particle-steps/s together = {row['speedup_over_one_run']:.2f}x one run", flush=True)
    else:
        print(f"{name:9s} N={n:3d} threads={row['threads']} variant {row['variant']} fluid={row['fluid_particles']:6d} "
              f"ghosts={row['ghost_particles']:5d} nb/particle={row['neighbours_per_particle']:5.1f} "
              f"evals/step={row['rhs_evaluations_per_step']:.0f} dt={row['mean_dt']:.2e} s ({row['dt_limited_by']}) "
              f"particle-steps/s={row['particle_steps_per_s']:9.0f} pairs/s={row['pair_interactions_per_s']:.3g} "
              f"wall-s/sim-s={row['wall_s_per_sim_s']:7.1f} bytes/particle={row['bytes_per_particle']:.0f} "
              f"cpu/wall={row['cpu_s_per_wall_s']:.2f} particle-steps/cpu-s={row['particle_steps_per_cpu_s']:.0f}",
              flush=True)


if __name__ == "__main__":
    sys.exit(main())
