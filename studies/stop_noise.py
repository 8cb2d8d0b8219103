"""Why a finished run did (not) stop: the adaptive stop's two measures at chosen periods, per run file.

For each run file (from rest or continued, ``campaign run --start-from``: the rule is the one the
run would use, DEFAULT_RULE or CONTINUED_RULE) this prints and writes:

* the WEFD over the last 100 periods at eta5 and the scatter of its per-period maxima (std / mean,
  %): the noise an SPH probe adds at that resolution;
* the rule's running-mean change (largest relative change of the trailing-window mean over the last
  window, at every probe above the floor, %) after ``--periods`` periods;
* the free-mode ratio at eta5 after the same periods, evaluated whatever the running mean does
  (the spectral ratio, or the non-periodic part where the spectrum cannot separate the free mode).

Against the rule's tolerance (0.005) and free-mode limit (0.01) these say whether a run that ran to
its cap was still settling or sat on a noise floor.

With ``--stop-csv`` it also scores the noise-aware rule of SPH (``noise_z = NOISE_Z``, the same
rule with ``--tolerances``; campaign.analysis.stopping) after the fact, one row per run and
tolerance: where it would have stopped, the window it grew to, the standard error it states, and
its WEFD error against the run's own reference, the mean of the maxima over the last
``--reference-periods`` (100) periods, at eta5 and at the worst probe above the rule's floor.

    python studies/stop_noise.py RUN.nc [RUN.nc ...] [--periods 24,48,100,200] [--csv OUT.csv]
        [--tolerances 0.005,0.01,0.02 --stop-csv OUT.csv] [--reference-periods 100] [--command TEXT]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from campaign.analysis.maxima import per_period_maxima
from campaign.analysis.stopping import CONTINUED_RULE, DEFAULT_RULE, NOISE_Z, first_stop, stop_decision
from campaign.analysis.window import select_window
from campaign.io import read_run
from provenance import git_commit, number_list, stamp, write_rows

PROBE = 1  # eta5


def _scene(ds) -> tuple[dict, float, float, bool, int]:
    """The columns naming a run, its period and T1 (s), whether it was continued, and its whole periods."""
    attrs = ds.attrs
    period = float(attrs["period"])
    continued = "start_from_run" in attrs
    names = {"resolution": attrs.get("resolution", ""), "period_ratio": f"{float(attrs['period_ratio']):g}",
             "start": f"continued from T/T1 {float(attrs['start_from_period_ratio']):g}" if continued else "rest"}
    return names, period, float(attrs["first_natural_period"]), continued, int(round(float(attrs["simulated_time"]) / period))


def measure(ds, periods: list[int]) -> dict:
    """One row of a run file's dataset: its WEFD, its maxima's scatter, and the rule's two measures
    at ``periods``."""
    attrs = ds.attrs
    names, period, first, continued, n = _scene(ds)
    time, eta = ds["time"].values, ds["eta"].values
    rule = CONTINUED_RULE if continued else DEFAULT_RULE
    free_only = replace(rule, tolerance=1.0)  # reach the free-mode check whatever the running mean does
    maxima = per_period_maxima(eta[PROBE], select_window(time, period, n - 100, min_periods=1).edges)
    row = {**names, "adaptive_stop": attrs.get("adaptive_stop", "off"), "periods_run": n,
           "wall_s": f"{float(attrs['wall_time']):.0f}", "eta5_last100": f"{maxima.mean():.4f}",
           "eta5_maxima_std_pct": f"{100 * maxima.std() / maxima.mean():.1f}"}
    changes, free_modes = {}, {}
    for p in periods:
        if p > n:  # past the run's end: nothing to measure
            changes[f"mean_change_p{p}_pct"] = free_modes[f"free_mode_p{p}"] = ""
            continue
        cut = time <= p * period + 1e-9 * period
        changes[f"mean_change_p{p}_pct"] = f"{100 * stop_decision(time[cut], eta[:, cut], period, first, rule).change:.2f}"
        free = stop_decision(time[cut], eta[:, cut], period, first, free_only).free_mode_ratio
        free_modes[f"free_mode_p{p}"] = f"{free:.4f}"
    return {**row, **changes, **free_modes}


def score_noise_rule(ds, tolerances: list[float], reference_periods: int) -> list[dict]:
    """Rows of the noise-aware rule's after-the-fact stop on a run file's dataset at each tolerance
    (module docstring)."""
    names, period, first, continued, n = _scene(ds)
    time, eta = ds["time"].values, ds["eta"].values
    edges = select_window(time, period, n - reference_periods, min_periods=1).edges
    reference = np.array([per_period_maxima(e, edges).mean() for e in eta])
    base = CONTINUED_RULE if continued else DEFAULT_RULE
    rows = []
    for tolerance in tolerances:
        rule = replace(base, tolerance=tolerance, noise_z=NOISE_Z, max_periods=float(n))
        d = first_stop(time, eta, period, first, rule, reference_probe=PROBE)
        error = np.abs(d.mean - reference) / np.abs(reference)
        kept = np.abs(reference) >= rule.probe_floor * np.abs(reference).max()
        rows.append({**names, "tolerance": f"{tolerance:g}", "periods_run": n, "stop_periods": d.periods,
                     "stopped": "yes" if d.stop and "converged" in d.reason else "no (maximum)",
                     "saving_pct": f"{100 * (1 - d.periods / n):.0f}", "window": d.window,
                     "stated_error_pct": f"{100 * d.standard_error:.2f}",
                     "error_eta5_pct": f"{100 * error[PROBE]:.2f}", "error_max_pct": f"{100 * error[kept].max():.2f}",
                     "reference_periods": reference_periods, "reason": d.reason})
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, metavar="RUN.nc")
    parser.add_argument("--periods", type=number_list(int, 0, 10000), default="24,48,100,200",
                        help="comma-separated whole periods, 1 to 10000 (default 24,48,100,200)")
    parser.add_argument("--csv", type=Path, help="also write the rows to this CSV file")
    parser.add_argument("--tolerances", type=number_list(float, 0.0, 1.0), default="0.005,0.01,0.02",
                        help="comma-separated tolerances of the noise-aware rule, in (0, 1] (default 0.005,0.01,0.02)")
    parser.add_argument("--stop-csv", type=Path, help="score the noise-aware rule and write its rows to this CSV file")
    parser.add_argument("--reference-periods", type=int, default=100,
                        help="the reference WEFD: mean of the maxima over the run's last this many periods (default 100)")
    parser.add_argument("--command", default="", help="how the run files were made, for the CSV's command column")
    args = parser.parse_args(argv)
    if args.reference_periods < 1:
        parser.error(f"--reference-periods {args.reference_periods}: must be >= 1")
    periods = args.periods
    missing = [str(p) for p in args.runs if not p.is_file()]
    if missing:
        print(f"stop_noise.py: error: no such run file: {', '.join(missing)}", file=sys.stderr)
        return 2
    commit = git_commit()
    runs = [read_run(path) for path in args.runs]
    rows = [measure(ds, periods) for ds in runs]
    stops = [row for ds in runs for row in score_noise_rule(ds, args.tolerances, args.reference_periods)] \
        if args.stop_csv else []
    for row in rows + stops:
        print(" ".join(f"{k}={v}" for k, v in row.items()))
    command = "python studies/stop_noise.py RUN.nc ..." + (f" (RUN.nc: {args.command})" if args.command else "")
    for table, out in ((rows, args.csv), (stops, args.stop_csv)):
        if out:
            write_rows(out, stamp(table, command, commit))
            print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
