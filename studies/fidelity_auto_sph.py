"""fidelity: auto against all-SPH at one resolution, both run in full on a grid (prints, asserts nothing).

Issue 7 asks that, on a grid where SPH at a fixed resolution is affordable, ``auto`` (ceiling
sph(N)) stays within a stated tolerance of all-SPH for the WEFD while costing several times less.
Every grid point is run with the reference SPH model at N (one numba thread per process, ``--jobs``
processes); ``auto`` runs what the campaign would run at that point: linear theory (damped, from
rest) or the modal ODEs (damped) where those are valid, and SPH where SPH is chosen: the same run
where the advised terms (campaign.fidelity.physics: LES and shifting follow the scene) are the
reference's, else a run with the advised terms, which a fidelity: auto campaign runs there.
Printed per point: the level chosen, eta5 (mean of the maxima after ``--transient`` periods) by
SPH, by auto and by the modal ODEs, the relative differences, and the CPU seconds of each; then
the totals: the CPU ratio all-SPH / auto and the median and largest difference of auto from
all-SPH at the points where auto ran theory, and at those where it ran SPH with other terms
(elsewhere they are the same run). The modal column
says how far SPH at N itself is from weakly nonlinear theory at the same points.

    python studies/fidelity_auto_sph.py [--resolution 10] [--amplitudes 0.01 0.03]
        [--ratios 0.5:1.6:0.1] [--periods 30] [--transient 15] [--jobs 2]
"""

from __future__ import annotations

import argparse
import logging
import multiprocessing
import os
import time

import numpy as np

from campaign.analysis.wefd import maxima_statistics
from campaign.cli.options import float_range
from campaign.errors import SolverDivergence
from campaign.fidelity import DEFAULT_THRESHOLDS
from campaign.fidelity.campaign import grid_choice
from campaign.fidelity.physics import recommend_sph
from campaign.scene import Scene
from campaign.sph import SPHSettings
from campaign.theory.linear import linear_series
from campaign.theory.modal import ModalSettings, integrate_many

SAMPLES_PER_PERIOD = 100


def _eta5(time_, eta, scene, transient):
    k = scene.probe_names.index("eta5")
    return float(maxima_statistics(time_, np.atleast_2d(eta)[k], scene.sway.period, transient).eta_max_mean[0])


def _worker_start(resolution):
    """One numba thread, and the compiled solver loaded before any timing (a short run)."""
    import numba

    from campaign.sph import simulate

    numba.set_num_threads(1)
    scene = Scene.from_ratios(0.01, 1.0)
    simulate(scene, SPHSettings.preset("reference", resolution=resolution), 0.01, 0.01)


