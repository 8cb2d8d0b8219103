"""What an SPH run will cost before it starts: particles x steps / a throughput measured here.

    estimate = steps x (overhead + per_particle x particles)        (wall seconds)

- ``particles``: the fluid lattice of the run, nx x N (campaign.sph.Model), fixed for the run.
- ``steps``: the run's probe samples times the steps one sample interval takes. The solver's
  step is the smallest of its bounds (docs/solver.md 8.2) evaluated here for the fluid at rest:
  acoustic C_a l / c0, viscous C_v l^2 / nu and the density-diffusion bound at its largest
  diffusivity (delta h c0, or the dynamic law's cap c_delta_cap h c0); the force bound and the
  flow's speed are left out (at the campaign's sway they move dt by a few per cent). Each step is
  then shortened to land on the next sample time exactly as ``Simulation.step`` does, which adds
  up to one step per sample at coarse N.
- ``overhead`` (s per step) and ``per_particle`` (s per particle-step): a straight line through
  two short timed runs of the same settings at N = 10 and N = 30 on this machine with the run's
  thread count (``calibrate``), a few seconds once, cached in the user's cache folder per host,
  solver source, settings (resolution aside) and threads. The cache never changes a result: it
  only sets what is printed and the Snakemake ``runtime`` resource.

The error of the estimate against the measured wall time of finished runs is in docs/accuracy.md.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import platform
import statistics
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from campaign import __version__
from campaign.errors import CampaignError
from campaign.io.atomic import write_atomic

__all__ = ["Throughput", "SPHCost", "CALIBRATION_RESOLUTIONS", "cache_file", "calibrate", "throughput_for",
           "steps_per_interval", "estimate_sph_cost", "estimate_on_this_machine", "format_duration"]

log = logging.getLogger(__name__)

CALIBRATION_RESOLUTIONS = (10, 30)
"""N of the two timed runs: 290 and 2,580 fluid particles in the reference tank, a second or two each."""
_WARMUP_STEPS = 5
_TIMED_BLOCKS = 3
_BLOCK_STEPS = 10
_SPH_SOURCES = Path(__file__).resolve().parents[1] / "sph"


@dataclass(frozen=True)
class Throughput:
    """Wall seconds of one solver step: ``overhead + per_particle * particles`` on this machine."""

    overhead: float
    """Fixed cost of a step whatever its size (s): Python per step, probes, checks."""
    per_particle: float
    """Cost of one particle-step (s)."""
    calibrated: str
    """When and where it was measured (UTC time, host, threads), for the record."""

    def step_seconds(self, particles: int) -> float:
        return self.overhead + self.per_particle * particles


@dataclass(frozen=True)
class SPHCost:
    """The estimate of one SPH run (SI units)."""

    particles: int
    dt: float
    """Time step of the fluid at rest (s), before landing on the sample times."""
    steps: int
    wall_seconds: float
    throughput: Throughput

    @property
    def particle_steps_per_second(self) -> float:
        return self.particles / self.throughput.step_seconds(self.particles)

    def summary(self, resolution: int, threads: int) -> str:
        """One line: the estimate and what it rests on."""
        return (f"estimated {format_duration(self.wall_seconds)} wall ({self.wall_seconds:.0f} s): N = {resolution}, "
                f"{self.particles:,} particles, dt {self.dt:.2e} s, {self.steps:,} steps at "
                f"{self.particle_steps_per_second:,.0f} particle-steps/s on {threads} thread(s) "
                f"(calibrated {self.throughput.calibrated})")

    def attrs(self) -> dict[str, Any]:
        """Run-file attributes of the estimate."""
        return {"estimated_wall_time": float(self.wall_seconds), "estimated_steps": int(self.steps),
                "estimated_particle_steps_per_second": float(self.particle_steps_per_second),
                "estimate_calibrated": self.throughput.calibrated}


def format_duration(seconds: float) -> str:
    """``42 s``, ``3.5 min``, ``2.1 h`` or ``1.6 days``."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


def steps_per_interval(dt: float, interval: float) -> int:
    """Steps the solver takes across one sample interval with step ``dt`` (``_System.choose_dt``:
    a step that would pass the sample time is cut to it, one that would reach past half of what is
    left is halved)."""
    if not (dt > 0 and interval > 0):
        raise ValueError("dt and interval must be > 0")
    left, steps = interval, 0
    while left > 1e-12 * interval:
        step = left if dt >= left else (0.5 * left if dt > 0.5 * left else dt)
        left -= step
        steps += 1
    return steps


