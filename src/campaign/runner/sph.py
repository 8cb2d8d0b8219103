"""The SPH model of ``campaign run``: the solver loop with checkpoints, snapshots and progress.

``Simulation.advance`` calls back every few steps; the callback (``_Driver``) takes the particle
snapshots that fall due, writes a checkpoint every ``checkpoint_every`` simulated seconds (or
every ``checkpoint_wall`` wall seconds) and reports progress. It only reads the solver, so where
and how often it runs never changes the results: a run resumed from a checkpoint continues from
the same state at the same step and gives the same series bit for bit (one thread).
"""

from __future__ import annotations

import logging
import math
import time as _time
from pathlib import Path
from typing import Any

import numpy as np

from campaign.config import RunConfig, RunControls
from campaign.errors import CheckpointError, SolverDivergence
from campaign.io.checkpoint import Checkpoint, checkpoint_path, load_checkpoint_for, write_checkpoint
from campaign.io.snapshots import PARTICLE_FIELDS
from campaign.runner.models import ModelOutput, ProgressCallback, ProgressInfo

__all__ = ["run_sph"]

log = logging.getLogger(__name__)


def _snapshots_to_arrays(snaps: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Snapshots taken so far as stacked arrays, for the checkpoint's ``extra`` part."""
    if not snaps:
        return {}
    out = {
        "snapshot_time": np.array([s["time"] for s in snaps]),
        "snapshot_requested": np.array([s["requested"] for s in snaps]),
    }
    for name in PARTICLE_FIELDS:
        out[f"snapshot_{name}"] = np.stack([s["particles"][name] for s in snaps])
    return out


def _snapshots_from_arrays(extra: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    if "snapshot_time" not in extra:
        return []
    return [
        {
            "time": float(t),
            "requested": float(r),
            "particles": {name: extra[f"snapshot_{name}"][k] for name in PARTICLE_FIELDS},
        }
        for k, (t, r) in enumerate(zip(extra["snapshot_time"], extra["snapshot_requested"]))
    ]


class _Driver:
    """Progress callback of ``Simulation.advance``: snapshots, checkpoints, progress reports."""

    def __init__(self, config: RunConfig, controls: RunControls, ckpt: Path, progress: ProgressCallback | None,
                 snapshots: list[dict[str, Any]], wall_before: float, resumed_at: float):
        self.config = config
        self.controls = controls
        self.ckpt = ckpt
        self.progress = progress
        self.snapshots = snapshots
        taken = {s["requested"] for s in snapshots}
        self.pending = [t for t in controls.snapshot_times if t not in taken]
        self.wall_before = wall_before
        self.resumed_at = resumed_at
        self.start = _time.monotonic()
        self.last_checkpoint_wall = self.start
        every = controls.checkpoint_every
        self.next_checkpoint = (math.floor(resumed_at / every) + 1) * every if every else math.inf

    @property
    def wall(self) -> float:
        """Wall seconds spent in this process."""
        return _time.monotonic() - self.start

    def __call__(self, sim: Any) -> None:
        t = float(sim.time)
        while self.pending and t >= self.pending[0]:
            requested = self.pending.pop(0)
            parts = sim.particles()
            self.snapshots.append({
                "time": t, "requested": requested,
                "particles": {name: np.array(parts[name], dtype=float) for name in PARTICLE_FIELDS},
            })
            log.info("snapshot at t = %.6g s (asked for %.6g s)", t, requested)
        now = _time.monotonic()
        by_time = t >= self.next_checkpoint
        by_wall = self.controls.checkpoint_every is None and now - self.last_checkpoint_wall >= self.controls.checkpoint_wall
        if (by_time or by_wall) and t < self.config.duration:
            self.checkpoint(sim)
            self.last_checkpoint_wall = now
            if by_time:
                every = self.controls.checkpoint_every
                self.next_checkpoint = (math.floor(t / every) + 1) * every
        if self.progress is not None:
            self.progress(ProgressInfo(time=t, t_end=self.config.duration, steps=int(sim.steps), wall=self.wall,
                                       resumed_at=self.resumed_at))

    def checkpoint(self, sim: Any) -> None:
        write_checkpoint(
            self.ckpt,
            fingerprint=self.config.fingerprint(),
            record=self.config.record(),
            state=sim.get_state(),
            extra=_snapshots_to_arrays(self.snapshots),
            info={"time": float(sim.time), "steps": int(sim.steps), "wall_time": self.wall_before + self.wall},
        )
        log.debug("checkpoint at t = %.6g s, step %d -> %s", sim.time, sim.steps, self.ckpt)


def _load(config: RunConfig, controls: RunControls, ckpt: Path) -> Checkpoint | None:
    """The checkpoint to resume from, following ``controls.resume``."""
    if controls.resume == "never":
        if ckpt.exists():
            log.info("starting over: ignoring the checkpoint %s", ckpt)
        return None
    found = load_checkpoint_for(ckpt, config.fingerprint(), config.record())
    if found is None and controls.resume == "always":
        raise CheckpointError(f"--resume: no checkpoint {ckpt} to continue from")
    return found


def _c0_check(sim: Any, diagnostics: dict[str, np.ndarray]) -> dict[str, Any]:
    """The weakly compressible check: c0 against 10 max|u| and max|drho/rho0| against 1%."""
    c0 = float(sim.c0)
    speed = float(np.max(diagnostics["max_speed"])) if diagnostics["max_speed"].size else 0.0
    drho = float(np.max(diagnostics["max_density_deviation"])) if diagnostics["max_density_deviation"].size else 0.0
    ok = 10.0 * speed <= c0 and drho <= 0.01
    return {
        "c0": c0,
        "max_speed": speed,
        "max_density_deviation": drho,
        "mach_number": speed / c0,
        "c0_check": "ok" if ok else "violated: needs c0 >= 10 max|u| and max|drho/rho0| <= 0.01",
    }


def run_sph(config: RunConfig, out: Path, controls: RunControls, progress: ProgressCallback | None = None) -> ModelOutput:
    """Run the SPH solver to ``config.duration``, resuming from ``RUN.nc.ckpt`` when allowed.

    A SolverDivergence ends the run with ``status`` set to its reason and the series up to then.
    """
    from campaign.sph.solver import Simulation

    ckpt_path = checkpoint_path(out)
    found = _load(config, controls, ckpt_path)
    if found is not None:
        sim = Simulation.from_state(config.scene, config.settings, config.output_interval, found.state)
        snapshots = _snapshots_from_arrays(found.extra)
        wall_before = float(found.info.get("wall_time", 0.0))
        log.info("resuming %s from its checkpoint at t = %.6g s (step %d)", out, sim.time, sim.steps)
    else:
        sim = Simulation(config.scene, config.settings, config.output_interval)
        snapshots, wall_before = [], 0.0
    driver = _Driver(config, controls, ckpt_path, progress, snapshots, wall_before, float(sim.time))
    status, failure = "ok", None
    try:
        driver(sim)
        sim.advance(config.duration, progress=driver)
        driver(sim)
    except SolverDivergence as exc:
        status = exc.reason
        failure = {"failure_time": exc.time, "failure_step": exc.step, "failure_particle": exc.particle,
                   "failure_message": str(exc)}
        log.error("%s", exc)
    time, eta = sim.series()
    diagnostics = {k: np.asarray(v) for k, v in sim.diagnostics().items()}
    attrs = {
        "resolution": config.settings.resolution,
        "particle_count": int(sim.n_fluid),
        "resumed_from_time": driver.resumed_at,
        "wall_time": wall_before + driver.wall,
        **_c0_check(sim, diagnostics),
        **(failure or {}),
    }
    return ModelOutput(time=np.asarray(time), eta=np.asarray(eta), status=status, steps=int(sim.steps),
                       diagnostics=diagnostics, attrs=attrs, failure=failure, snapshots=driver.snapshots)
