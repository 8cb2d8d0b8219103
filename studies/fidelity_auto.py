"""fidelity: auto against one model everywhere, on the default campaign grid (prints, asserts nothing).

Grid: A/L = 0.01, 0.03 x T/T1 = 0.5 ... 1.6 step 0.02 (config/config.yaml's modal region), 150
periods, WEFD window after 80. Two comparisons:

1. ceiling modal: ``auto`` runs linear theory (damped, from rest, as ``campaign run --model
   linear`` with the auto numerics) where linear is valid and the modal ODEs elsewhere; the
   reference is the modal ODEs at every point. Printed: the levels chosen, the relative WEFD
   difference at eta5 and at every probe away from a linear node (auto against all-modal), and
   the compute time of both (in-process, the same machine, the choice itself included).
2. ceiling sph: how many points ``auto`` sends to SPH(N), and the SPH cost saved, from the
   measured wall seconds per simulated second at N (``--sph-cost``, benchmarks/sph_throughput.py).

    python studies/fidelity_auto.py [--periods 150] [--transient 80] [--sph-cost 35.7 --resolution 40]
"""

from __future__ import annotations

import argparse
import logging
import time

import numpy as np

from campaign.analysis.wefd import maxima_statistics
from campaign.fidelity import DEFAULT_THRESHOLDS
from campaign.fidelity.campaign import grid_choice
from campaign.scene import Scene
from campaign.theory.linear import linear_series
from campaign.theory.modal import ModalSettings, integrate_many


def _wefd(time_, eta, period, transient):
    return maxima_statistics(time_, eta, period, transient).eta_max_mean


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--periods", type=float, default=150.0)
    p.add_argument("--transient", type=float, default=80.0)
    p.add_argument("--resolution", type=int, default=40)
    p.add_argument("--sph-cost", type=float, default=35.7, help="wall s per simulated s of SPH at --resolution")
    args = p.parse_args()
    logging.basicConfig(level=logging.WARNING)
    ratios = np.round(np.arange(0.5, 1.6 + 1e-9, 0.02), 10)
    points = [(a, float(r)) for a in (0.01, 0.03) for r in ratios]
    scenes = [Scene.from_ratios(a, r) for a, r in points]
    xi = DEFAULT_THRESHOLDS.damping
    settings = ModalSettings(damping=xi)
    integrate_many(scenes[:1], settings, 2, 100)  # compile outside the timing

    t0 = time.perf_counter()
    modal = integrate_many(scenes, settings, args.periods, 100)
    ref = [_wefd(r.time, r.eta, s.sway.period, args.transient) for r, s in zip(modal, scenes)]
    t_modal = time.perf_counter() - t0

    t0 = time.perf_counter()
    choices = [grid_choice(s, "modal") for s in scenes]
    t_choice = time.perf_counter() - t0
    auto = [None] * len(scenes)
    t0 = time.perf_counter()
    for i, (c, s) in enumerate(zip(choices, scenes)):
        if c.run_model == "linear":
            t = np.arange(int(args.periods * 100) + 1) * (s.sway.period / 100)
            auto[i] = _wefd(t, linear_series(s, t, damping=xi), s.sway.period, args.transient)
    t_linear = time.perf_counter() - t0
    rest = [i for i, c in enumerate(choices) if c.run_model == "modal"]
    t0 = time.perf_counter()
    for i, r in zip(rest, integrate_many([scenes[i] for i in rest], settings, args.periods, 100)):
        auto[i] = _wefd(r.time, r.eta, scenes[i].sway.period, args.transient)
    t_auto_modal = time.perf_counter() - t0

    lin = [i for i, c in enumerate(choices) if c.run_model == "linear"]
    e5 = np.array([abs(auto[i][1] / ref[i][1] - 1) for i in lin])
    eall = []
    for i in lin:
        eta = np.asarray(choices[i].measures.linear_eta)
        keep = eta >= DEFAULT_THRESHOLDS.node_fraction * eta.max()
        eall.append(np.max(np.abs(auto[i][keep] / ref[i][keep] - 1)))
    eall = np.array(eall)
    print(f"grid: {len(points)} points, {args.periods:g} periods, window after {args.transient:g}; damping {xi:g}")
    print(f"1. ceiling modal: linear at {len(lin)} points, modal at {len(rest)}")
    print(f"   auto vs all-modal WEFD at the linear points: eta5 max {e5.max():.2%} mean {e5.mean():.2%}; "
          f"non-node probes max {eall.max():.2%} (tolerance {DEFAULT_THRESHOLDS.wefd_tolerance:.0%}); "
          f"modal points identical")
    worst = lin[int(np.argmax(eall))]
    print(f"   worst point A/L = {points[worst][0]:g}, T/T1 = {points[worst][1]:g}: "
          f"{choices[worst].reasons[0].text}")
    t_auto = t_choice + t_linear + t_auto_modal
    print(f"   compute: all-modal {t_modal:.2f} s; auto {t_auto:.2f} s (choice {t_choice:.2f}, linear {t_linear:.2f}, "
          f"modal {t_auto_modal:.2f}): x{t_modal / t_auto:.2f}")
    sph = [grid_choice(s, "sph", args.resolution) for s in scenes]
    levels = {lv: sum(c.level == lv for c in sph) for lv in ("linear", "modal", "sph")}
    fallback = sum(c.fallback for c in sph)
    sim = sum(args.periods * s.sway.period for s in scenes)
    sim_sph = sum(args.periods * s.sway.period for s, c in zip(scenes, sph) if c.level == "sph")
    print(f"2. ceiling sph N = {args.resolution}: {levels} ({fallback} of the sph points are fallbacks: no level valid)")
    print(f"   SPH cost at {args.sph_cost:g} wall-s/sim-s: all-SPH {sim * args.sph_cost / 3600:.0f} h, "
          f"auto {sim_sph * args.sph_cost / 3600:.0f} h (x{sim / max(sim_sph, 1e-9):.1f} cheaper); "
          "the WEFD difference against all-SPH was not measured (SPH runs of this grid are not affordable here)")


if __name__ == "__main__":
    main()
