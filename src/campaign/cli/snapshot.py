"""``campaign snapshot``: draw or export the particle snapshots of an SPH run.

``campaign snapshot RUN.snap.nc --time t --out fig.png`` draws the snapshot nearest ``t``
(coloured by pressure, with the tank outline); ``--out fig.vtu`` writes it for ParaView;
``--out all.pvd`` writes every snapshot as a ParaView time series (.pvd + one .vtu each).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from campaign.errors import InputError
from campaign.io.snapshots import read_snapshots, select_snapshot, write_pvd, write_vtu
from campaign.cli import COMMANDS

__all__ = ["register"]

FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def register(subparsers) -> None:
    p = subparsers.add_parser("snapshot", help=COMMANDS["snapshot"], description=__doc__.split("\n\n")[0])
    p.add_argument("snapshots", type=Path, metavar="RUN.snap.nc", help="snapshot file written by campaign run --snapshots")
    p.add_argument("--time", type=float, help="simulated time (s) of the snapshot (not needed for .pvd)")
    p.add_argument("--out", type=Path, required=True, help="fig.png|.pdf|.svg, snap.vtu, or all.pvd")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    suffix = args.out.suffix.lower()
    allowed = FIGURE_SUFFIXES + (".vtu", ".pvd")
    if suffix not in allowed:
        raise InputError("--out", str(args.out), f"must end in one of {', '.join(allowed)}")
    ds = read_snapshots(args.snapshots)
    if suffix == ".pvd":
        write_pvd(ds, args.out)
        print(f"{args.out}: {ds.sizes['snapshot']} snapshots")
        return 0
    if args.time is None:
        raise InputError("--time", None, f"is required for {suffix} output")
    snap = select_snapshot(ds, args.time)
    if suffix == ".vtu":
        write_vtu(snap, args.out)
    else:
        from campaign.figures.snapshot import draw_snapshot, save_figure

        save_figure(draw_snapshot(snap), args.out)
    print(f"{args.out}: snapshot at t = {float(snap['time']):.6g} s")
    return 0
