"""One scene end to end at one model: configuration -> model -> run file, status file, snapshots.

``run_scene`` is what ``campaign run`` calls. Outputs, all written atomically beside ``out``:

- ``RUN.nc``: the probe series (schema in campaign.io.runfile), with the resolved configuration,
  the run's status, wall time, steps and (SPH) particle count, c0 check and diagnostics; written
  after the snapshots and before the status file, so a complete run file means a complete run;
- ``RUN.status.json``: "ok" or the failure reason, for every run (campaign.io.status);
- ``RUN.snap.nc`` (and ``RUN.snap.pvd`` + ``.vtu`` files with VTK output) for SPH snapshots;
- ``RUN.nc.ckpt`` while an SPH run is under way; removed once the run file is written.
"""

from __future__ import annotations

import logging
import time as _time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from campaign.config import RunConfig, RunControls, build_run_config, settings_from_dict
from campaign.errors import InputError, RunFileError
from campaign.io.atomic import ensure_writable_folder
from campaign.io.checkpoint import checkpoint_path, remove_checkpoint
from campaign.io.runfile import build_run_dataset, read_run, scene_from_attrs, settings_from_attrs, write_netcdf
from campaign.io.snapshots import build_snapshot_dataset, snapshot_path, write_pvd, write_snapshots
from campaign.io.status import status_path, write_status
from campaign.runner.continuation import start_attrs
from campaign.runner.models import ModelOutput, ProgressCallback, run_linear, run_modal
from campaign.runner.sph import run_sph

__all__ = ["RunOutcome", "run_scene", "config_from_run_file", "apply_threads"]

log = logging.getLogger(__name__)

ATTRIBUTE_UNITS = {
    "duration": "s", "output_interval": "s", "simulated_time": "s", "wall_time": "s (wall clock, all sessions)",
    "cpu_time": "s (process CPU of the solver, all sessions; absent when resumed from a checkpoint without it)",
    "resumed_from_time": "s", "failure_time": "s", "c0": "m s-1", "max_speed": "m s-1",
}
"""Units of the run-file attributes that have one (named in the file's ``comment``)."""


@dataclass(frozen=True)
class RunOutcome:
    """Where the outputs went and how the run ended (``status`` "ok" or the failure reason)."""

    path: Path
    status_path: Path
    snapshot_path: Path | None
    status: str
    steps: int
    wall_time: float

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def apply_threads(threads: int | None) -> None:
    """Set numba's thread count (Snakemake sets OMP_NUM_THREADS, which numba does not read)."""
    if threads is None:
        return
    import numba

    limit = numba.config.NUMBA_NUM_THREADS
    if not 1 <= threads <= limit:
        raise InputError("--threads", threads, f"must be an integer in [1, {limit}] (numba's thread limit)")
    numba.set_num_threads(threads)


def config_from_run_file(path: str | Path, options: dict[str, Any] | None = None,
                         numerics: dict[str, dict[str, Any]] | None = None, continued: bool = False) -> RunConfig:
    """The configuration a run file recorded, with ``options``/``numerics`` applied on top.

    A continued run's file is refused unless ``continued`` (the caller continues it again from
    its predecessor: campaign.runner.continuation); the configuration returned starts from rest.
    """
    try:
        ds = read_run(path)
    except RunFileError as exc:
        raise InputError("--from", str(path), str(exc)) from None
    attrs = ds.attrs
    if "start_from_fingerprint" in attrs and not continued:
        raise InputError("--from", str(path), f"is a run continued from {attrs.get('start_from_run')}: give "
                                              "--start-from with its predecessor's run file too")
    for key in ("duration_periods", "samples_per_period"):
        if key not in attrs:
            raise InputError("--from", str(path), f"the run file lacks the attribute {key!r} (not written by campaign run)")
    model = str(attrs["model"])
    base = RunConfig(
        model=model,
        scene=scene_from_attrs(attrs, ds["probe"].values, ds["probe_x"].values),
        settings=settings_from_dict(model, settings_from_attrs(attrs)),
        periods=float(attrs["duration_periods"]),
        samples_per_period=int(attrs["samples_per_period"]),
    )
    return build_run_config(options or {}, numerics, base=base)


def _run_model(config: RunConfig, out: Path, controls: RunControls, progress: ProgressCallback | None,
               stopping: Any = None) -> ModelOutput:
    if config.model == "sph":
        return run_sph(config, out, controls, progress, stopping)
    result = run_linear(config) if config.model == "linear" else run_modal(config)
    if stopping is not None:
        from campaign.runner.adaptive import truncate_at_stop

        result = truncate_at_stop(config, result, stopping)
    return result


