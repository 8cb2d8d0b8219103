"""One run's configuration: the scene, the model and its numerics, the duration and sampling.

``RunConfig`` is what a run's results depend on (and what its checkpoint fingerprint covers);
``RunControls`` is how the run is driven (checkpoints, snapshots, threads), which never changes
the results. Both are built from command-line options, optionally on top of the configuration a
run file recorded (``campaign run --from RUN.nc``). Errors name the option, the value and the
allowed range.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from campaign.config.numerics import MODELS, default_settings, settings_from_dict
from campaign.errors import InputError, SceneError
from campaign.scene import DEFAULT_PROBE_POSITIONS, STANDARD_GRAVITY, Probe, Scene, Sway, Tank, probe_name

__all__ = [
    "SCENE_DEFAULTS",
    "RUN_DEFAULTS",
    "RunConfig",
    "RunControls",
    "StartFrom",
    "build_run_config",
    "build_run_controls",
    "scene_record",
]

SCENE_DEFAULTS: dict[str, Any] = {
    "fill_depth": 0.35,  # still-water depth h (m), the reference study's h/L = 0.35
    "tank_length": 1.0,  # L (m)
    "tank_height": 1.0,  # tank height (m)
    "ramp_periods": 0.0,  # start-up ramp of the sway amplitude (forcing periods; 0: abrupt start)
    "gravity": STANDARD_GRAVITY,  # g (m/s^2)
    "probes": DEFAULT_PROBE_POSITIONS,  # probe distances from the left wall (m)
}
RUN_DEFAULTS: dict[str, Any] = {
    "periods": 100.0,  # simulated duration in forcing periods T
    "samples_per_period": 100,  # probe samples per forcing period (independent of the time step)
}

AMPLITUDE_MAX = 0.3
"""Largest sway amplitude A/L of a run or a campaign (config/schema.yaml holds the same bound, tested)."""
PERIOD_RATIO_MAX = 10.0
"""Largest T/T1 of a run or a campaign (the schema's bound too)."""
PERIODS_MAX = 1.0e4
"""Longest duration in forcing periods of a run or a campaign (the schema's bound too)."""
SAMPLES_RANGE = (4, 100_000)

_SCENE_FIELD_OPTION = {
    "tank.length": "--tank-length",
    "tank.height": "--tank-height",
    "tank.fill_depth": "--fill-depth",
    "sway.amplitude": "--amplitude",
    "sway.period": "--period-ratio",
    "sway.period_ratio": "--period-ratio",
    "sway.ramp_periods": "--ramp-periods",
    "gravity": "--gravity",
}


_PERIOD_DEPENDS_ON = ("period_ratio", "tank_length", "fill_depth", "gravity")


def _option(name: str) -> str:
    return "--" + name.replace("_", "-")


def scene_record(scene: Scene) -> dict[str, Any]:
    """The scene as plain JSON-able values (exact floats), for fingerprints and messages.

    The sway's ``phase`` and ``previous`` sine (a continued run's) appear only when set, so a run
    from rest keeps the record (and fingerprint) it had before they existed.
    """
    sway = scene.sway
    record: dict[str, Any] = {
        "tank_length": scene.tank.length,
        "tank_height": scene.tank.height,
        "fill_depth": scene.tank.fill_depth,
        "amplitude": sway.amplitude_ratio,
        "period": sway.period,
        "ramp_periods": sway.ramp_periods,
        "gravity": scene.gravity,
        "probes": [[p.name, p.x] for p in scene.probes],
    }
    if sway.phase != 0.0:
        record["phase"] = sway.phase
    if sway.previous is not None:
        record["previous"] = {"amplitude": sway.previous.amplitude_ratio, "period": sway.previous.period,
                              "phase": sway.previous.phase}
    return record


@dataclass(frozen=True)
class StartFrom:
    """Where a continued run starts: the final state of run ``run_id`` (its file name less ``.nc``).

    ``fingerprint`` is that run's own fingerprint (it enters the continued run's, so a changed
    predecessor changes its successors), ``time`` its simulated end (s), ``state`` the model's
    state there (modal: ``beta`` in m and ``rate`` = beta' in m/s, one value per mode).
    """

    run_id: str
    fingerprint: str
    time: float
    state: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)
    branch: str = "from_rest"
    """The sweep the run belongs to: "up" or "down" (its forcing period, else its amplitude, is
    larger or smaller than its predecessor's); at the same forcing, its predecessor's branch."""


