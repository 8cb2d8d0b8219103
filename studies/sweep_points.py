"""The points of a continued sweep, one row per run file: branch, forcing, periods run, WEFD and its error.

For each run file (a chain of ``campaign run --start-from`` runs, in any order) this prints and
writes: A/L, T/T1, the branch (``from_rest``, or the run's ``branch`` attribute: ``up`` or
``down``), where it started (rest or the predecessor's T/T1), the adaptive stop's tolerance, the
periods it ran and why it stopped, its WEFD window (``adaptive_stop_window_start`` to the stop; a
run without one: its last 100 periods), the mean per-period maximum at eta5 over that window, the
standard error the adaptive stop states for that window (%, the worst probe: the noise-aware rule
of an SPH run, ``campaign.analysis.stopping``; 0 for the noise-free rule; empty without an
adaptive stop), and the wall time. Rows are sorted by amplitude, branch and T/T1 in the sweep's
own direction.

    python studies/sweep_points.py RUN.nc [RUN.nc ...] [--csv OUT.csv] [--command TEXT]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from campaign.analysis.maxima import per_period_maxima
from campaign.analysis.stopping import StoppingRule, stop_decision
from campaign.analysis.window import select_window
from campaign.io import read_run
from provenance import git_commit, stamp, write_rows

PROBE = 1  # eta5


def point(path: Path) -> dict:
    """One row of the table (module docstring)."""
    ds = read_run(path)
    attrs = ds.attrs
    period = float(attrs["period"])
    time, eta = ds["time"].values, ds["eta"].values
    periods = int(attrs.get("adaptive_stop_periods", round(float(attrs["simulated_time"]) / period)))
    start = float(attrs.get("adaptive_stop_window_start", periods - 100))
    maxima = per_period_maxima(eta[PROBE], select_window(time, period, start, min_periods=1).edges)
    continued = "start_from_run" in attrs
    error = tolerance = ""
    if "adaptive_stop_rule" in attrs:
        rule = StoppingRule(**json.loads(str(attrs["adaptive_stop_rule"])))
        tolerance = f"{rule.tolerance:g}"
        cut = time <= periods * period + 1e-9 * period
        decision = stop_decision(time[cut], eta[:, cut], period, float(attrs["first_natural_period"]), rule)
        error = f"{100 * decision.standard_error:.2f}"
    return {"amplitude": f"{float(attrs['amplitude']):g}", "period_ratio": f"{float(attrs['period_ratio']):g}",
            "branch": str(attrs["branch"]) if continued else "from_rest",
            "start": f"T/T1 {float(attrs['start_from_period_ratio']):g}" if continued else "rest",
            "model": attrs.get("model", ""), "resolution": attrs.get("resolution", ""), "stop_tolerance": tolerance,
            "periods": periods, "window_periods": maxima.size, "eta5": f"{maxima.mean():.4f}",
            "stated_error_pct": error,
            "wall_s": f"{float(attrs['wall_time']):.0f}", "stop_reason": attrs.get("adaptive_stop", "off")}


def _order(row: dict) -> tuple:
    ratio = float(row["period_ratio"])
    return float(row["amplitude"]), row["branch"], -ratio if row["branch"] == "down" else ratio


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, metavar="RUN.nc")
    parser.add_argument("--csv", type=Path, help="also write the rows to this CSV file")
    parser.add_argument("--command", default="", help="how the run files were made, for the CSV's command column")
    args = parser.parse_args(argv)
    missing = [str(p) for p in args.runs if not p.is_file()]
    if missing:
        print(f"sweep_points.py: error: no such run file: {', '.join(missing)}", file=sys.stderr)
        return 2
    rows = sorted((point(path) for path in args.runs), key=_order)
    for row in rows:
        print(" ".join(f"{k}={v}" for k, v in row.items()))
    if args.csv:
        command = "python studies/sweep_points.py RUN.nc ..." + (f" (RUN.nc: {args.command})" if args.command else "")
        write_rows(args.csv, stamp(rows, command, git_commit()))
        print(f"wrote {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
