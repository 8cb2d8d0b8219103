"""``campaign`` console script: a thin layer that parses options and calls the library.

Each subcommand lives in its own module under ``campaign.cli`` and exposes
``register(subparsers)``, which adds its parser and sets ``func(args) -> int`` as the handler.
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

__all__ = ["main", "build_parser", "COMMAND_MODULES"]

COMMAND_MODULES: tuple[str, ...] = ("run", "snapshot", "sweep", "wefd", "classify", "periods", "theory", "fidelity")
"""Subcommand modules, in the order ``--help`` lists them."""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line: ``campaign <cmd>: error: <option>: <message>``."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="campaign",
        description="Sloshing parameter campaigns in a swaying 2D tank: theory, SPH, WEFD tables.",
    )
    parser.add_argument("--version", action="version", version=f"campaign {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages to stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"campaign.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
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
