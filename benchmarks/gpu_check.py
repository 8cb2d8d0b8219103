"""The CUDA backend on a GPU in one go (docs/solver.md 15): equivalence with the CPU, throughput,
and the resonant scene. Prints a table and writes it with the results to one folder.

Parts (``--parts``, all by default):

- ``equivalence``: the cases of ``CASES`` (both presets, and each with other switches) at
  N = ``--eq-resolution`` for ``--eq-steps`` steps on the CPU and on the device; the largest
  difference of the particles (x, y, u, v, rho, m), the probes and the diagnostics, each over its
  scale (``SCALES``), against ``TOLERANCE``. The exit status is 1 when a case exceeds it.
- ``throughput``: particle-steps per second of the reference preset at each N of
  ``--resolutions`` on the device and on the CPU cores of the same machine (numba, every core),
  after warm-up steps (compilation and the first build excluded), and their ratio; the device also
  with the build kernels gated on the host (``_throughput``), to choose between the two.
- ``resonant``: the seed scene A/L = 0.01, T/T1 = 1.044, reference preset, on the device: N = 80
  for 16 periods, then N = 160 for what is left of ``--budget`` (wall seconds of the whole check),
  each checkpointed to ``resonant_n<N>_state.npz`` and continued from it by ``--resume``. Per run: the
  per-period maxima of eta at every probe and the diagnostics, in ``resonant_n<N>.npz``.

Only numpy, scipy and numba (+ numba-cuda) are needed: no netCDF, no YAML; the files are .npz,
.json and .txt. ``--smoke`` shrinks everything to N = 6 and a few steps, for the simulator
(NUMBA_ENABLE_CUDASIM=1) on a machine without a GPU.

    bash benchmarks/gpu_check.sh                         # on the GPU machine, OUT=folder optional
    NUMBA_ENABLE_CUDASIM=1 python benchmarks/gpu_check.py --smoke --out /tmp/gpu-smoke
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

TOLERANCE = 1e-9
"""Largest allowed difference between the backends, in units of each quantity's scale. The two run
the same operations on the same neighbours in the same order (the device's cell lists reproduce
the CPU's candidate order); what differs is the order of the device's block sums (the balanced
shifting law's net, the frame work), fused multiply-adds and the device's exp. Those are relative
differences of 1e-16 per operation that grow with the steps; over tens of steps they stay below
1e-12, so 1e-9 leaves three orders of margin while any wrong term shows at 1e-6 or above. Under
the simulator the difference is 0 (it runs the kernels' Python with the CPU's libm)."""

CASES = {
    "reference": ("reference", {}),
    "fast": ("fast", {}),
    "reference-switches": ("reference", {
        "density_diffusion": "molteni", "shifting": "sun2019_balanced", "mass_flux": True,
        "tensile_correction": True, "artificial_viscosity": 0.02, "vicinity_shifting": "tangential",
        "les_wall_strain": "free_slip", "les_wall_stress": "laminar", "startup": "lab_rest", "neighbour_skin": 0.0,
        "sort_interval": 3,
    }),
    "fast-switches": ("fast", {
        "shifting": "sun2019_flow", "les": True, "van_driest": True, "density_diffusion": "none",
        "surface_shifting": "none", "vicinity_shifting": "full", "probe_method": "threshold",
        "wall_crossing": "stop", "c_delta_cap": 0.0, "sort_interval": 4,
    }),
}
"""Equivalence cases: (preset, overrides). Between them every switch of sweeps.evaluate takes
each of its values (diffusion none/molteni/antuono/les, LES on/off with either wall strain, van
Driest, either eddy stress at the walls, the four shifting laws but none, the band and vicinity
rules, the mass flux, the tensile switch, artificial viscosity), both integrators, both probe
methods, a rebuild at every evaluation (skin 0) and re-sorting in the middle of the run; the energy
budget (sph.budget, on by default) is among the compared diagnostics."""


def _scene():
    """The seed scene: A/L = 0.01, T/T1 = 1.044 (the resonant one)."""
    from campaign.scene import Scene

    return Scene.from_ratios(0.01, 1.044)


def _settings(preset: str, resolution: int, backend: str, **overrides):
    """SPHSettings of ``preset`` at N = ``resolution`` on ``backend``."""
    from campaign.sph import SPHSettings

    return SPHSettings.preset(preset, resolution=resolution, backend=backend, **overrides)


def _run(preset: str, overrides: dict, resolution: int, steps: int, backend: str):
    """A Simulation of ``steps`` steps of the seed scene; returns (particles, series, diagnostics, sim)."""
    from campaign.sph import Simulation

    scene = _scene()
    sim = Simulation(scene, _settings(preset, resolution, backend, **overrides), scene.sway.period / 100.0)
    for _ in range(steps):
        sim.step()
    return sim.particles(), sim.series(), sim.diagnostics(), sim


def scales(sim) -> dict[str, float]:
    """The scale of each compared quantity: the tank length for positions, sqrt(g h) for
    velocities, rho0, the largest initial mass, h/L for eta."""
    m = sim.model
    return {"x": m.length, "y": m.length, "u": math.sqrt(m.gravity * m.fill_depth),
            "v": math.sqrt(m.gravity * m.fill_depth), "rho": sim.settings.density,
            "mass": float(np.max(sim._initial_mass)), "eta": m.fill_depth / m.length}


def compare(a, b) -> dict[str, float]:
    """Largest differences of two runs' particles, probes and diagnostics over their scales (a
    diagnostic's: its largest value; the energy budget's terms: the largest of them)."""
    pa, (ta, ea), da, sim = a
    pb, (tb, eb), db, _ = b
    sc = scales(sim)
    out = {k: float(np.max(np.abs(pa[k] - pb[k]))) / sc[k] for k in ("x", "y", "u", "v", "rho", "mass")}
    out["eta"] = float(np.max(np.abs(ea - eb))) / sc["eta"] if ea.shape == eb.shape else math.inf
    out["time"] = float(np.max(np.abs(ta - tb))) if ta.shape == tb.shape else math.inf
    worst = 0.0
    budget = [k for k in da if k.startswith("energy_")] + ["kinetic_energy", "frame_work"]
    energy_scale = max(float(np.nanmax(np.abs(np.asarray(da[k], float)), initial=0.0)) for k in budget)
    for key in da:
        x, y = np.asarray(da[key], float), np.asarray(db[key], float)
        if x.shape != y.shape or not np.array_equal(np.isnan(x), np.isnan(y)):
            worst = math.inf
            continue
        ok = ~np.isnan(x)
        if ok.any():
            # a budget term is compared with the largest of them (the pressure term is round-off
            # itself), any other diagnostic with its own largest value
            scale = energy_scale if key.startswith("energy_") else float(np.max(np.abs(x[ok])))
            worst = max(worst, float(np.max(np.abs(x[ok] - y[ok]))) / max(scale, 1e-300))
    out["diagnostics"] = worst
    return out


def equivalence(resolution: int, steps: int, cases) -> list[dict]:
    """One row per case: the CPU and the device run side by side, their differences (``compare``)."""
    rows = []
    for name in cases:
        preset, overrides = CASES[name]
        t0 = time.perf_counter()
        cpu = _run(preset, overrides, resolution, steps, "cpu")
        dev = _run(preset, overrides, resolution, steps, "cuda")
        diff = compare(cpu, dev)
        worst = max(diff.values())
        rows.append({"case": name, "resolution": resolution, "steps": steps, "simulated_time": cpu[3].time,
                     **diff, "worst": worst, "ok": worst <= TOLERANCE, "wall": time.perf_counter() - t0,
                     "device": dev[3].device})
    return rows


def _throughput(backend: str, resolution: int, warmup: int, steps: int, gate_on_host: bool = False) -> dict:
    """Particle-steps per second of the reference preset on ``backend`` after ``warmup`` steps;
    ``gate_on_host``: the host reads the device's rebuild flag at every evaluation and launches the
    build kernels only when it is set (a round trip per evaluation against eight launches that
    return at once: which is faster depends on the launch overhead)."""
    from campaign.sph import Simulation

    scene = _scene()
    sim = Simulation(scene, _settings("reference", resolution, backend), scene.sway.period / 100.0)
    if sim._device is not None:
        sim._device.gate_on_host = gate_on_host
    for _ in range(warmup):
        sim.step()
    _drain(backend)
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step()
    _drain(backend)
    wall = time.perf_counter() - t0
    return {"particles": sim.n_fluid, "steps": steps, "wall": wall, "particle_steps_per_s": sim.n_fluid * steps / wall,
            "device": sim.device}


def _drain(backend: str) -> None:
    """Wait for the device's queued kernels (a time taken after it covers them)."""
    if backend == "cuda":
        from numba import cuda

        cuda.synchronize()


def throughput(resolutions, warmup: int, device_steps: int, cpu_steps: int) -> list[dict]:
    """One row per N: the device against every CPU core of this machine (numba threads)."""
    import numba

    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    rows = []
    for n in resolutions:
        dev = _throughput("cuda", n, warmup, device_steps)
        gated = _throughput("cuda", n, warmup, device_steps, gate_on_host=True)
        cpu = _throughput("cpu", n, warmup, cpu_steps)
        rows.append({"resolution": n, "particles": dev["particles"], "device": dev["device"],
                     "device_particle_steps_per_s": dev["particle_steps_per_s"],
                     "device_gated_particle_steps_per_s": gated["particle_steps_per_s"],
                     "cpu_particle_steps_per_s": cpu["particle_steps_per_s"], "cpu_threads": numba.get_num_threads(),
                     "ratio": dev["particle_steps_per_s"] / cpu["particle_steps_per_s"],
                     "device_wall": dev["wall"], "cpu_wall": cpu["wall"]})
    return rows


def _save_state(path: Path, state: dict) -> None:
    """Simulation.get_state() to .npz, atomically (a killed check leaves the previous one)."""
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, **{k: np.asarray(v) for k, v in state.items()})
    os.replace(tmp, path)


