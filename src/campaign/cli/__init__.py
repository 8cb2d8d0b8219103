"""``campaign`` console script: a thin layer that parses options and calls the library.

Each subcommand lives in its own module under ``campaign.cli`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int`` as the handler.
Only the module of the command being run is imported (the models pull in numba, scipy and dask,
which would otherwise cost every call, ``--help`` included, seconds of start-up).
Errors raised on purpose (``campaign.errors.CampaignError``) are printed as one line naming the
option or field, and the process exits with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from campaign import __version__
from campaign.errors import CampaignError

__all__ = ["main", "build_parser", "COMMANDS"]

COMMANDS: dict[str, str] = {
    "run": "run one scene with one model into a run file",
    "snapshot": "draw or export SPH particle snapshots",
    "sweep": "run or resume a Snakemake campaign (safe after a kill)",
    "wefd": "reduce run files into a WEFD table",
    "classify": "label the regime of one run",
    "periods": "natural sloshing periods and the critical depth ratio",
    "theory": "theory WEFD curves: linear, duffing or modal",
    "fidelity": "which model a scene needs (automatic fidelity choice) and why",
}
"""Subcommand (= module under ``campaign.cli``) and its one-line help, in the order ``--help`` lists them."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line: ``campaign <cmd>: error: <option>: <message>``."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def _requested_command(argv: list[str]) -> str | None:
    """The subcommand named in ``argv`` (the first word that is one), or None."""
    return next((word for word in argv if word in COMMANDS), None)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser with ``command``'s module registered, or every command listed (none imported)."""
    parser = _Parser(
        prog="campaign",
        description="Sloshing parameter campaigns in a swaying 2D tank: theory, SPH, WEFD tables.",
    )
    parser.add_argument("--version", action="version", version=f"campaign {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages to stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, summary in COMMANDS.items():
        if name == command:
            importlib.import_module(f"campaign.cli.{name}").register(sub)
        else:
            sub.add_parser(name, help=summary, add_help=False)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(_requested_command(argv))
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format="%(levelname)s %(name)s: %(message)s",
        stream=sys.stderr,
    )
    try:
        return int(args.func(args) or 0)
    except CampaignError as exc:
        print(f"campaign {args.command}: error: {exc}", file=sys.stderr)
        return 2
