"""Where an SPH run's wave loses its energy: each term's work over a window, from the run file.

For every SPH run file given, reads the term-resolved energy budget the solver recorded
(diagnostics ``energy_<term>``, docs/solver.md 14) and prints, over the window of forcing periods
``--window P0 P1`` (default 8 16, the convergence study's), each term's work (J per metre of
breadth) and its share of the frame's work (a forced run; for a free decay, of the energy lost),
with the energy change and the remainder that no term accounts for (the time integration's
error). ``--csv FILE`` also writes the rows (one per run and term) with the command, commit, date
and machine columns of docs/studies/.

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

COLUMNS = ("run", "resolution", "numerics", "window_periods", "term", "work_J_per_m", "share",
           "commit", "date", "machine", "command")


def budget_rows(path: Path, p0: float, p1: float) -> list[dict]:
    """The budget of one run file over forcing periods p0-p1, one row per term plus the remainder."""
    ds = read_run(path)
    if ds.attrs.get("model") != "sph":
        raise CampaignError(f"{path}: a {ds.attrs.get('model')!r} run; the energy budget is the SPH solver's")
    period = float(ds.attrs["period"])
    budget = window_budget(read_diagnostics(ds), p0 * period, p1 * period)
    shares = budget.shares()
    base = {"run": path.name, "resolution": ds.attrs.get("resolution", ""), "numerics": _numerics(ds.attrs),
            "window_periods": f"{p0:g}-{p1:g}"}
    rows = [{**base, "term": term, "work_J_per_m": work, "share": shares[term]} for term, work in budget.work.items()]
    rows.append({**base, "term": "energy_change", "work_J_per_m": budget.energy_change,
                 "share": budget.energy_change / budget.frame_work if budget.frame_work else float("nan")})
    rows.append({**base, "term": "remainder", "work_J_per_m": budget.remainder, "share": shares["remainder"]})
    return rows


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
    parser.add_argument("--csv", type=Path, help="also write the rows to this CSV file")
    parser.add_argument("--machine", default="", help="machine description for the CSV's machine column")
    args = parser.parse_args(argv)
    all_rows = []
    for path in args.runs:
        if not path.is_file():
            print(f"energy_budget: {path}: no such file", file=sys.stderr)
            return 2
        try:
            rows = budget_rows(path, *args.window)
        except (CampaignError, KeyError, OSError) as exc:
            print(f"energy_budget: {path}: {exc}", file=sys.stderr)
            return 2
        frame = next(r["work_J_per_m"] for r in rows if r["term"] == "frame")
        print(f"{path.name}  N={rows[0]['resolution']}  periods {rows[0]['window_periods']}  "
              f"frame work {frame:.4g} J/m")
        for r in rows:
            print(f"  {r['term']:22s} {r['work_J_per_m']:+11.4g} J/m  {100 * r['share']:+7.1f} %")
        all_rows.extend(rows)
    if args.csv:
        prov = {**_provenance(), "machine": args.machine}
        tmp = args.csv.with_suffix(args.csv.suffix + ".tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS)
            writer.writeheader()
            for r in all_rows:
                writer.writerow({**r, **prov, "work_J_per_m": f"{r['work_J_per_m']:.6g}", "share": f"{r['share']:.4f}"})
        tmp.replace(args.csv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
