"""Adaptive stopping on the modal model: saving and error on the convergence scenes (issue 7).

For each scene the modal ODEs (campaign.theory.modal, default settings: xi = 0.01, 61 modes) run
to ``--max-periods``; ``campaign.analysis.stopping.first_stop`` finds where an adaptive run would
have stopped. Printed per scene: the stop (periods), the saving against the full run and against
the standard 100-period run, and the relative error of the stopped run's eta_max_mean (trailing
window) against the reference (maxima from ``--transient`` periods to the end of the full run)
at every probe (largest over the probes with a mean above 10% of the largest) and at eta5; the
standard run's error (transient 80, 100 periods) is printed beside it for comparison.

    python studies/adaptive_stop.py [--max-periods 300] [--tolerance 0.005] [--window 20]

``--runfile PATH`` (repeatable) scores the rule on finished run files of any model instead (for
example a long SPH run): the reference is the file's own maxima from ``--transient`` periods to
its end, the maximum its length, and the standard run its first 100 periods (where it is longer).
The rule is the noise-free one unless ``--noise-z`` is given (``campaign run --adaptive-stop``
gives an SPH run ``noise_z = 2``: ``studies/stop_noise.py --stop-csv`` scores that rule).
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace
from types import SimpleNamespace

import numpy as np

from campaign.analysis.stopping import StoppingRule, first_stop
from campaign.analysis.wefd import maxima_statistics
from campaign.io.runfile import read_run, scene_from_attrs
from campaign.scene import Scene
from campaign.theory.modal import ModalSettings, integrate_many

SCENES = ((0.01, 1.5), (0.01, 1.044), (0.01, 0.55), (0.03, 0.867))


def _from_runfile(path: str):
    """The run file at ``path``, which must have finished (status ok)."""
    ds = read_run(path)
    if ds.attrs["status"] != "ok":
        raise SystemExit(f"{path}: status {ds.attrs['status']!r}, not a finished run")
    return ds


def _error(value, reference):
    keep = np.abs(reference) >= 0.1 * np.abs(reference).max()
    return float(np.max(np.abs(value[keep] / reference[keep] - 1))), float(abs(value[1] / reference[1] - 1))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--max-periods", type=float, default=300.0)
    p.add_argument("--transient", type=float, default=80.0, help="transient of the reference and standard runs")
    p.add_argument("--tolerance", type=float, default=0.005)
    p.add_argument("--window", type=int, default=20)
    p.add_argument("--min-periods", type=float, default=40.0)
    p.add_argument("--noise-z", type=float, default=0.0, help="the rule's noise_z (0: noise-free; SPH's: 2)")
    p.add_argument("--runfile", action="append", help="score a finished run file instead of the modal runs")
    args = p.parse_args()
    rule = StoppingRule(tolerance=args.tolerance, window_periods=args.window, min_periods=args.min_periods,
                        max_periods=args.max_periods, noise_z=args.noise_z)
    if args.runfile:
        files = [_from_runfile(path) for path in args.runfile]
        cases = [(ds.attrs["amplitude"], ds.attrs["period_ratio"]) for ds in files]
        scenes = [scene_from_attrs(ds.attrs, ds["probe"].values, ds["probe_x"].values) for ds in files]
        runs = [SimpleNamespace(time=ds["time"].values, eta=ds["eta"].values) for ds in files]
        print(f"run files: {', '.join(args.runfile)}")
    else:
        cases = SCENES
        scenes = [Scene.from_ratios(a, r) for a, r in SCENES]
        start = time.perf_counter()
        runs = integrate_many(scenes, ModalSettings(), args.max_periods, 100)
        print(f"modal runs: {len(scenes)} x {args.max_periods:g} periods in {time.perf_counter() - start:.1f} s")
    print(f"rule: {rule}" + (" (max_periods: each file's whole periods)" if args.runfile else ""))
    print(f"{'A/L':>5} {'T/T1':>6} {'stop':>5} {'save/full':>9} {'save/100':>8} {'err max':>8} {'err eta5':>8} "
          f"{'std100 max':>10} {'std100 eta5':>11}  reason")
    for (a, r), scene, run in zip(cases, scenes, runs):
        T = scene.sway.period
        if args.runfile:  # the file's length is the maximum
            rule = replace(rule, max_periods=math.floor((run.time[-1] - run.time[0]) / T + 1e-9))
        ref = maxima_statistics(run.time, run.eta, T, args.transient).eta_max_mean
        t0 = time.perf_counter()
        d = first_stop(run.time, run.eta, T, scene.natural_period(1), rule)
        scan = time.perf_counter() - t0
        keep = run.time < 100 * T - 1e-9
        std = maxima_statistics(run.time[keep], run.eta[:, keep], T, args.transient).eta_max_mean
        e_max, e5 = _error(d.mean, ref)
        s_max, s5 = _error(std, ref)
        print(f"{a:>5g} {r:>6g} {d.periods:>5d} {1 - d.periods / rule.max_periods:>9.1%} {1 - d.periods / 100:>8.1%} "
              f"{e_max:>8.2%} {e5:>8.2%} {s_max:>10.2%} {s5:>11.2%}  {d.reason} (scan {scan * 1e3:.0f} ms)")


if __name__ == "__main__":
    main()
