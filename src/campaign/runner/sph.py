"""The SPH model of ``campaign run``: the solver loop with checkpoints, snapshots and progress.

``Simulation.advance`` calls back every few steps; the callback (``_Driver``) writes a checkpoint
every ``checkpoint_every`` simulated seconds (or every ``checkpoint_wall`` wall seconds) and
reports progress. It only reads the solver, so where and how often it runs never changes the
results: a run resumed from a checkpoint continues from the same state at the same step and gives
the same series bit for bit (one thread). Particle snapshots are taken at the probe sample time
nearest each requested time: the solver shortens its step to land on every sample time anyway,
so advancing to one and stopping there does not change the run either.
"""

from __future__ import annotations

import logging
import math
import threading
import time as _time
from pathlib import Path
from typing import Any

import numpy as np

from campaign.analysis.bounds import broke_a_bound, run_bounds
from campaign.config import RunConfig, RunControls
from campaign.errors import CheckpointError, SolverDivergence
from campaign.io.checkpoint import Checkpoint, checkpoint_path, end_state_path, load_checkpoint_for, write_checkpoint
from campaign.io.snapshots import PARTICLE_FIELDS
from campaign.runner.models import ModelOutput, ProgressCallback, ProgressInfo

__all__ = ["run_sph", "coarse_diagnostics", "DIAGNOSTICS_PER_PERIOD", "STOP", "RunInterrupted"]

log = logging.getLogger(__name__)

STOP = threading.Event()
"""Set it (from a signal handler) to stop a running SPH run at its next callback, checkpoint first."""


class RunInterrupted(Exception):
    """An SPH run stopped on request (STOP); its state is in the checkpoint, no run file is written."""


DIAGNOSTICS_PER_PERIOD = 10
"""Diagnostics samples kept per forcing period in the run file (the solver takes one per probe sample)."""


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
    """Progress callback of ``Simulation.advance``: checkpoints and progress reports."""

    def __init__(self, config: RunConfig, controls: RunControls, ckpt: Path, progress: ProgressCallback | None,
                 snapshots: list[dict[str, Any]], wall_before: float, cpu_before: float, resumed_at: float):
        self.config = config
        self.controls = controls
        self.ckpt = ckpt
        self.progress = progress
        self.snapshots = snapshots
        self.wall_before = wall_before
        self.cpu_before = cpu_before
        self.resumed_at = resumed_at
        self.start = _time.monotonic()
        self.cpu_start = _time.process_time()
        self.last_checkpoint_wall = self.start
        every = controls.checkpoint_every
        self.next_checkpoint = (math.floor(resumed_at / every) + 1) * every if every else math.inf

    @property
    def wall(self) -> float:
        """Wall seconds spent in this process."""
        return _time.monotonic() - self.start

    @property
    def cpu(self) -> float:
        """CPU seconds of this process (all its threads) since the driver started."""
        return _time.process_time() - self.cpu_start

    def cpu_record(self) -> dict[str, float]:
        """{"cpu_time": CPU s of every session of the run}, or {} when an earlier session's is unknown
        (resumed from a checkpoint written before checkpoints kept it)."""
        total = self.cpu_before + self.cpu
        return {"cpu_time": total} if math.isfinite(total) else {}

    def __call__(self, sim: Any) -> None:
        t = float(sim.time)
        if STOP.is_set():
            self.checkpoint(sim)
            raise RunInterrupted(f"stopped at t = {t:.6g} s (step {sim.steps}); resume from {self.ckpt}")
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

    def snapshot(self, sim: Any, requested: float) -> None:
        """Keep the particles of now (a probe sample time) as the snapshot asked for at ``requested``."""
        parts = sim.particles()
        self.snapshots.append({
            "time": float(sim.time), "requested": requested,
            "particles": {name: np.array(parts[name], dtype=float) for name in PARTICLE_FIELDS},
        })
        log.info("snapshot at t = %.6g s (asked for %.6g s)", sim.time, requested)

    def checkpoint(self, sim: Any) -> None:
        write_checkpoint(
            self.ckpt,
            fingerprint=self.config.fingerprint(),
            record=self.config.record(),
            state=sim.get_state(),
            extra=_snapshots_to_arrays(self.snapshots),
            info={"time": float(sim.time), "steps": int(sim.steps), "wall_time": self.wall_before + self.wall,
                  **self.cpu_record()},
        )
        log.debug("checkpoint at t = %.6g s, step %d -> %s", sim.time, sim.steps, self.ckpt)


