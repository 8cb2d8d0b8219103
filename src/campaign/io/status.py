"""Status file: one small JSON beside every run file saying how the run ended.

``RUN.nc`` -> ``RUN.status.json`` with ``status`` ("ok" or the reason the run stopped), the
model, the simulated time reached, steps, wall time, and for a failure the time, step and
particle where it happened. A campaign lists failed points from these files without opening the
netCDF; the file is written (atomically) after the run file, for every run, failed or not.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

from campaign.errors import RunFileError
from campaign.io.atomic import write_atomic

__all__ = ["status_path", "write_status", "read_status"]


def status_path(run_path: str | Path) -> Path:
    """``RUN.nc`` -> ``RUN.status.json``."""
    run_path = Path(run_path)
    stem = run_path.name[:-3] if run_path.name.endswith(".nc") else run_path.name
    return run_path.with_name(stem + ".status.json")


def write_status(path: str | Path, status: Mapping[str, Any]) -> Path:
    """Write the status mapping as indented JSON, atomically."""
    if "status" not in status:
        raise RunFileError("a status record needs a 'status' entry")
    text = json.dumps(dict(status), indent=2, sort_keys=True, default=str) + "\n"
    return write_atomic(Path(path), lambda tmp: tmp.write_text(text))


def read_status(path: str | Path) -> dict[str, Any]:
    """Read a status file; RunFileError if it is missing or not a status record."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise RunFileError(f"status file {path} cannot be read ({exc})") from None
    if not isinstance(data, dict) or "status" not in data:
        raise RunFileError(f"{path} is not a run status file")
    return data
