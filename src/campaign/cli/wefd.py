"""``campaign wefd``: reduce run files into a WEFD table (netCDF plus CSV beside it).

``campaign wefd RUN.nc [RUN.nc ...] --out wefd.nc`` takes the maxima of every probe after
``--transient-periods`` forcing periods, labels each run's regime from ``--probe`` and writes the
WEFD table of docs/data.md atomically, with xarray + dask. A folder stands for every run file below
it (a campaign's ``results/<name>/runs/``); ``--model`` keeps one model's runs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from campaign.analysis.reduction import SCHEDULERS, reduce_campaign
from campaign.analysis.wefd import DEFAULT_PROBE, MAXIMA_METHODS
from campaign.analysis.window import DEFAULT_TRANSIENT_PERIODS
from campaign.io.runfile import MODELS
from campaign.cli.options import nonnegative_float, positive_int
from campaign.errors import InputError
from campaign.cli import COMMANDS

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser("wefd", help=COMMANDS["wefd"], description=__doc__.split("\n\n")[0])
    p.add_argument("runs", type=Path, nargs="+", metavar="RUN.nc",
                   help="run files, or folders searched at any depth for run files (e.g. results/default/runs)")
    p.add_argument("--model", choices=MODELS,
                   help="reduce only the runs of this model (needed where a folder holds several models at one point)")
    p.add_argument("--out", type=Path, required=True, help="WEFD table to write (.nc; a .csv is written beside it)")
    p.add_argument("--transient-periods", type=nonnegative_float, default=DEFAULT_TRANSIENT_PERIODS,
                   help="forcing periods skipped before the window (default %(default)g)")
    p.add_argument("--method", choices=MAXIMA_METHODS, default="per_period",
                   help="maxima: one per forcing period, or every prominent local peak (default %(default)s)")
    p.add_argument("--probe", default=DEFAULT_PROBE, help="probe whose series labels the regime (default %(default)s)")
    p.add_argument("--workers", type=positive_int, default=2, help="dask workers (default %(default)d)")
    p.add_argument("--scheduler", choices=SCHEDULERS, default="threads", help="dask scheduler (default %(default)s)")
    p.add_argument("--no-csv", action="store_true", help="write the netCDF table only")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    if args.out.suffix.lower() != ".nc":
        raise InputError("--out", str(args.out), "must end in .nc")
    table = reduce_campaign(
        args.runs, args.out, args.transient_periods, args.method, probe=args.probe,
        workers=args.workers, scheduler=args.scheduler, csv=not args.no_csv, model=args.model,
    )
    failed = int((table["status"] != "ok").sum())
    print(f"{args.out}: {table.sizes['amplitude']} amplitudes x {table.sizes['period_ratio']} period ratios "
          f"x {table.sizes['probe']} probes, {failed} failed run(s)")
    return 0