def _snapshot_samples(config: RunConfig, controls: RunControls) -> list[tuple[float, float]]:
    """(probe sample time nearest each requested snapshot time, requested time), in time order.

    ``k * output_interval`` is the very float the solver lands on for sample k.
    """
    dt = config.output_interval
    return [(round(t / dt) * dt, t) for t in controls.snapshot_times]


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


def _c0_check(sound_speed: float, diagnostics: dict[str, np.ndarray]) -> dict[str, Any]:
    """The weakly compressible check over the whole run: c0 >= 10 max|u| and max|drho/rho0| <= 1%."""
    speed = float(np.max(diagnostics["max_speed"], initial=0.0))
    drho = float(np.max(diagnostics["max_density_deviation"], initial=0.0))
    ok = 10.0 * speed <= sound_speed and drho <= 0.01
    return {
        "c0": sound_speed,
        "max_speed": speed,
        "max_density_deviation": drho,
        "mach_number": speed / sound_speed,
        "c0_check": "ok" if ok else "violated: needs c0 >= 10 max|u| and max|drho/rho0| <= 0.01",
    }


def _bounds(sim: Any, eta: np.ndarray, diagnostics: dict[str, np.ndarray]) -> dict[str, Any]:
    """The stated stability bounds over the whole run (campaign.analysis.bounds), as run-file
    attributes: the volume drift, the energy budget fraction, in still water the still-level drift
    (dr), the mass deviation (unless no sample measured it: a run resumed from a checkpoint written
    before the solver sampled masses, stopped before its next sample) and ``bounds_broken``; a broken
    bound is logged as a warning. The density deviation is ``_c0_check``'s attribute."""
    m = sim.model
    outside = sim.particles_outside()
    still = sim.scene.sway.amplitude_ratio == 0.0
    row = run_bounds(diagnostics, eta, fluid_mass=float(np.sum(sim.mass)), gravity=sim.scene.gravity, dr=m.dr,
                     tank_length=m.length, still=still,
                     particles_start=sim.n_fluid, particles_end=sim.n_fluid, particles_outside=outside)
    if broke_a_bound(row["bounds_broken"]):
        log.warning("the run broke the stated stability bounds %s (energy budget %+.3g of its scale, volume "
                    "drift %+.3g, density deviation %.3g, mass deviation %.3g): its numbers are kept and flagged "
                    "(bounds_broken)", row["bounds_broken"], row["energy_budget_fraction"], row["volume_drift"],
                    row["max_density_deviation"], row["mass_deviation"])
    keys = ("volume_drift", "energy_budget_fraction") + (("still_level_drift",) if still else ()) \
        + (("mass_deviation",) if math.isfinite(row["mass_deviation"]) else ()) + ("bounds_broken",)
    return {k: row[k] for k in keys}  # no NaN: the status file is strict JSON


