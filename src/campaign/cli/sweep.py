"""``campaign sweep``: run or resume a Snakemake campaign safely (the documented campaign command).

    campaign sweep --configfile config/config.yaml --cores 2 --report report.html

Restarting the same command after any interruption (even a SIGKILL of Snakemake and its jobs)
finishes the campaign without redoing completed runs: a stale Snakemake lock is removed only
once no campaign process lives in the directory, incomplete jobs rerun and interrupted runs
continue from their checkpoints (campaign.sweep). Exit status: Snakemake's; 2 when the campaign
is still running elsewhere or an option is wrong.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from campaign.sweep import SweepOptions, run_sweep
from campaign.cli import COMMANDS
from campaign.cli.options import positive_int

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep",
        help=COMMANDS["sweep"],
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("--configfile", type=Path, required=True, metavar="FILE.yaml",
                   help="the campaign file (e.g. config/config.yaml, config/example.yaml): the whole campaign, "
                        "nothing else is merged in; its results go to results/<name>/")
    p.add_argument("--snakefile", type=Path, default=Path("Snakefile"), help="workflow (default ./Snakefile)")
    p.add_argument("--directory", type=Path, default=Path("."),
                   help="working directory: results/ and .snakemake/ go there (default .)")
    p.add_argument("--cores", type=positive_int, default=2, help="CPU cores Snakemake may use (default 2)")
    p.add_argument("--report", type=Path, metavar="FILE.html", help="also build the HTML report at FILE.html")
    p.add_argument("-n", "--dry-run", action="store_true", help="only show what would run")
    p.add_argument("snakemake_args", nargs=argparse.REMAINDER, metavar="-- ARGS",
                   help="further Snakemake arguments after --")
    p.set_defaults(func=_main)


def _main(args: argparse.Namespace) -> int:
    extra = [a for a in args.snakemake_args if a != "--"]
    options = SweepOptions(snakefile=args.snakefile, configfile=args.configfile, directory=args.directory,
                           cores=args.cores, report=args.report, dry_run=args.dry_run, extra=tuple(extra))
    return run_sweep(options)
