"""Where an SPH run's wave loses its energy: each term's work over a window, from the run file.

For every SPH run file given, reads the term-resolved energy budget the solver recorded
(diagnostics ``energy_<term>``, docs/solver.md 14) and prints, over the window of forcing periods
``--window P0 P1`` (default 8 16, the convergence study's), each term's work (J per metre of
breadth) and its share of the frame's work (a forced run; for a free decay, of the energy lost),
with the energy change and the remainder that no term accounts for (the time integration's
error). ``--csv FILE`` also writes one row per run (each term's share in per cent,
campaign.analysis.energy.TermBudget.percent_row) with the commit, date, machine and command
columns of docs/studies/.

    python benchmarks/energy_budget.py RUN.nc [RUN.nc ...] [--window 8 16] [--csv table.csv]

Exit status 2 when a file is missing, not a run file, or recorded no budget.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import subprocess
import sys
from pathlib import Path

from campaign.analysis.energy import window_budget
from campaign.errors import CampaignError
from campaign.io.runfile import read_diagnostics, read_run
from campaign.sph import SPHSettings

PROVENANCE = ("commit", "date", "machine", "command")


def budget_of(path: Path, p0: float, p1: float):
    """(row head, TermBudget) of one SPH run file over forcing periods p0-p1."""
    ds = read_run(path)
    if ds.attrs.get("model") != "sph":
        raise CampaignError(f"{path}: a {ds.attrs.get('model')!r} run; the energy budget is the SPH solver's")
    period = float(ds.attrs["period"])
    budget = window_budget(read_diagnostics(ds), p0 * period, p1 * period)
    head = {"run": f"A/L {ds.attrs['amplitude']:g}, T/T1 {ds.attrs['period_ratio']:g}",
            "resolution": ds.attrs.get("resolution", ""), "numerics": _numerics(ds.attrs),
            "window_periods": f"{p0:g}-{p1:g}"}
    return head, budget


def _numerics(attrs) -> str:
    """The run's SPH settings that differ from the reference preset, as 'key: value' pairs (the run
    file stores them as ``setting_<key>`` attributes; booleans as 'true' / 'false')."""
    changed = []
    for key, default in SPHSettings.preset("reference").to_dict().items():
        stored = attrs.get(f"setting_{key}")
        if key == "resolution" or stored is None:
            continue
        if isinstance(default, bool):
            same = str(stored).lower() == str(default).lower()
        elif isinstance(default, (int, float)):
            same = float(stored) == float(default)
        else:
            same = str(stored) == default
        if not same:
            changed.append(f"{key}: {stored}")
    return ", ".join(changed) or "reference preset"


def _provenance() -> dict:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return {"commit": commit, "date": datetime.date.today().isoformat(), "machine": "",
            "command": "python benchmarks/energy_budget.py " + " ".join(sys.argv[1:])}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path, metavar="RUN.nc")
    parser.add_argument("--window", nargs=2, type=float, default=(8.0, 16.0), metavar=("P0", "P1"),
                        help="window in forcing periods from the start (default 8 16)")
    parser.add_argument("--csv", type=Path, help="also write one row per run to this CSV file")
    parser.add_argument("--machine", default="", help="machine description for the CSV's machine column")
    args = parser.parse_args(argv)
    rows = []
    for path in args.runs:
        if not path.is_file():
            print(f"energy_budget: {path}: no such file", file=sys.stderr)
            return 2
        try:
            head, budget = budget_of(path, *args.window)
        except (CampaignError, KeyError, OSError) as exc:
            print(f"energy_budget: {path}: {exc}", file=sys.stderr)
            return 2
        print(f"{path.name}: {head['run']}, N = {head['resolution']}, {head['numerics']}, periods "
              f"{head['window_periods']}: frame work {budget.frame_work:.4g} J/m, energy change "
              f"{budget.energy_change:+.4g} J/m")
        shares = budget.shares()
        for term, work in budget.work.items():
            print(f"  {term:22s} {work:+11.4g} J/m  {100 * shares[term]:+7.1f} %")
        print(f"  {'remainder':22s} {budget.remainder:+11.4g} J/m  {100 * shares['remainder']:+7.2f} %")
        rows.append({**head, **budget.percent_row()})
    if args.csv:
        prov = {**_provenance(), "machine": args.machine}
        tmp = args.csv.with_suffix(args.csv.suffix + ".tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=[*rows[0], *PROVENANCE])
            writer.writeheader()
            for r in rows:
                writer.writerow({**r, **prov})
        tmp.replace(args.csv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
