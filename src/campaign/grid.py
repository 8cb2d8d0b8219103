"""Campaign grid: expand a validated campaign config into deterministic runs, ids and paths.

A campaign config (``config/*.yaml``, schema ``config/schema.yaml``) lists ``regions`` of the
(A/L, T/T1) plane, each run by one model. This module turns it into one :class:`RunSpec` per grid
point and region, with

- grid values formatted as fixed strings (``format_value``: 10 significant digits, so
  ``0.1 + 0.2`` is ``"0.3"``, never ``"0.30000000000000004"``), used in file names and passed
  verbatim to ``campaign run``;
- a run id ``A<amplitude>-T<period_ratio>-<fingerprint>`` where the fingerprint is the one
  ``campaign run`` itself computes (``campaign.config.RunConfig.fingerprint``) over every
  setting that changes the result, defaults resolved: scene, model, duration, sampling and the
  model's full numerics. Changing a numerics setting (or a default of the code) yields new run
  ids, hence new runs, never a silent reuse of old files; what does not change the series
  (threads, checkpoints, the WEFD window) is left out, so changing it reuses completed runs.

A region with ``continuation: up | down | both`` is one chain of runs per value of the axis it
does not sweep (``continuation_axis``, T/T1 by default): the first point from rest, every later
one started from its predecessor's final state (``campaign run --start-from``, with the adaptive
stop of a continued run). Its fingerprint includes the predecessor's, so a changed point changes
the ids of every later point of its chain and only those rerun.

A region with ``fidelity: auto`` gets one model per point: its ``model`` is the ceiling and
each point runs the cheapest valid model up to it (``campaign.fidelity.campaign``); the run
file records the level and the reason. An SPH region with ``physics: auto`` runs SPH at every point
with the terms advised for its scene (LES and shifting, ``campaign run --physics auto``): the
long-run setting (docs/stability.md).

Paths are relative to the campaign's results folder, ``results/<name>/``.
"""

from __future__ import annotations

import hashlib
import logging
import json
import math
from dataclasses import dataclass, field, replace
from typing import Any, Iterable, Mapping

from campaign.config import StartFrom, build_run_config
from campaign.errors import InputError

__all__ = [
    "CONTINUATIONS",
    "RunSpec",
    "format_value",
    "parse_axis",
    "numerics_digest",
    "expand_runs",
    "theory_amplitudes",
    "default_runtime_minutes",
    "check_window",
]

log = logging.getLogger(__name__)

_ID_DIGITS = 10
"""Hex digits of the fingerprint kept in a run id (40 bits: collisions are out of reach)."""

_SCENE_OPTIONS = ("fill_depth", "tank_length", "tank_height", "ramp_periods", "gravity")

CONTINUATIONS = ("none", "up", "down", "both")
"""A region's ``continuation``: every point from rest, or sweeps (config/schema.yaml)."""
CONTINUATION_AXES = ("period_ratio", "amplitude")


def format_value(value: float) -> str:
    """A grid value as a fixed string: 10 significant digits, no trailing zeros (``1.044``)."""
    return f"{float(value):.10g}"


def parse_axis(spec: Any, key: str) -> list[str]:
    """Expand one grid axis into sorted, unique fixed strings.

    ``spec`` is a number, a list of numbers, or ``"start:stop:step"`` (stop included when it lies
    on the grid). Every value must be a finite number > 0; otherwise InputError names ``key``.
    """
    if isinstance(spec, str):
        try:
            start, stop, step = (float(p) for p in spec.split(":"))
        except ValueError:
            raise InputError(key, spec, "must be a number, a list of numbers or 'start:stop:step'") from None
        if not (step > 0 and stop >= start and math.isfinite(stop)):
            raise InputError(key, spec, "'start:stop:step' needs step > 0 and stop >= start")
        count = int(math.floor((stop - start) / step + 1e-9)) + 1
        values = [start + i * step for i in range(count)]
    elif isinstance(spec, (int, float)) and not isinstance(spec, bool):
        values = [float(spec)]
    elif isinstance(spec, (list, tuple)) and spec:
        values = list(spec)
    else:
        raise InputError(key, spec, "must be a number, a non-empty list of numbers or 'start:stop:step'")
    out: set[float] = set()
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
            raise InputError(key, v, "every value must be a finite number > 0")
        out.add(float(format_value(v)))
    return [format_value(v) for v in sorted(out)]