@dataclass(frozen=True)
class RunConfig:
    """Everything a run's results depend on.

    ``settings`` is the model's settings dataclass (LinearSettings, ModalSettings, SPHSettings);
    the run lasts ``periods`` forcing periods and the probes are sampled ``samples_per_period``
    times per period from t = 0.
    """

    model: str
    scene: Scene
    settings: Any
    periods: float = RUN_DEFAULTS["periods"]
    samples_per_period: int = RUN_DEFAULTS["samples_per_period"]
    start: StartFrom | None = None
    """None: from rest; else the run's initial state is another run's end (``StartFrom``)."""

    @property
    def duration(self) -> float:
        """Simulated time (s)."""
        return self.periods * self.scene.sway.period

    @property
    def output_interval(self) -> float:
        """Probe sampling interval (s)."""
        return self.scene.sway.period / self.samples_per_period

    @property
    def n_samples(self) -> int:
        """Probe samples from t = 0 to the end of the run, both included."""
        return int(round(self.periods * self.samples_per_period)) + 1

    def record(self) -> dict[str, Any]:
        """All of the configuration as plain values (what the fingerprint hashes), less the settings
        that never change the results (``FINGERPRINT_EXCLUDED``: the SPH backend) and those at their
        ``FINGERPRINT_NEUTRAL`` value (fields added later, at the value that reproduces the
        solver before them: the runs computed before keep their ids). A continued run adds
        ``start_from``: its predecessor's fingerprint, and leaves out its sway's phase and previous
        sine, which follow from the predecessor, so a campaign can name a chain's runs before any
        of them has run."""
        neutral = getattr(type(self.settings), "FINGERPRINT_NEUTRAL", {})
        excluded = getattr(type(self.settings), "FINGERPRINT_EXCLUDED", ())
        settings = {k: v for k, v in self.settings.to_dict().items()
                    if k not in excluded and not (k in neutral and v == neutral[k])}
        scene = scene_record(self.scene)
        if self.start is not None:  # both follow from the predecessor (its fingerprint) and where it ended
            scene.pop("phase", None)
            scene.pop("previous", None)
        record = {
            "model": self.model,
            "scene": scene,
            "periods": self.periods,
            "samples_per_period": self.samples_per_period,
            "settings": settings,
        }
        if self.start is not None:
            record["start_from"] = {"fingerprint": self.start.fingerprint}
        return record

    def fingerprint(self) -> str:
        """SHA-256 (hex, 16 digits) of ``record()``: equal iff the run would give the same results."""
        text = json.dumps(self.record(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class RunControls:
    """How a run is driven; none of it changes the results.

    ``checkpoint_every``: simulated seconds between checkpoints, or None for one every
    ``checkpoint_wall`` wall-clock seconds. ``resume``: "auto" (resume when a checkpoint of the
    same configuration exists), "always" (fail without one) or "never" (start over).
    ``snapshot_times``: simulated times (s) at which the particles are saved (SPH only).
    ``threads``: numba threads (None: numba's default).
    """

    checkpoint_every: float | None = None
    checkpoint_wall: float = 300.0
    resume: str = "auto"
    snapshot_times: tuple[float, ...] = field(default_factory=tuple)
    vtk: bool = False
    threads: int | None = None


RESUME_MODES = ("auto", "always", "never")


def _finite(name: str, value: Any, low: float, high: float, low_open: bool = False) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        ok = (value > low if low_open else value >= low) and value <= high
    if not ok:
        bracket = "(" if low_open else "["
        raise InputError(_option(name), value, f"must be a finite number in {bracket}{low:g}, {high:g}]")
    return float(value)


def _scene(values: Mapping[str, Any]) -> Scene:
    """The Scene of ``values``; with ``values["period"]`` (s) set, T is taken as is, else from T/T1."""
    amplitude = _finite("amplitude", values["amplitude"], 0.0, AMPLITUDE_MAX)
    positions = values["probes"]
    if not isinstance(positions, (list, tuple)) or not positions:
        raise InputError("--probes", positions, "must be a comma-separated list of distances from the left wall (m)")
    try:
        tank = Tank(values["tank_length"], values["tank_height"], values["fill_depth"])
        probes = tuple(Probe(probe_name(float(x)), float(x)) for x in positions)
        if values.get("period") is not None:
            sway = Sway(amplitude, values["period"], values["ramp_periods"])
            return Scene(tank=tank, sway=sway, probes=probes, gravity=values["gravity"])
        ratio = _finite("period_ratio", values["period_ratio"], 0.0, PERIOD_RATIO_MAX, low_open=True)
        return Scene.from_ratios(
            amplitude, ratio, tank=tank, ramp_periods=values["ramp_periods"], probes=probes, gravity=values["gravity"]
        )
    except SceneError as exc:
        option = _SCENE_FIELD_OPTION.get(exc.field, "--probes" if exc.field.startswith("probes") else exc.field)
        raise InputError(option, exc.value, exc.allowed) from None


def _check_sampling(model: str, settings: Any, periods: float, samples: int) -> None:
    """The probe samples must fall on whole forcing-period fractions (and on modal RK4 steps)."""
    n = periods * samples
    if abs(n - round(n)) > 1e-6:
        raise InputError("--periods", periods, f"times --samples-per-period = {samples} must be a whole number")
    if model == "modal" and settings.steps_per_period % samples:
        raise InputError(
            "--samples-per-period", samples, f"must divide modal.steps_per_period = {settings.steps_per_period}"
        )


def build_run_config(
    options: Mapping[str, Any],
    numerics: Mapping[str, Mapping[str, Any]] | None = None,
    base: RunConfig | None = None,
) -> RunConfig:
    """A RunConfig from option values (None: not given), over ``base`` or the documented defaults.

    ``options`` keys: ``model``, ``amplitude``, ``period_ratio``, the SCENE_DEFAULTS and
    RUN_DEFAULTS keys, ``resolution`` and ``backend`` (SPH only). ``numerics`` is a read --numerics
    file; its section for the chosen model overrides the base settings, and ``resolution`` and
    ``backend`` override that.
    """
    allowed = ("model", "amplitude", "period_ratio", *SCENE_DEFAULTS, *RUN_DEFAULTS, "resolution", "backend")
    for key, value in options.items():
        if key not in allowed:
            raise InputError(_option(key), value, f"unknown option; allowed: {', '.join(_option(k) for k in allowed)}")
    given = {k: v for k, v in options.items() if v is not None}
    model = given.get("model", base.model if base else None)
    if model not in MODELS:
        raise InputError("--model", model, f"must be one of {', '.join(MODELS)}")
    if base is not None:
        rec = scene_record(base.scene)
        values: dict[str, Any] = {
            **{k: rec[k] for k in ("tank_length", "tank_height", "fill_depth", "amplitude", "ramp_periods", "gravity")},
            "period_ratio": base.scene.period_ratio,
            "period": base.scene.sway.period,
            "probes": tuple(p.x for p in base.scene.probes),
            "periods": base.periods,
            "samples_per_period": base.samples_per_period,
        }
    else:
        values = {"amplitude": None, "period_ratio": None, **SCENE_DEFAULTS, **RUN_DEFAULTS}
    values.update({k: v for k, v in given.items() if k in values})
    if any(k in given for k in _PERIOD_DEPENDS_ON):
        values["period"] = None  # keep T/T1, not T, when the tank or the ratio changes
    for name in ("amplitude", "period_ratio"):
        if values[name] is None:
            raise InputError(_option(name), None, "is required (or give --from RUN.nc)")
    scene = _scene(values)
    periods = _finite("periods", values["periods"], 0.0, PERIODS_MAX, low_open=True)
    samples = values["samples_per_period"]
    if not (isinstance(samples, int) and not isinstance(samples, bool) and SAMPLES_RANGE[0] <= samples <= SAMPLES_RANGE[1]):
        raise InputError("--samples-per-period", samples, f"must be an integer in [{SAMPLES_RANGE[0]}, {SAMPLES_RANGE[1]}]")

    if base is not None and base.model == model:
        settings_values = base.settings.to_dict()
    else:
        settings_values = default_settings(model).to_dict()
    settings_values.update((numerics or {}).get(model, {}))
    if "resolution" in given:
        if model != "sph":
            raise InputError("--resolution", given["resolution"], "applies to --model sph only")
        settings_values["resolution"] = given["resolution"]
    if "backend" in given:
        if model != "sph":
            raise InputError("--backend", given["backend"], "applies to --model sph only")
        settings_values["backend"] = given["backend"]
    try:
        settings = settings_from_dict(model, settings_values)
    except InputError as exc:
        if exc.field == "sph.resolution" and "resolution" in given:
            raise InputError("--resolution", exc.value, exc.allowed) from None
        raise
    _check_sampling(model, settings, periods, samples)
    return RunConfig(model=model, scene=scene, settings=settings, periods=periods, samples_per_period=samples)


def build_run_controls(
    config: RunConfig,
    checkpoint_every: float | None = None,
    checkpoint_wall: float = 300.0,
    resume: str = "auto",
    snapshots: Sequence[float] = (),
    snapshot_every: float | None = None,
    vtk: bool = False,
    threads: int | None = None,
) -> RunControls:
    """RunControls checked against ``config`` (snapshot times inside the run, SPH only)."""
    if checkpoint_every is not None:
        _finite("checkpoint_every", checkpoint_every, 0.0, math.inf, low_open=True)
    _finite("checkpoint_wall", checkpoint_wall, 0.0, math.inf, low_open=True)
    if resume not in RESUME_MODES:
        raise InputError("--resume", resume, f"must be one of {', '.join(RESUME_MODES)}")
    times = [float(t) for t in snapshots]
    if snapshot_every is not None:
        every = _finite("snapshot_every", snapshot_every, 0.0, math.inf, low_open=True)
        n = int(math.floor(config.duration / every + 1e-9))
        times += [k * every for k in range(n + 1)]
    if (times or vtk) and config.model != "sph":
        raise InputError("--snapshots", snapshots or snapshot_every, "particle snapshots need --model sph")
    for t in times:
        if not (math.isfinite(t) and 0.0 <= t <= config.duration):
            raise InputError("--snapshots", t, f"must lie in [0, {config.duration:.6g}] s (the run's duration)")
    if threads is not None and not (isinstance(threads, int) and threads >= 1):
        raise InputError("--threads", threads, "must be an integer >= 1")
    return RunControls(
        checkpoint_every=checkpoint_every,
        checkpoint_wall=checkpoint_wall,
        resume=resume,
        snapshot_times=tuple(sorted(set(times))),
        vtk=vtk,
        threads=threads,
    )