def coarse_diagnostics(diagnostics: dict[str, np.ndarray], samples_per_period: int) -> dict[str, np.ndarray]:
    """Every k-th diagnostics sample, about DIAGNOSTICS_PER_PERIOD per forcing period."""
    stride = max(1, samples_per_period // DIAGNOSTICS_PER_PERIOD)
    return {k: v[::stride] for k, v in diagnostics.items()}


def run_sph(config: RunConfig, out: Path, controls: RunControls, progress: ProgressCallback | None = None,
            stopping: Any = None) -> ModelOutput:
    """Run the SPH solver to ``config.duration``, resuming from ``RUN.nc.ckpt`` when allowed.

    A continued run (``config.start``) starts from its predecessor's final particles with the
    clock at 0; a finished run writes its own final state to ``RUN.nc.end`` (io.checkpoint).

    A SolverDivergence ends the run with ``status`` set to its reason and the series up to then.
    ``stopping`` (a campaign.analysis.stopping.StoppingRule) ends it earlier once its answer has
    converged (campaign.runner.adaptive).
    """
    from campaign.sph.solver import Simulation

    ckpt_path = checkpoint_path(out)
    found = _load(config, controls, ckpt_path)
    if found is not None:
        sim = Simulation.from_state(config.scene, config.settings, config.output_interval, found.state)
        snapshots = _snapshots_from_arrays(found.extra)
        wall_before = float(found.info.get("wall_time", 0.0))
        cpu_before = float(found.info.get("cpu_time", math.nan))
        log.info("resuming %s from its checkpoint at t = %.6g s (step %d)", out, sim.time, sim.steps)
    elif config.start is not None:  # a continued run: the predecessor's particles, the clock at 0
        sim = Simulation.from_state(config.scene, config.settings, config.output_interval, config.start.state["sph"])
        sim.restart_clock()
        snapshots, wall_before, cpu_before = [], 0.0, 0.0
    else:
        sim = Simulation(config.scene, config.settings, config.output_interval)
        snapshots, wall_before, cpu_before = [], 0.0, 0.0
    driver = _Driver(config, controls, ckpt_path, progress, snapshots, wall_before, cpu_before, float(sim.time))
    taken = {s["requested"] for s in snapshots}
    pending = []
    for sample, requested in _snapshot_samples(config, controls):
        if requested in taken:
            continue
        if sample < sim.time:
            log.warning("snapshot at t = %.6g s skipped: the run resumed from t = %.6g s", requested, sim.time)
            continue
        pending.append((sample, requested))
    status, failure, stop = "ok", None, {}
    try:
        driver(sim)
        if stopping is not None:
            from campaign.runner.adaptive import advance_adaptive, stop_attrs

            decision = advance_adaptive(sim, config, stopping, driver, pending, driver.snapshot)
            stop = stop_attrs(decision, stopping)
        else:
            for sample, requested in pending:
                # the solver lands on every probe sample time anyway: stopping there changes nothing
                sim.advance(sample, progress=driver)
                driver.snapshot(sim, requested)
            sim.advance(config.duration, progress=driver)
    except SolverDivergence as exc:
        status = exc.reason
        failure = {"failure_time": exc.time, "failure_step": exc.step, "failure_particle": exc.particle,
                   "failure_message": str(exc)}
        log.error("%s", exc)
    if status == "ok":  # the final state, for runs continued from this one (--start-from)
        write_checkpoint(end_state_path(out), config.fingerprint(), config.record(), sim.get_state())
    time, eta = sim.series()
    diagnostics = {k: np.asarray(v) for k, v in sim.diagnostics().items()}
    attrs = {
        "resolution": config.settings.resolution,
        "particle_count": int(sim.n_fluid),
        "resumed_from_time": driver.resumed_at,
        "wall_time": wall_before + driver.wall,
        **driver.cpu_record(),
        "ghost_particle_count": int(sim.n_ghosts),
        "device": sim.device,
        **_c0_check(float(sim.model.sound_speed), diagnostics),
        **_bounds(sim, np.asarray(eta), diagnostics),
        **(failure or {}),
        **stop,
    }
    return ModelOutput(
        time=np.asarray(time), eta=np.asarray(eta), status=status, steps=int(sim.steps),
        diagnostics=coarse_diagnostics(diagnostics, config.samples_per_period), attrs=attrs,
        snapshots=driver.snapshots,
    )