def _load_state(path: Path) -> dict:
    """The state _save_state wrote, scalars back as Python numbers."""
    with np.load(path) as data:
        return {k: (data[k].item() if data[k].ndim == 0 else data[k]) for k in data.files}


def resonant(resolution: int, periods: float, wall_budget: float, out: Path, resume: bool, tag: str) -> dict:
    """The seed scene at ``resolution`` on the device for ``periods`` periods or until
    ``wall_budget`` s have passed (then checkpointed to be continued with --resume)."""
    from campaign.analysis.maxima import per_period_maxima
    from campaign.sph import Simulation

    scene = _scene()
    period = scene.sway.period
    settings = _settings("reference", resolution, "cuda")
    state_path = out / f"resonant_{tag}_state.npz"
    if resume and state_path.exists():
        sim = Simulation.from_state(scene, settings, period / 100.0, _load_state(state_path))
    else:
        sim = Simulation(scene, settings, period / 100.0)
    start_time, start_steps = sim.time, sim.steps
    t0 = time.perf_counter()
    t_end = periods * period
    chunk = period / 4.0
    while sim.time < t_end - 1e-12 and time.perf_counter() - t0 < wall_budget:
        sim.advance(min(t_end, sim.time + chunk))
    wall = time.perf_counter() - t0
    _save_state(state_path, sim.get_state())
    t, eta = sim.series()
    edges = np.searchsorted(t, np.arange(int(t[-1] / period + 1e-9) + 1) * period - 1e-9)
    maxima = np.stack([per_period_maxima(eta[k], edges) for k in range(eta.shape[0])]) \
        if edges.size > 1 else np.empty((eta.shape[0], 0))
    p5 = int(np.argmin(np.abs(scene.probe_positions - 0.05)))
    diag = sim.diagnostics()
    np.savez(out / f"resonant_{tag}.npz", time=t, eta=eta, probe_x=scene.probe_positions, period=period,
             maxima=maxima, **{f"diag_{k}": v for k, v in diag.items()})
    steps = sim.steps - start_steps
    return {"run": tag, "resolution": resolution, "particles": sim.n_fluid, "simulated_time": sim.time,
            "periods_done": sim.time / period, "periods_asked": periods, "steps": sim.steps, "wall": wall,
            "particle_steps_per_s": sim.n_fluid * steps / wall if wall > 0 else math.nan,
            "resumed_from": start_time, "eta5_last_period_max": float(maxima[p5, -1]) if maxima.size else math.nan,
            "max_density_deviation": float(np.max(diag["max_density_deviation"])),
            "wall_reflections": int(diag["wall_reflections"][-1]), "device": sim.device}