def _sph_point(job):
    """(eta5 or None, CPU s, failure text) of one SPH run (``terms``: SPHSettings fields over the
    reference preset); runs in a worker process."""
    amplitude, ratio, resolution, periods, transient, terms = job
    from campaign.sph import simulate

    scene = Scene.from_ratios(amplitude, ratio)
    settings = SPHSettings.preset("reference", resolution=resolution, **terms)
    start = time.process_time()
    try:
        res = simulate(scene, settings, periods * scene.sway.period, scene.sway.period / SAMPLES_PER_PERIOD)
    except SolverDivergence as exc:
        return None, time.process_time() - start, f"{exc.reason} at {exc.time:.2f} s"
    return _eta5(res.time, res.eta, scene, transient), time.process_time() - start, ""


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, default=10)
    p.add_argument("--amplitudes", type=float, nargs="+", default=[0.01, 0.03])
    p.add_argument("--ratios", type=float_range, default="0.5:1.6:0.1", help="T/T1 as start:stop:step or a list")
    p.add_argument("--periods", type=float, default=30.0)
    p.add_argument("--transient", type=float, default=15.0)
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    logging.basicConfig(level=logging.ERROR)
    points = [(a, r) for a in args.amplitudes for r in args.ratios]
    scenes = [Scene.from_ratios(a, r) for a, r in points]
    xi = DEFAULT_THRESHOLDS.damping
    modal_settings = ModalSettings(damping=xi)
    integrate_many(scenes[:1], modal_settings, 2, SAMPLES_PER_PERIOD)  # compile outside the timing

    choices, choice_cpu = [], []  # the choice and its own CPU seconds, part of auto's cost
    for s in scenes:
        start = time.process_time()
        choices.append(grid_choice(s, "sph", args.resolution))
        choice_cpu.append(time.process_time() - start)
    advised = {}  # point index -> the advised terms where they differ from the reference preset's
    for k, (s, choice) in enumerate(zip(scenes, choices)):
        if choice.run_model == "sph":
            changed = {a.name: a.value for a in recommend_sph(s, choice.measures, base=SPHSettings.preset(
                "reference", resolution=args.resolution)).advice if a.changed}
            if changed:
                advised[k] = changed
    wall = time.perf_counter()
    os.environ["NUMBA_NUM_THREADS"] = "1"  # inherited by the spawned workers
    with multiprocessing.get_context("spawn").Pool(args.jobs, _worker_start, (args.resolution,)) as pool:
        sph = pool.map(_sph_point, [(a, r, args.resolution, args.periods, args.transient, {}) for a, r in points])
        sph_wall = time.perf_counter() - wall
        own = dict(zip(advised, pool.map(_sph_point, [(*points[k], args.resolution, args.periods, args.transient, t)
                                                       for k, t in advised.items()])))

    start = time.process_time()
    modal_runs = integrate_many(scenes, modal_settings, args.periods, SAMPLES_PER_PERIOD)
    modal_cpu = (time.process_time() - start) / len(scenes)
    modal = [_eta5(r.time, r.eta, s, args.transient) for r, s in zip(modal_runs, scenes)]

    rows = []
    for k, ((a, r), s, (e_sph, c_sph, failed), e_modal, choice) in enumerate(zip(points, scenes, sph, modal, choices)):
        if choice.run_model == "linear":
            start = time.process_time()
            t = np.arange(int(args.periods * SAMPLES_PER_PERIOD) + 1) * (s.sway.period / SAMPLES_PER_PERIOD)
            e_auto = _eta5(t, linear_series(s, t, damping=xi), s, args.transient)
            c_auto = time.process_time() - start
        elif choice.run_model == "modal":
            e_auto, c_auto = e_modal, modal_cpu
        elif k in own:
            e_auto, c_auto, failed_own = own[k]
            failed = failed or failed_own
        else:
            e_auto, c_auto = e_sph, c_sph
        c_auto += choice_cpu[k]
        level = choice.level + (" (fallback)" if choice.fallback else "") + (" *" if k in own else "")
        rows.append((a, r, level, e_sph, e_auto, e_modal, c_sph, c_auto, failed))

    print(f"grid: A/L {args.amplitudes} x T/T1 {args.ratios[0]:g} ... {args.ratios[-1]:g} ({len(points)} points), "
          f"SPH reference N = {args.resolution}, {args.periods:g} periods, eta5 maxima after {args.transient:g}; damping {xi:g}; "
          f"SPH wall {sph_wall:.0f} s on {args.jobs} processes")
    print(f"{'A/L':>5} {'T/T1':>5} {'auto level':>16} {'eta5 SPH':>9} {'auto':>9} {'modal':>9} "
          f"{'auto/SPH-1':>10} {'modal/SPH-1':>11} {'CPU SPH':>8} {'auto':>7}")
    diffs, own_diffs = [], []
    for a, r, level, e_sph, e_auto, e_modal, c_sph, c_auto, failed in rows:
        if e_sph is None or e_auto is None:
            print(f"{a:5.2f} {r:5.2f} {level:>16}  SPH {e_sph}, auto {e_auto}: stopped: {failed}")
            continue
        d_auto = e_auto / e_sph - 1
        if not level.startswith("sph"):
            diffs.append(abs(d_auto))
        elif level.endswith("*"):
            own_diffs.append(abs(d_auto))
        print(f"{a:5.2f} {r:5.2f} {level:>16} {e_sph:9.5f} {e_auto:9.5f} {e_modal:9.5f} {d_auto:+10.1%} "
              f"{e_modal / e_sph - 1:+11.1%} {c_sph:8.1f} {c_auto:7.2f}")
    cpu_sph = sum(row[6] for row in rows)
    cpu_auto = sum(row[7] for row in rows)
    levels = {lv: sum(row[2].startswith(lv) for row in rows) for lv in ("linear", "modal", "sph")}
    print(f"levels {levels}; CPU all-SPH {cpu_sph:.0f} s, auto {cpu_auto:.0f} s: x{cpu_sph / max(cpu_auto, 1e-9):.1f} "
          f"cheaper")
    if diffs:
        print(f"auto against all-SPH where auto ran theory ({len(diffs)} points): |eta5 difference| median "
              f"{np.median(diffs):.1%}, max {np.max(diffs):.1%}")
    if own_diffs:
        print(f"auto against all-SPH where auto ran SPH with its advised terms (*, {len(own_diffs)} points): "
              f"|eta5 difference| median {np.median(own_diffs):.1%}, max {np.max(own_diffs):.1%}; terms: "
              + "; ".join(f"A/L {points[k][0]:g}, T/T1 {points[k][1]:g}: {t}" for k, t in advised.items()))


if __name__ == "__main__":
    main()
