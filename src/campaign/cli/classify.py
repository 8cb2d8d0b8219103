"""``campaign classify``: the dynamical regime of one run and the features that decided it.

``campaign classify RUN.nc [--probe eta5] [--transient-periods 80] [--json]`` prints the label and
its features (spectral line amplitudes, background share, stroboscopic spread and clusters);
``--json`` prints one JSON object with the label under ``regime``.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
from pathlib import Path

from campaign.analysis.regimes import classify
from campaign.analysis.wefd import DEFAULT_PROBE, first_natural_period, run_probe_index
from campaign.analysis.window import DEFAULT_TRANSIENT_PERIODS
from campaign.cli.options import nonnegative_float
from campaign.io import read_run
from campaign.cli import COMMANDS

__all__ = ["register"]

log = logging.getLogger(__name__)


def register(subparsers) -> None:
    p = subparsers.add_parser("classify", help=COMMANDS["classify"], description=__doc__.split("\n\n")[0])
    p.add_argument("run", type=Path, metavar="RUN.nc", help="run file")
    p.add_argument("--probe", default=DEFAULT_PROBE, help="probe series to classify (default %(default)s)")
    p.add_argument("--transient-periods", type=nonnegative_float, default=DEFAULT_TRANSIENT_PERIODS,
                   help="forcing periods skipped before the window (default %(default)g)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=main)


def _plain(value):
    """JSON-safe value: non-finite floats become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def main(args: argparse.Namespace) -> int:
    ds = read_run(args.run)
    index = run_probe_index(ds, args.probe)
    if ds.attrs["status"] != "ok":
        log.warning("%s: run status is %r; classifying the series it kept", args.run, ds.attrs["status"])
    eta = ds["eta"].transpose("probe", "time").values[index]
    result = classify(ds["time"].values, eta, float(ds.attrs["period"]), first_natural_period(ds.attrs),
                      args.transient_periods)
    if args.json:
        print(json.dumps({
            "regime": result.label,
            "run": str(args.run),
            "probe": args.probe,
            "features": {k: _plain(v) for k, v in result.features.items()},
            "thresholds": result.thresholds.to_dict(),
        }, sort_keys=True, allow_nan=False))
        return 0
    print(f"{args.run} {args.probe}: {result.label}")
    for key, value in result.features.items():
        print(f"  {key}: {value:.6g}" if isinstance(value, float) else f"  {key}: {value}")
    return 0