def _write_snapshots(config: RunConfig, out: Path, result: ModelOutput, vtk: bool) -> Path | None:
    if not result.snapshots:
        return None
    scene = config.scene
    attrs = {
        "model": config.model, "run_file": out.name, "amplitude": scene.sway.amplitude_ratio,
        "period_ratio": scene.period_ratio, "period": scene.sway.period, "output_interval": config.output_interval,
        "tank_length": scene.tank.length,
        "tank_height": scene.tank.height, "fill_depth": scene.tank.fill_depth,
        "resolution": config.settings.resolution, "density": config.settings.density,
    }
    ds = build_snapshot_dataset(
        [s["time"] for s in result.snapshots], [s["requested"] for s in result.snapshots],
        [s["particles"] for s in result.snapshots], attrs,
    )
    ds = ds.assign_coords(tank_x=("snapshot", scene.tank_displacement(ds["time"].values), {
        "long_name": "sway displacement of the tank at the snapshot, positive to the right", "units": "m"}))
    path = write_snapshots(ds, snapshot_path(out))
    if vtk:
        write_pvd(ds, path.with_name(path.name[: -len(".nc")] + ".pvd"))
    return path


def run_scene(config: RunConfig, out: str | Path, controls: RunControls | None = None,
              progress: ProgressCallback | None = None, extra_attrs: dict[str, Any] | None = None,
              stopping: Any = None, not_run: str | None = None) -> RunOutcome:
    """Run ``config`` and write its outputs beside ``out`` (see the module docstring).

    ``not_run`` (a status, "not run: ..."): run nothing and write a run file without samples and
    a status file with that status (a chain point whose predecessor failed).

    ``extra_attrs`` (str/number values) are added to the run file's and status file's attributes:
    provenance that does not change the series, such as the automatic fidelity choice.
    ``stopping`` (a campaign.analysis.stopping.StoppingRule, see campaign.runner.adaptive) ends
    the run once its WEFD answer has converged; its ``max_periods`` becomes the run's duration.

    A model failure (SPH divergence, modal blow-up) is not an exception: the run file and the
    status file record it, and the outcome's ``status`` says why; the caller decides the exit code.
    """
    controls = controls or RunControls()
    out = ensure_writable_folder(Path(out), "--out")
    apply_threads(controls.threads)
    start = _time.monotonic()
    if stopping is not None:
        from campaign.runner.adaptive import rule_for

        stopping = rule_for(config, stopping)
    if not_run is not None:
        result = ModelOutput(time=np.empty(0), eta=np.empty((len(config.scene.probes), 0)), status=not_run)
    else:
        result = _run_model(config, out, controls, progress, stopping)
    wall = float(result.attrs.pop("wall_time", _time.monotonic() - start))
    attrs = {
        "duration_periods": config.periods,
        "duration": config.duration,
        "samples_per_period": config.samples_per_period,
        "output_interval": config.output_interval,
        "simulated_time": float(result.time[-1]) if result.time.size else 0.0,
        "steps": result.steps,
        "wall_time": wall,
        "fingerprint": config.fingerprint(),
        **start_attrs(config),
        **(extra_attrs or {}),
        **result.attrs,
    }
    units = "; ".join(f"{k} in {u}" for k, u in ATTRIBUTE_UNITS.items() if k in attrs)
    attrs["comment"] = f"run attributes: {units}; ratios are dimensionless"
    end_state = None
    if result.state is not None and result.status == "ok":
        end_state = {name: values[:, -1] for name, values in result.state.items()}
    ds = build_run_dataset(
        config.scene, config.model, result.time, result.eta, settings=config.settings.to_dict(),
        status=result.status, extra_attrs=attrs, diagnostics=result.diagnostics, end_state=end_state,
    )
    snap = _write_snapshots(config, out, result, controls.vtk)
    write_netcdf(ds, out)
    record = {"status": result.status, "model": config.model, "run_file": out.name, **attrs}
    spath = write_status(status_path(out), record)
    remove_checkpoint(checkpoint_path(out))
    if result.status == "ok":
        log.info("%s run done: %s (%d steps, %.1f s wall)", config.model, out, result.steps, wall)
    else:
        log.error("%s run failed (%s); wrote %s and %s", config.model, result.status, out, spath)
    return RunOutcome(path=out, status_path=spath, snapshot_path=snap, status=result.status,
                      steps=result.steps, wall_time=wall)