def _table(rows: list[dict], keys: list[str]) -> str:
    """Rows as a plain text table (floats to 3 digits)."""
    def fmt(v):
        if isinstance(v, float):
            return f"{v:.3g}"
        return str(v)
    lines = ["  ".join(keys)] + ["  ".join(fmt(r.get(k, "")) for k in keys) for r in rows]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the parts, print and write the table and results; 1 when the equivalence fails."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path(os.environ.get("OUT") or "gpu-check-out"), help="output folder ($OUT)")
    p.add_argument("--parts", default="equivalence,throughput,resonant", help="comma-separated parts to run")
    p.add_argument("--budget", type=float, default=540.0, help="wall seconds for the whole check (default 540)")
    p.add_argument("--eq-resolution", type=int, default=8)
    p.add_argument("--eq-steps", type=int, default=40)
    p.add_argument("--cases", default=",".join(CASES), help=f"equivalence cases, of {', '.join(CASES)}")
    p.add_argument("--resolutions", default="40,80,160", help="throughput resolutions N")
    p.add_argument("--resonant-periods", type=float, default=16.0, help="periods of the N = 80 run")
    p.add_argument("--resume", action="store_true", help="continue the resonant runs from their state files in --out")
    p.add_argument("--smoke", action="store_true", help="N = 6 and a few steps everywhere (the simulator)")
    p.add_argument("--require-gpu", action="store_true",
                   help="exit 2 when the CUDA backend is unusable (default: say why and exit 0, as `make bench` "
                        "on a machine without a GPU)")
    args = p.parse_args(argv)
    start = time.perf_counter()
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    parts = [s.strip() for s in args.parts.split(",") if s.strip()]
    for case in args.cases.split(","):
        if case.strip() not in CASES:
            p.error(f"--cases: {case.strip()!r} is not one of {', '.join(CASES)}")
    if args.smoke:
        eq_n, eq_steps, cases = 6, 3, ["reference", "fast"]
        resolutions, warmup, dsteps, csteps = [6], 1, 2, 2
        runs = [(6, 0.02, "n6a"), (6, 0.04, "n6b")]
    else:
        eq_n, eq_steps, cases = args.eq_resolution, args.eq_steps, [c.strip() for c in args.cases.split(",")]
        resolutions, warmup, dsteps, csteps = [int(v) for v in args.resolutions.split(",")], 3, 100, 10
        runs = [(80, args.resonant_periods, "n80"), (160, 16.0, "n160")]
    report: dict = {"tolerance": TOLERANCE, "smoke": args.smoke}
    text = []
    ok = True
    from campaign.errors import InputError
    from campaign.sph.cuda import require

    try:
        report["device"] = require()
    except InputError as exc:
        print(f"gpu_check: {'error' if args.require_gpu else 'skipped'}: {exc}", file=sys.stderr)
        return 2 if args.require_gpu else 0
    if "equivalence" in parts:
        rows = equivalence(eq_n, eq_steps, cases)
        report["equivalence"] = rows
        ok = all(r["ok"] for r in rows)
        text.append("equivalence (largest difference / scale; tolerance %g)\n" % TOLERANCE + _table(
            rows, ["case", "resolution", "steps", "x", "y", "u", "v", "rho", "mass", "eta", "diagnostics", "ok"]))
        print(text[-1], flush=True)
    if "throughput" in parts:
        rows = throughput(resolutions, warmup, dsteps, csteps)
        report["throughput"] = rows
        text.append("throughput, reference preset (particle-steps/s)\n" + _table(
            rows, ["resolution", "particles", "device_particle_steps_per_s", "device_gated_particle_steps_per_s",
                   "cpu_particle_steps_per_s", "cpu_threads", "ratio"]))
        print(text[-1], flush=True)
    if "resonant" in parts:
        rows = []
        for n, periods, tag in runs:
            left = max(args.budget - (time.perf_counter() - start), 0.0)
            rows.append(resonant(n, periods, left, out, args.resume, tag))
            print(json.dumps(rows[-1]), flush=True)
        report["resonant"] = rows
        text.append("resonant scene A/L = 0.01, T/T1 = 1.044, reference preset, on the device\n" + _table(
            rows, ["run", "particles", "periods_done", "steps", "wall", "particle_steps_per_s", "eta5_last_period_max",
                   "max_density_deviation", "wall_reflections"]))
        print(text[-1], flush=True)
    report["wall"] = time.perf_counter() - start
    (out / "gpu_check.json").write_text(json.dumps(report, indent=1, default=str))
    (out / "table.txt").write_text(f"device: {report['device']}\n\n" + "\n\n".join(text) + "\n")
    print(f"gpu_check: {'ok' if ok else 'EQUIVALENCE FAILED'} in {report['wall']:.0f} s; wrote {out}", flush=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