def _rest_time_step(config) -> tuple[int, float]:
    """(fluid particles, the solver's step at rest in s) of an SPH run configuration."""
    from campaign.sph.model import Model
    from campaign.sph.timestep import time_step_bound

    s = config.settings
    model = Model.build(config.scene, s)
    c0 = model.sound_speed
    if s.density_diffusion in ("molteni", "antuono"):
        diffusivity = s.delta * model.h * c0
    elif s.density_diffusion == "les":
        diffusivity = s.c_delta_cap * model.h * c0
    else:
        diffusivity = 0.0
    viscosity = max(s.viscosity, s.artificial_viscosity * model.h * c0 / 8.0)
    bound = time_step_bound(model.dt_length, c0, 0.0, 0.0, viscosity, diffusivity,
                            s.cfl_acoustic, s.cfl_force, s.cfl_viscous, s.cfl_diffusion)
    return model.nx * model.ny, bound.dt


def _solver_digest() -> str:
    digest = hashlib.sha256(__version__.encode())
    for path in sorted(_SPH_SOURCES.rglob("*.py")):
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def _calibration_key(settings, threads: int) -> str:
    record = {k: v for k, v in settings.to_dict().items() if k != "resolution"}
    text = json.dumps({"host": platform.node(), "machine": platform.machine(), "cpus": os.cpu_count(),
                       "solver": _solver_digest(), "settings": record, "threads": threads}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def cache_file() -> Path:
    """The calibration cache: ``$CAMPAIGN_CACHE_DIR`` or ``$XDG_CACHE_HOME/campaign`` (``~/.cache``)."""
    root = os.environ.get("CAMPAIGN_CACHE_DIR") or Path(os.environ.get("XDG_CACHE_HOME") or "~/.cache") / "campaign"
    return Path(root).expanduser() / "sph-throughput.json"


def _time_steps(config, resolution: int) -> tuple[int, float]:
    """(particles, wall seconds per step) of ``config`` at ``resolution``: the median of
    ``_TIMED_BLOCKS`` blocks of ``_BLOCK_STEPS`` steps after ``_WARMUP_STEPS`` (a shared machine's
    load moves single blocks by tens of per cent)."""
    from campaign.sph import Simulation

    settings = replace(config.settings, resolution=resolution)
    sim = Simulation(config.scene, settings, output_interval=config.output_interval)
    for _ in range(_WARMUP_STEPS):
        sim.step()
    blocks = []
    for _ in range(_TIMED_BLOCKS):
        start = time.perf_counter()
        for _ in range(_BLOCK_STEPS):
            sim.step()
        blocks.append((time.perf_counter() - start) / _BLOCK_STEPS)
    return sim.n_fluid, statistics.median(blocks)


def calibrate(config, threads: int) -> Throughput:
    """Time the run's settings at the two CALIBRATION_RESOLUTIONS on ``threads`` numba threads."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        (n1, t1), (n2, t2) = (_time_steps(config, n) for n in CALIBRATION_RESOLUTIONS)
    finally:
        numba.set_num_threads(before)
    per_particle = max((t2 - t1) / (n2 - n1), t2 / n2 * 0.5)
    overhead = max(t2 - per_particle * n2, 0.0)
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    return Throughput(overhead, per_particle, f"{when} on {platform.node()}, {threads} thread(s)")


def throughput_for(config, threads: int) -> Throughput:
    """The cached calibration of ``config``'s settings on ``threads`` threads, measured on first use."""
    path, key = cache_file(), _calibration_key(config.settings, threads)
    try:
        cached = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        cached = {}
    if isinstance(cached, dict) and isinstance(cached.get(key), dict):
        try:
            return Throughput(**cached[key])
        except TypeError:
            pass
    log.info("calibrating the SPH throughput of these settings on %d thread(s) (once per machine and solver)", threads)
    found = calibrate(config, threads)
    cached = cached if isinstance(cached, dict) else {}
    cached[key] = found.__dict__
    text = json.dumps(cached, indent=1, sort_keys=True)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    except OSError as exc:
        log.warning("cannot cache the SPH calibration in %s (%s); it will be measured again", path, exc)
    return found


def estimate_sph_cost(config, throughput: Throughput, from_time: float = 0.0) -> SPHCost:
    """The wall time of ``config`` (an SPH RunConfig) from ``from_time`` (s, a resumed run) to its end."""
    particles, dt = _rest_time_step(config)
    remaining = max(config.n_samples - 1 - int(math.floor(from_time / config.output_interval + 1e-9)), 0)
    steps = remaining * steps_per_interval(dt, config.output_interval)
    return SPHCost(particles, dt, steps, steps * throughput.step_seconds(particles), throughput)


def estimate_on_this_machine(config, threads: int) -> tuple[SPHCost | None, str]:
    """(the estimate of ``config`` on ``threads`` threads with this machine's cached calibration,
    "") or, when the calibration itself stops (settings that fail at its N too: the run will fail
    and say why), (None, the reason)."""
    try:
        return estimate_sph_cost(config, throughput_for(config, threads)), ""
    except CampaignError as exc:
        return None, str(exc)
