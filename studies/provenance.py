"""Where a study table's rows came from, and writing the table: shared by the scripts in studies/.

Every row of a docs/studies/*.csv table carries the commit, date, machine and command that produced
it (studies/README.md); ``git_commit`` gives the first, ``stamp`` appends all four to a table's
rows, ``write_rows`` writes a whole table without leaving a partial file behind
(campaign.io.atomic).
"""

from __future__ import annotations

import argparse
import csv
import subprocess
from datetime import date
from pathlib import Path

from campaign.io.atomic import write_atomic

REPO = Path(__file__).resolve().parents[1]
MACHINE = "2-core shared x86_64 development box"
"""The default machine column: the development box these studies' numbers were measured on."""


def git_commit() -> str:
    """Short hash of the repository's HEAD, or "unknown" outside a git clone."""
    out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True)
    return out.stdout.strip() or "unknown"


def stamp(rows: list[dict], command: str, commit: str) -> list[dict]:
    """``rows`` with the provenance columns appended: ``commit``, today's ``date``, ``MACHINE`` and
    ``command``."""
    today = date.today().isoformat()
    return [{**row, "commit": commit, "date": today, "machine": MACHINE, "command": command} for row in rows]


def write_rows(path: Path, rows: list[dict]) -> None:
    """Write ``rows`` (dicts with the same keys, in column order) to the CSV ``path`` with a header,
    through a temporary file renamed into place."""
    def write(tmp: Path) -> None:
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)

    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, write)


def number_list(kind: type, low: float, high: float):
    """An argparse ``type``: comma-separated numbers of ``kind`` in (``low``, ``high``], or a usage
    error naming the value and the allowed range."""
    def parse(text: str) -> list:
        try:
            values = [kind(part) for part in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: must be comma-separated {kind.__name__} values") from None
        bad = [v for v in values if not low < v <= high]
        if bad:
            raise argparse.ArgumentTypeError(f"{text!r}: {bad[0]} is outside the allowed range ({low:g}, {high:g}]")
        return values

    return parse
