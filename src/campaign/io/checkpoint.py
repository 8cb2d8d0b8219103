"""Checkpoints: a run's full solver state in ``RUN.nc.ckpt``, written atomically.

The file is a NumPy ``.npz`` archive (no pickles): every array keeps its dtype and bytes, so a
run resumed from it continues bit for bit. It holds

- ``state/<key>``: the solver's ``get_state()`` dict (arrays, numbers, strings; nested dicts
  flattened with ``/``),
- ``extra/<key>``: arrays the runner carries across a restart (the particle snapshots so far),
- ``__meta__``: JSON with the run configuration's fingerprint and record, the simulated time,
  steps, wall time spent so far, and the Python type of every scalar.

A checkpoint is only used by a run with the same fingerprint; another one is refused with the
settings that differ, so a changed setting never silently continues an old run.
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from campaign import __version__
from campaign.errors import CheckpointError
from campaign.io.atomic import write_atomic

__all__ = [
    "Checkpoint",
    "checkpoint_path",
    "end_state_path",
    "write_checkpoint",
    "read_checkpoint",
    "load_checkpoint_for",
    "record_differences",
    "remove_checkpoint",
]

FORMAT = "campaign-checkpoint-1"
_SCALARS = {"int": int, "float": float, "bool": bool, "str": str}


@dataclass
class Checkpoint:
    """A checkpoint read back: ``state`` as the solver gave it, ``extra`` arrays, ``info`` numbers."""

    fingerprint: str
    record: dict[str, Any]
    state: dict[str, Any]
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)


def end_state_path(run_path: str | Path) -> Path:
    """``RUN.nc`` -> ``RUN.nc.end``: an SPH run's final state (a checkpoint file), from which
    ``campaign run --start-from RUN.nc`` continues it."""
    run_path = Path(run_path)
    return run_path.with_name(run_path.name + ".end")


def checkpoint_path(run_path: str | Path) -> Path:
    """``RUN.nc`` -> ``RUN.nc.ckpt`` (beside the run file)."""
    run_path = Path(run_path)
    return run_path.with_name(run_path.name + ".ckpt")


def _flatten(prefix: str, values: Mapping[str, Any], arrays: dict[str, np.ndarray], kinds: dict[str, str]) -> None:
    for key, value in values.items():
        if "/" in key:
            raise CheckpointError(f"state key {key!r} contains '/', which checkpoints reserve")
        name = f"{prefix}/{key}"
        if isinstance(value, Mapping):
            _flatten(name, value, arrays, kinds)
        elif isinstance(value, np.ndarray):
            if value.dtype.hasobject:
                raise CheckpointError(f"state {name!r} is an object array, which cannot be stored exactly")
            arrays[name] = value
        elif isinstance(value, (bool, int, float, str)):
            kinds[name] = type(value).__name__
            arrays[name] = np.asarray(value)
        elif isinstance(value, np.generic):
            arrays[name] = np.asarray(value)
            kinds[name] = "numpy"
        else:
            raise CheckpointError(f"state {name!r} has type {type(value).__name__}, which checkpoints cannot store")


def _unflatten(arrays: Mapping[str, np.ndarray], prefix: str, kinds: Mapping[str, str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, value in arrays.items():
        if not name.startswith(prefix + "/"):
            continue
        parts = name[len(prefix) + 1:].split("/")
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        kind = kinds.get(name)
        if kind in _SCALARS:
            node[parts[-1]] = _SCALARS[kind](value.item())
        elif kind == "numpy":
            node[parts[-1]] = value[()]
        else:
            node[parts[-1]] = value
    return out


def write_checkpoint(
    path: str | Path,
    fingerprint: str,
    record: Mapping[str, Any],
    state: Mapping[str, Any],
    extra: Mapping[str, np.ndarray] | None = None,
    info: Mapping[str, Any] | None = None,
) -> Path:
    """Write a checkpoint atomically (a killed write leaves the previous checkpoint intact)."""
    arrays: dict[str, np.ndarray] = {}
    kinds: dict[str, str] = {}
    _flatten("state", state, arrays, kinds)
    _flatten("extra", dict(extra or {}), arrays, kinds)
    meta = {
        "format": FORMAT,
        "fingerprint": fingerprint,
        "record": record,
        "info": dict(info or {}),
        "kinds": kinds,
        "campaign_version": __version__,
        "saved_at": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
    arrays["__meta__"] = np.asarray(json.dumps(meta, sort_keys=True, default=str))

    def _write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)

    return write_atomic(Path(path), _write)


def read_checkpoint(path: str | Path) -> Checkpoint:
    """Read a checkpoint; CheckpointError if it is not one or cannot be read."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {name: npz[name] for name in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise CheckpointError(f"checkpoint {path} cannot be read ({exc}); remove it or pass --restart") from None
    try:
        meta = json.loads(str(arrays.pop("__meta__")))
        if meta.get("format") != FORMAT:
            raise ValueError(f"format {meta.get('format')!r}")
    except (KeyError, ValueError) as exc:
        raise CheckpointError(f"{path} is not a campaign checkpoint ({exc}); remove it or pass --restart") from None
    kinds = meta["kinds"]
    return Checkpoint(
        fingerprint=meta["fingerprint"],
        record=meta["record"],
        state=_unflatten(arrays, "state", kinds),
        extra=_unflatten(arrays, "extra", kinds),
        info=meta["info"],
    )


def _flat_record(prefix: str, value: Any, out: dict[str, Any]) -> None:
    if isinstance(value, Mapping):
        for key, item in value.items():
            _flat_record(f"{prefix}.{key}" if prefix else str(key), item, out)
    else:
        out[prefix] = value


def record_differences(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """``key: old -> new`` for every setting that differs between two configuration records."""
    a: dict[str, Any] = {}
    b: dict[str, Any] = {}
    _flat_record("", json.loads(json.dumps(old, default=str)), a)
    _flat_record("", json.loads(json.dumps(new, default=str)), b)
    return [f"{k}: {a.get(k, '(absent)')!r} -> {b.get(k, '(absent)')!r}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]


def load_checkpoint_for(path: str | Path, fingerprint: str, record: Mapping[str, Any]) -> Checkpoint | None:
    """The checkpoint at ``path`` if it belongs to this configuration; None if there is none.

    Raises CheckpointError, listing the settings that differ, when it comes from another run.
    """
    path = Path(path)
    if not path.exists():
        return None
    ckpt = read_checkpoint(path)
    if ckpt.fingerprint != fingerprint:
        diffs = record_differences(ckpt.record, record) or [f"fingerprint {ckpt.fingerprint} -> {fingerprint}"]
        shown = "; ".join(diffs[:6]) + (f"; and {len(diffs) - 6} more" if len(diffs) > 6 else "")
        raise CheckpointError(
            f"checkpoint {path} belongs to a run with other settings ({shown}); "
            "refusing to continue it: remove it or pass --restart"
        )
    return ckpt


def remove_checkpoint(path: str | Path) -> None:
    """Delete a checkpoint (once its run file is written) and the temporaries killed writers left."""
    path = Path(path)
    path.unlink(missing_ok=True)
    for stale in path.parent.glob(f".{path.name}.*.tmp"):
        stale.unlink(missing_ok=True)
