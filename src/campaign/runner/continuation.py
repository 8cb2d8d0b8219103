"""Continued runs (``campaign run --start-from RUN.nc``): start from another run's final state.

The predecessor must be a finished ("ok") run of the same model, tank, gravity, probes and model
settings (SPH: the resolution among them), with its final state: modal, ``end_beta`` and
``end_rate`` in its run file; SPH, the particles in ``RUN.nc.end`` beside it (a checkpoint file,
campaign.io.checkpoint), which the run starts from with its clock at 0. The tank's motion
carries on without a jump (docs/theory.md 3.5): the predecessor ends on its sine
x = A0 sin(theta) with theta = omega0 t_end + phi0 (its start-up ramp finished), so the new run
takes the phase phi = theta (mod 2 pi) and ramps from the old sine A0 sin(omega0 t + phi) to its
own A1 sin(omega1 t + phi) over ``ramp_periods`` of its periods (CONTINUATION_RAMP_PERIODS when
the run's own ramp is 0). x, x' and x'' are continuous at the switch and at the end of the ramp.

The continued run's fingerprint includes the predecessor's (``RunConfig.record``), so a changed
predecessor changes every run continued from it; its run file records ``start_from_run`` (the
predecessor's file name less ``.nc``), ``start_from_fingerprint``, ``start_from_time`` and
``branch`` ("up" or "down": the sweep it belongs to).

A run whose predecessor did not finish is not run: ``campaign run`` writes its run file (no
samples) and status file with the status ``not_run_reason`` gives, so a chain of runs ends at a
failed point with the reason, and every later point says it was not run.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from campaign.config import RunConfig, StartFrom
from campaign.errors import CheckpointError, InputError, RunFileError
from campaign.io.checkpoint import end_state_path, read_checkpoint
from campaign.io.runfile import read_end_state, read_run, scene_from_attrs, settings_from_attrs
from campaign.scene import Sway

__all__ = ["CONTINUATION_RAMP_PERIODS", "CONTINUABLE_MODELS", "continue_from", "start_attrs", "predecessor_failure",
           "not_run_reason"]

CONTINUATION_RAMP_PERIODS = 2.0
"""Forcing periods of the ramp from the predecessor's sine to the new one, when the run sets none."""

CONTINUABLE_MODELS = ("modal", "sph")
"""Models whose runs store a final state to continue from (modal: in the run file; SPH: the
particles in ``RUN.nc.end`` beside it)."""

_OPTION = "--start-from"


def _same(name: str, mine: Any, theirs: Any, path: Path) -> None:
    if mine != theirs:
        raise InputError(_OPTION, str(path), f"must be a run of the same {name}: it has {theirs}, this run {mine}")