def numerics_digest(numerics: Mapping[str, Any]) -> str:
    """Content name of a --numerics document (SHA-256 of its canonical JSON, 12 hex digits)."""
    text = json.dumps(numerics, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class RunSpec:
    """One simulation of a campaign: a grid point of one region, run by one model.

    ``amplitude`` (A/L) and ``period_ratio`` (T/T1) are fixed strings (``format_value``);
    ``options`` are the other ``campaign run`` options that change the result (scene, periods,
    resolution); ``numerics`` is the --numerics document ``{model: {key: value}}``;
    ``fingerprint`` is ``campaign run``'s own fingerprint of the resolved configuration and
    ``period`` the forcing period T (s). With ``fidelity`` "auto" (campaign.fidelity.campaign),
    ``model`` is the one chosen for the point and ``ceiling`` the region's model, which
    ``campaign run --fidelity auto`` receives and chooses from again (the same deterministic
    choice, so the run lands at ``path``).
    """

    region: str
    model: str
    amplitude: str
    period_ratio: str
    options: Mapping[str, Any] = field(default_factory=dict)
    numerics: Mapping[str, Any] = field(default_factory=dict)
    fingerprint: str = ""
    period: float = 0.0
    fidelity: str = "fixed"
    ceiling: str = ""
    physics: str = "reference"
    """"reference", or "auto": the SPH terms follow the scene (``campaign run --physics auto``)."""
    config: Any = field(default=None, compare=False, repr=False)
    """The resolved ``campaign.config.RunConfig`` of the run (what ``campaign run`` will build)."""
    branch: str = "from_rest"
    """"from_rest", or the sweep ("up", "down") of a continued run."""
    start_from: str = ""
    """A continued run's predecessor: its run file, relative to the results folder ("": from rest)."""

    @property
    def run_id(self) -> str:
        """``A<amplitude>-T<period_ratio>-<fingerprint>``, e.g. ``A0.03-T1.044-3f2a9c01be``."""
        return f"A{self.amplitude}-T{self.period_ratio}-{self.fingerprint[:_ID_DIGITS]}"

    @property
    def path(self) -> str:
        """Run file, relative to the results folder: ``runs/<model>/<run_id>.nc``."""
        return f"runs/{self.model}/{self.run_id}.nc"

    @property
    def numerics_path(self) -> str:
        """Content-named --numerics file, relative to the results folder."""
        return f"numerics/{numerics_digest(self.numerics)}.yaml"

    def arguments(self) -> list[str]:
        """``campaign run`` arguments for this run (without --numerics, --threads, --out)."""
        args = ["--model", self.ceiling or self.model, "--amplitude", self.amplitude, "--period-ratio", self.period_ratio]
        if self.fidelity == "auto":
            args += ["--fidelity", "auto"]
        if self.physics == "auto":
            args += ["--physics", "auto"]
        if self.start_from:
            args += ["--adaptive-stop"]
        for key, value in self.options.items():
            option = "--" + key.replace("_", "-")
            if key == "probes":
                value = ",".join(format_value(x) for x in value)
            args += [option, format_value(value) if isinstance(value, float) else str(value)]
        return args


def check_window(periods: float, transient: float, key: str) -> None:
    """The WEFD window (``transient`` periods to the end) must hold at least one forcing period."""
    if not transient + 1.0 <= periods:
        raise InputError(key, periods, f"must exceed the transient window ({transient:g} periods) by at least one period")


def _region_specs(index: int, region: Mapping[str, Any], config: Mapping[str, Any]) -> Iterable[RunSpec]:
    key = f"regions[{index}]"
    periods = float(region.get("periods", config["periods"]))
    transient = float(region.get("transient_periods", config["transient_periods"]))
    check_window(periods, transient, f"{key}.periods")
    model = region["model"]
    options: dict[str, Any] = {k: float(v) for k, v in (config.get("scene") or {}).items() if k in _SCENE_OPTIONS}
    if "probes" in (config.get("scene") or {}):
        options["probes"] = [float(x) for x in config["scene"]["probes"]]
    options["periods"] = periods
    if model == "sph":
        if region.get("resolution") is None:
            raise InputError(f"{key}.resolution", None, "an sph region needs a resolution N = h/dr (integer >= 4)")
        options["resolution"] = int(region["resolution"])
    elif region.get("resolution") is not None:
        raise InputError(f"{key}.resolution", region["resolution"], "applies to model sph only")
    numerics = {model: dict(region.get("numerics") or {})} if region.get("numerics") else {}
    fidelity = region.get("fidelity", "fixed")
    if fidelity not in ("fixed", "auto"):
        raise InputError(f"{key}.fidelity", fidelity, "must be fixed or auto")
    if fidelity == "auto":
        from campaign.fidelity.campaign import auto_numerics, auto_run_options

        numerics = auto_numerics(numerics)
    continuation = region.get("continuation", "none")
    if continuation not in CONTINUATIONS:
        raise InputError(f"{key}.continuation", continuation, f"must be one of {', '.join(CONTINUATIONS)}")
    physics = region.get("physics", "reference")
    if physics not in ("reference", "auto"):
        raise InputError(f"{key}.physics", physics, "must be reference or auto")
    if physics == "auto" and (model != "sph" or fidelity != "fixed" or continuation != "none"):
        raise InputError(f"{key}.physics", physics, "auto needs model sph, fidelity fixed (fidelity auto advises the "
                                                    f"terms itself) and continuation none (region model: {model}, "
                                                    f"fidelity {fidelity}, continuation {continuation})")
    if continuation != "none":
        yield from _chains(key, region, model, options, numerics, fidelity, continuation)
        return
    for amplitude in parse_axis(region["amplitude"], f"{key}.amplitude"):
        for ratio in parse_axis(region["period_ratio"], f"{key}.period_ratio"):
            values = {"model": model, "amplitude": float(amplitude), "period_ratio": float(ratio), **options}
            try:
                run_numerics = numerics
                if fidelity == "auto":  # the point's model and, for SPH, its advised terms
                    values, run_numerics, _ = auto_run_options(values, numerics)
                elif physics == "auto":  # SPH at every point, its terms advised for the scene
                    from campaign.fidelity.campaign import physics_run_options

                    run_numerics, _ = physics_run_options(values, numerics)
            except InputError as exc:
                raise _in_region(key, exc) from None
            run = _run_config(key, values, run_numerics)
            yield RunSpec(
                region=region["name"], model=run.model, amplitude=amplitude, period_ratio=ratio,
                options=options, numerics=numerics, fingerprint=run.fingerprint(), period=run.scene.sway.period,
                fidelity=fidelity, ceiling=model if fidelity == "auto" else "", physics=physics, config=run,
            )


def _in_region(key: str, exc: InputError) -> InputError:
    """``exc`` of one point's configuration named under its region's key (``regions[0] (amplitude)``)."""
    return InputError(f"{key} ({exc.field.lstrip('-')})", exc.value, exc.allowed)


def _run_config(key: str, values: Mapping[str, Any], numerics: Mapping[str, Any]):
    """``campaign run``'s configuration of one point of region ``key``; its InputError named under the region."""
    try:
        return build_run_config(values, numerics)
    except InputError as exc:
        raise _in_region(key, exc) from None


def _chains(key: str, region: Mapping[str, Any], model: str, options: dict[str, Any], numerics: Mapping[str, Any],
            fidelity: str, continuation: str) -> Iterable[RunSpec]:
    """The runs of a continuation region: chain by chain, each in its sweep order (module docstring)."""
    from campaign.runner.continuation import CONTINUABLE_MODELS, CONTINUATION_RAMP_PERIODS

    if model not in CONTINUABLE_MODELS or fidelity != "fixed":
        raise InputError(f"{key}.continuation", continuation,
                         f"needs fidelity fixed and model {' or '.join(CONTINUABLE_MODELS)} (region model: {model}, "
                         f"fidelity {fidelity})")
    axis = region.get("continuation_axis", "period_ratio")
    if axis not in CONTINUATION_AXES:
        raise InputError(f"{key}.continuation_axis", axis, f"must be one of {', '.join(CONTINUATION_AXES)}")
    amplitudes = parse_axis(region["amplitude"], f"{key}.amplitude")
    ratios = parse_axis(region["period_ratio"], f"{key}.period_ratio")
    outer, inner = (amplitudes, ratios) if axis == "period_ratio" else (ratios, amplitudes)
    continued_options = {**options, "ramp_periods": options.get("ramp_periods") or CONTINUATION_RAMP_PERIODS}
    for direction in (("up", "down") if continuation == "both" else (continuation,)):
        for fixed in outer:
            previous: RunSpec | None = None
            for value in (inner if direction == "up" else inner[::-1]):
                amplitude, ratio = (fixed, value) if axis == "period_ratio" else (value, fixed)
                run_options = options if previous is None else continued_options
                values = {"model": model, "amplitude": float(amplitude), "period_ratio": float(ratio), **run_options}
                run = _run_config(key, values, numerics)
                if previous is not None:
                    run = replace(run, start=StartFrom(run_id=previous.run_id, fingerprint=previous.fingerprint,
                                                       time=math.nan, branch=direction))
                spec = RunSpec(
                    region=region["name"], model=run.model, amplitude=amplitude, period_ratio=ratio,
                    options=run_options, numerics=numerics, fingerprint=run.fingerprint(),
                    period=run.scene.sway.period, config=run,
                    branch="from_rest" if previous is None else direction,
                    start_from="" if previous is None else previous.path,
                )
                yield spec
                previous = spec


def expand_runs(config: Mapping[str, Any]) -> list[RunSpec]:
    """Every run of a (schema-validated) campaign config, region by region, in grid order.

    Raises InputError naming the key when an axis value is not > 0, a region name repeats, an
    SPH region lacks its resolution, a region's duration leaves no WEFD window, or a scene or
    numerics value is refused by ``campaign run``'s own checks. Two regions with the same
    model, point and settings share one run (same id, same file).
    """
    names = [r["name"] for r in config["regions"]]
    for name in names:
        if names.count(name) > 1:
            raise InputError("regions[].name", name, "region names must be unique")
    specs: list[RunSpec] = []
    for index, region in enumerate(config["regions"]):
        specs.extend(_region_specs(index, region, config))
    return specs


RUNTIME_MARGIN = 1.5
"""Factor on an SPH run's estimated wall time in its default ``runtime`` request (the estimate's
error on a shared machine, docs/accuracy.md), plus ``RUNTIME_SLACK_MINUTES`` for start-up."""
RUNTIME_SLACK_MINUTES = 10
NON_SPH_RUNTIME_MINUTES = 60
"""Default ``runtime`` of a theory run (seconds of work; the request only matters on a cluster)."""


def default_runtime_minutes(spec: RunSpec, threads: int) -> int:
    """The ``runtime`` (minutes) a run job requests when its campaign file sets none.

    SPH: the estimate of ``campaign.runner.cost`` (calibrated on this machine, cached) times
    RUNTIME_MARGIN plus RUNTIME_SLACK_MINUTES; other models NON_SPH_RUNTIME_MINUTES.
    """
    if spec.model != "sph" or spec.config is None:
        return NON_SPH_RUNTIME_MINUTES
    from campaign.runner.cost import estimate_on_this_machine

    cost, reason = estimate_on_this_machine(spec.config, threads)
    if cost is None:
        log.warning("%s: no cost estimate (%s); runtime %d min", spec.run_id, reason, NON_SPH_RUNTIME_MINUTES)
        return NON_SPH_RUNTIME_MINUTES
    return int(math.ceil(RUNTIME_MARGIN * cost.wall_seconds / 60.0)) + RUNTIME_SLACK_MINUTES


def theory_amplitudes(config: Mapping[str, Any]) -> list[str]:
    """Amplitudes the theory curves are drawn for: ``theory.amplitude`` or every region's."""
    theory = config.get("theory") or {}
    if "amplitude" in theory:
        return parse_axis(theory["amplitude"], "theory.amplitude")
    values: set[str] = set()
    for index, region in enumerate(config["regions"]):
        values.update(parse_axis(region["amplitude"], f"regions[{index}].amplitude"))
    return sorted(values, key=float)