def continue_from(config: RunConfig, path: str | Path) -> RunConfig:
    """``config`` started from the final state of the run file at ``path`` (module docstring).

    Raises InputError naming --start-from, the file and what does not match.
    """
    path = Path(path)
    if config.model not in CONTINUABLE_MODELS:
        raise InputError(_OPTION, str(path), f"continues runs of the models {', '.join(CONTINUABLE_MODELS)} "
                                             f"(this run: {config.model})")
    try:
        ds = read_run(path)
    except RunFileError as exc:
        raise InputError(_OPTION, str(path), str(exc)) from None
    attrs = ds.attrs
    if str(attrs["status"]) != "ok":
        raise InputError(_OPTION, str(path), f"must be a finished run (its status: {attrs['status']})")
    _same("model", config.model, str(attrs["model"]), path)
    previous = scene_from_attrs(attrs, ds["probe"].values, ds["probe_x"].values)
    scene = config.scene
    _same("tank (L, H, h)", (scene.tank.length, scene.tank.height, scene.tank.fill_depth),
          (previous.tank.length, previous.tank.height, previous.tank.fill_depth), path)
    _same("gravity", scene.gravity, previous.gravity, path)
    _same("probes", [(p.name, p.x) for p in scene.probes], [(p.name, p.x) for p in previous.probes], path)
    settings = settings_from_attrs(attrs)
    _same("model settings", config.settings.to_dict(), settings, path)
    state = read_end_state(ds) if config.model == "modal" else _sph_end_state(path, attrs)
    if state is None or "fingerprint" not in attrs:
        raise InputError(_OPTION, str(path), "the run file holds no final state (written by an older campaign run?)")
    end = float(attrs["simulated_time"])
    if previous.sway.ramp_duration > end:
        raise InputError(_OPTION, str(path), f"the run ended (t = {end:.6g} s) before its ramp did "
                                             f"({previous.sway.ramp_duration:.6g} s)")
    phase = previous.sway.phase_at(end)
    sway = config.scene.sway
    ramp = sway.ramp_periods if sway.ramp_periods > 0 else CONTINUATION_RAMP_PERIODS
    old = Sway(previous.sway.amplitude_ratio, previous.sway.period, phase=phase)
    new_sway = Sway(sway.amplitude_ratio, sway.period, ramp, phase=phase, previous=old)
    start = StartFrom(run_id=path.name[: -len(".nc")] if path.name.endswith(".nc") else path.name,
                      fingerprint=str(attrs["fingerprint"]), time=end, state=state,
                      branch=_branch(previous.sway, sway, str(attrs.get("branch", "from_rest"))))
    return replace(config, scene=replace(scene, sway=new_sway), start=start)


def _sph_end_state(path: Path, attrs) -> dict[str, Any] | None:
    """An SPH run's final particle state, ``{"sph": state}``, from ``RUN.nc.end`` (None without one)."""
    end = end_state_path(path)
    if not end.is_file():
        return None
    try:
        found = read_checkpoint(end)
    except CheckpointError as exc:
        raise InputError(_OPTION, str(path), str(exc)) from None
    if found.fingerprint != str(attrs.get("fingerprint")):
        raise InputError(_OPTION, str(path), f"its final state {end.name} belongs to another run "
                                             f"(fingerprint {found.fingerprint})")
    return {"sph": found.state}


def _branch(old: Sway, new: Sway, inherited: str) -> str:
    """"up" or "down" by the forcing period, else by the amplitude; ``inherited`` when both are equal."""
    for before, after in ((old.period, new.period), (old.amplitude_ratio, new.amplitude_ratio)):
        if abs(after - before) > 1e-12 * max(abs(before), abs(after)):
            return "up" if after > before else "down"
    return inherited


def predecessor_failure(path: str | Path) -> str | None:
    """The status of the run file at ``path`` when that run did not finish ("ok"), else None.

    A missing or unreadable file raises InputError naming --start-from.
    """
    try:
        status = str(read_run(path).attrs["status"])
    except RunFileError as exc:
        raise InputError(_OPTION, str(path), str(exc)) from None
    return None if status == "ok" else status


def not_run_reason(path: str | Path, status: str) -> str:
    """The status of a run that cannot start because its predecessor (``path``) ended with ``status``."""
    name = Path(path).name
    run_id = name[: -len(".nc")] if name.endswith(".nc") else name
    if status.startswith("not run:"):
        return f"not run: the chain ended before {run_id} ({status[len('not run: '):]})"
    return f"not run: the run it continues, {run_id}, ended with: {status}"


def start_attrs(config: RunConfig) -> dict[str, Any]:
    """Run-file attributes of a continued run's provenance (empty for a run from rest)."""
    if config.start is None:
        return {}
    prev = config.scene.sway.previous
    return {"start_from_run": config.start.run_id, "start_from_fingerprint": config.start.fingerprint,
            "start_from_time": config.start.time,
            "start_from_period_ratio": prev.period / config.scene.natural_period(1),
            "start_from_amplitude": prev.amplitude_ratio, "branch": config.start.branch}
