"""Stability at the extremes (issue 7): each SPH case runs stably, or stops with a named reason.

``CASES`` is the matrix: name -> :class:`StabilityCase` (scene, settings overrides, duration, each
documented); ``run_case(name, resolution=10)`` runs one and returns a row (``ROW_FIELDS``), whose
``outcome`` is one of ``OUTCOMES``:

- ``stable``: ran its full duration and kept every stated bound (``campaign.analysis.bounds``);
- ``stopped``: the solver raised :class:`campaign.errors.SolverDivergence`; the row has its
  ``reason``, ``time`` (s), ``step`` and ``particle`` (-1 for a global failure such as the time step);
- ``violated``: ran its full duration but broke a stated bound, named in ``violated`` (a finding);
- ``not finished``: the wall-clock guard ``max_wall`` (s) ended it first (no verdict; the bounds
  broken so far are still listed in ``violated``).

No case ends silently: any other exception propagates. ``stability_table(rows)`` turns rows into
the table of the report (one entry per case along the ``case`` dimension).

``physics`` (``PHYSICS_MODES``) picks the terms a case runs with: ``reference``, the reference
preset with every term on (the solver's stress test), or ``auto``, the terms a ``fidelity: auto``
campaign gives the scene (``campaign.fidelity.physics.recommend_sph``: LES and shifting follow the
scene), with the matrix's and the case's own settings as overrides; the row's ``physics`` says
which terms ran.
"""

from __future__ import annotations

import math
import time as _time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
import xarray as xr

from campaign.analysis.bounds import BOUNDS, bound_violations, run_bounds
from campaign.errors import InputError, SolverDivergence
from campaign.fidelity.measures import scene_measures
from campaign.fidelity.physics import recommend_sph
from campaign.scene import STANDARD_GRAVITY, Scene, Tank
from campaign.sph.model import sound_speed
from campaign.sph.settings import SPHSettings
from campaign.sph.solver import Simulation

__all__ = [
    "StabilityCase",
    "CASES",
    "OUTCOMES",
    "PHYSICS_MODES",
    "ROW_FIELDS",
    "case_names",
    "run_case",
    "row_from_simulation",
    "stability_table",
]

OUTCOMES = ("stable", "stopped", "violated", "not finished")

PHYSICS_MODES = ("reference", "auto")
"""The terms a case runs with: the reference preset's, or those a ``fidelity: auto`` campaign advises."""

SAMPLES_PER_PERIOD = 50
"""Probe and diagnostic samples per forcing period (the energy budget's time grid)."""

REFERENCE_SOUND_SPEED = sound_speed(SPHSettings(), STANDARD_GRAVITY, Tank().fill_depth)
"""c0 of the weakly compressible rule at the reference scene: 10 max(U_max = 2 m/s, sqrt(g h)) = 20 m/s."""


@dataclass(frozen=True)
class StabilityCase:
    """One case of the matrix: the scene, the numerics changed from the reference preset, the length.

    ``amplitude`` A/L (0: still water), ``period_ratio`` T/T1 (T1 of this case's depth; for still
    water it only sets the sampling interval T/50), ``fill_depth`` and ``tank_height`` (m, tank
    length 1 m), ``numerics``: SPHSettings fields over ``preset("reference")``; ``periods``: forcing
    periods (None: the matrix's), ``duration``: simulated seconds instead (the long run);
    ``resolution``: a fixed N = h/dr (None: the matrix's).
    """

    description: str
    amplitude: float
    period_ratio: float
    fill_depth: float = 0.35
    tank_height: float = 1.0
    numerics: Mapping[str, Any] = field(default_factory=dict)
    periods: float | None = None
    duration: float | None = None
    resolution: int | None = None

    def scene(self) -> Scene:
        tank = Tank(height=self.tank_height, fill_depth=self.fill_depth)
        return Scene.from_ratios(self.amplitude, self.period_ratio, tank=tank)

    def settings(self, resolution: int, base: Mapping[str, Any] | None = None,
                 physics: str = "reference") -> SPHSettings:
        """The reference preset with ``base`` (SPHSettings fields, for a whole matrix), then the case's
        own ``numerics`` over it (so a control such as still-noshift stays what it is); with
        ``physics="auto"`` the scene's advised terms (``recommend_sph``) under those two."""
        if physics not in PHYSICS_MODES:
            raise InputError("stability.physics", physics, f"one of {', '.join(PHYSICS_MODES)}")
        fixed = {**dict(base or {}), **dict(self.numerics)}
        settings = SPHSettings.preset("reference", resolution=self.resolution or resolution, **fixed)
        if physics == "auto":
            scene = self.scene()
            settings = recommend_sph(scene, scene_measures(scene), base=settings, overrides=fixed).settings
        return settings

    def simulated_seconds(self, periods: float) -> float:
        """The case's duration (s): ``duration``, else its own or the matrix's ``periods`` times T."""
        if self.duration is not None:
            return float(self.duration)
        return float(self.periods if self.periods is not None else periods) * self.scene().sway.period

    @property
    def still(self) -> bool:
        return self.amplitude == 0.0


CASES: dict[str, StabilityCase] = {
    "resonant": StabilityCase("A/L = 0.01 at exactly T = T1 (the linear response is unbounded)", 0.01, 1.0),
    "A0.05-T1": StabilityCase("the largest amplitude A/L = 0.05 at exactly T = T1 (violent, breaking)", 0.05, 1.0),
    "A0.05-T0.5": StabilityCase("A/L = 0.05 at the short-period end T/T1 = 0.5 (near T3)", 0.05, 0.5),
    "A0.05-T1.6": StabilityCase("A/L = 0.05 at the long-period end T/T1 = 1.6", 0.05, 1.6),
    "coarsest-N10": StabilityCase("the coarsest resolution N = 10 at the resonant peak A/L = 0.01, T/T1 = 1.044",
                                  0.01, 1.044, resolution=10),
    "still-300s": StabilityCase("still water for 300 s, the reference study's record length (still-level drift)",
                                0.0, 1.0, duration=300.0),
    "forced-300s": StabilityCase("A/L = 0.01 at T/T1 = 1.5 for 300 s: the record length with forcing, in the linear "
                                 "regime, where the motion's energy is smallest against a drift of the numerics",
                                 0.01, 1.5, duration=300.0),
    "violent-300s": StabilityCase("A/L = 0.03 at T/T1 = 0.867 for 300 s: the record length in the study's violent "
                                  "scene, where the masses carrying the shift's flux drift fastest", 0.03, 0.867,
                                  duration=300.0),
    "still-noshift": StabilityCase("control of still-300s: the same 300 s with particle shifting off, to tell "
                                   "the shifting's share of an energy or level drift", 0.0, 1.0,
                                   numerics={"shifting": "none"}, duration=300.0),
    "still-300s-mass-flux": StabilityCase("still-300s with the particle masses carrying the shift's flux "
                                          "(sph mass_flux, delta-ALE-SPH): is the lift the fixed masses'",
                                          0.0, 1.0, numerics={"mass_flux": True}, duration=300.0),
    "forced-300s-mass-flux": StabilityCase("forced-300s with the particle masses carrying the shift's flux "
                                           "(sph mass_flux)", 0.01, 1.5, numerics={"mass_flux": True}, duration=300.0),
    "c0-limit": StabilityCase("c0 at the weakly compressible limit 10 max(U_max, sqrt(g h)) = 20 m/s, "
                              "A/L = 0.03 at T1", 0.03, 1.0, numerics={"sound_speed_factor": 10.0}),
    "c0-below": StabilityCase("c0 = 0.7 x the limit (14 m/s), inside the solver's 1.5 margin, A/L = 0.03 at T1",
                              0.03, 1.0, numerics={"sound_speed": 0.7 * REFERENCE_SOUND_SPEED}),
    "c0-far-below": StabilityCase("c0 = 0.3 x the limit (6 m/s): the hydrostatic pressure alone breaks the rule",
                                  0.03, 1.0, numerics={"sound_speed": 0.3 * REFERENCE_SOUND_SPEED}),
    "cfl-acoustic-0.6": StabilityCase("acoustic CFL 0.6 (the reference) in still water with density diffusion off, "
                                      "so that the acoustic bound is the only active one (with it on, the capped "
                                      "diffusion bound, >= 2 h/c0 = 1.0 R/c0, takes over above CFL 1)", 0.0, 1.0,
                                      numerics={"cfl_acoustic": 0.6, "density_diffusion": "none"}),
    "cfl-acoustic-1.5": StabilityCase("acoustic CFL 1.5, 2.5 x the reference, same still water without density "
                                      "diffusion", 0.0, 1.0, numerics={"cfl_acoustic": 1.5, "density_diffusion": "none"}),
    "cfl-diffusion-0.1": StabilityCase("density-diffusion factor 0.1 R^2, at RK4's limit 0.102 R^2, A/L = 0.03 at T1, "
                                       "with the uncapped dynamic law (c_delta_cap 0), where the diffusion bound is "
                                       "the active one (under the preset's cap dt_diffusion >= 40 C_d h/c0 never "
                                       "undercuts the acoustic 1.2 h/c0)", 0.03, 1.0,
                                       numerics={"cfl_diffusion": 0.1, "c_delta_cap": 0.0}),
    "cfl-diffusion-0.2": StabilityCase("density-diffusion factor 0.2 R^2, twice RK4's limit, same uncapped scene",
                                       0.03, 1.0, numerics={"cfl_diffusion": 0.2, "c_delta_cap": 0.0}),
    "fill-0.1": StabilityCase("shallow fill h = 0.1 L (below the critical depth), A/L = 0.01 at its T1; "
                              "3 periods: at N = 10 it has 3.5 x the particles and a 3.5 x smaller step",
                              0.01, 1.0, fill_depth=0.1, periods=3.0),
    "fill-0.6": StabilityCase("deep fill h = 0.6 L, A/L = 0.01 at its T1", 0.01, 1.0, fill_depth=0.6),
    "roof": StabilityCase("water reaching the roof: tank height 0.45 m (freeboard 0.1 m), A/L = 0.05 at T1",
                          0.05, 1.0, tank_height=0.45),
}
"""The matrix of issue 7 ("Stability at the extremes"), each case documented by its description."""

ROW_FIELDS = (
    "case", "description", "resolution", "outcome", "reason", "violated", "time", "duration", "step", "particle",
    "wall_time", "particles_start", "particles_end", "particles_outside", "wall_reflections", "max_density_deviation",
    "volume_drift", "energy_budget_fraction", "still_level_drift", "mass_deviation", "max_height_ratio",
    "dt_limited_by", "physics",
)
"""Keys of a row: ``time`` where the run ended (s) of its planned ``duration`` (s); ``wall_time``
(s); ``particles_outside`` at the end; ``wall_reflections``: particles mirrored back through a
wall (sph.walls.reflect_crossings: counted, not a broken bound, since the mirror wall lets them
drift); ``still_level_drift`` in dr (NaN for forced cases); ``mass_deviation``: the largest
|m_i / m_i(0) - 1| (0 with fixed masses);
``max_height_ratio``: the highest particle seen over the tank height (1: the roof);
``dt_limited_by``: the share of the samples at which each time-step bound was active; ``violated``: ";"-joined
names of the broken bounds (empty when none); ``physics``: the mode and the terms that ran
("auto: les off, shifting none")."""


class _WallLimit(Exception):
    """The case used up its wall-clock allowance (not a solver failure)."""


def case_names(cases: str | Sequence[str] = "all") -> list[str]:
    """The case names selected by ``cases`` ("all" or a list of names); InputError for unknown ones."""
    if isinstance(cases, str):
        if cases != "all":
            raise InputError("stability.cases", cases, f"'all' or a list of: {', '.join(CASES)}")
        return list(CASES)
    for name in cases:
        if name not in CASES:
            raise InputError("stability.cases", name, f"one of {', '.join(CASES)}")
    return list(cases)


def _limiting_bounds(diagnostics: Mapping[str, np.ndarray]) -> str:
    """Share of the samples at which each time-step bound was the active one, most frequent first
    ("diffusion 0.78, acoustic 0.22"); the t = 0 sample has no bound yet."""
    names = ("acoustic", "force", "viscous", "diffusion")
    bounds = np.vstack([np.asarray(diagnostics[f"dt_{n}"], dtype=float) for n in names])[:, 1:]
    bounds = bounds[:, np.isfinite(bounds).any(axis=0)]
    if bounds.shape[1] == 0:
        return ""
    counts = Counter(names[k] for k in np.argmin(np.where(np.isfinite(bounds), bounds, np.inf), axis=0))
    return ", ".join(f"{name} {count / bounds.shape[1]:.2f}" for name, count in counts.most_common())


def _terms(physics: str, settings: SPHSettings) -> str:
    """The ``physics`` column: the mode and the terms that follow the scene, as they ran."""
    return f"{physics}: les {'on' if settings.les else 'off'}, shifting {settings.shifting}"


def row_from_simulation(name: str, case: StabilityCase, sim: Simulation, *, outcome: str, reason: str = "",
                        step: int | None = None, particle: int = -1, wall_time: float, duration: float,
                        particles_start: int, max_height: float, physics: str = "reference") -> dict[str, Any]:
    """The row of a finished, stopped or cut-off run (``ROW_FIELDS``); ``outcome`` becomes
    "violated" when a run that went its full duration breaks a bound."""
    d = sim.diagnostics()
    t, eta = sim.series()
    m = sim.model
    outside = sim.particles_outside()
    measures = run_bounds(d, eta, fluid_mass=float(np.sum(sim.mass)), gravity=sim.scene.gravity, dr=m.dr,
                          tank_length=m.length, still=case.still, particles_start=particles_start,
                          particles_end=sim.n_fluid, particles_outside=outside)
    broken = bound_violations(measures)
    row: dict[str, Any] = {
        "case": name, "description": case.description, "resolution": sim.settings.resolution,
        "outcome": outcome, "reason": reason, "violated": ";".join(broken), "time": float(sim.time),
        "duration": float(duration), "step": int(sim.steps if step is None else step), "particle": int(particle),
        "wall_time": float(wall_time), "particles_start": int(particles_start), "particles_end": sim.n_fluid,
        "particles_outside": outside, "wall_reflections": int(d["wall_reflections"][-1]) if t.size else 0,
        **{key: measures[key] for key in BOUNDS},
        "max_height_ratio": float(max_height / m.height),
        "dt_limited_by": _limiting_bounds(d),
        "physics": _terms(physics, sim.settings),
    }
    if outcome == "stable" and broken:
        row["outcome"] = "violated"
        row["reason"] = "broke " + ", ".join(broken)
    return row


def run_case(name: str, resolution: int = 10, periods: float = 8.0, max_wall: float = 1800.0,
             duration: float | None = None, numerics: Mapping[str, Any] | None = None,
             physics: str = "reference") -> dict[str, Any]:
    """Run case ``name`` at N = ``resolution`` for its duration (``periods`` forcing periods unless
    the case fixes its own; ``duration`` in s overrides both, for a quick look), at most
    ``max_wall`` wall seconds; return its row (module docstring). ``numerics``: SPHSettings fields
    over the reference preset for this run, under the case's own; ``physics``: "reference" or
    "auto" (``StabilityCase.settings``)."""
    if name not in CASES:
        raise InputError("case", name, f"one of {', '.join(CASES)}")
    if not (isinstance(max_wall, (int, float)) and max_wall > 0):
        raise InputError("max_wall", max_wall, "a number of wall seconds > 0")
    case = CASES[name]
    scene = case.scene()
    if duration is not None and not (isinstance(duration, (int, float)) and 0 < duration < math.inf):
        raise InputError("duration", duration, "a finite number of simulated seconds > 0, or None")
    duration = float(duration) if duration is not None else case.simulated_seconds(periods)
    sim = Simulation(scene, case.settings(resolution, numerics, physics), scene.sway.period / SAMPLES_PER_PERIOD)
    n0 = sim.n_fluid
    highest = [float(np.max(sim.particles()["y"]))]
    start = _time.perf_counter()

    def watch(s: Simulation) -> None:
        highest[0] = max(highest[0], float(np.max(s.particles()["y"])))
        if _time.perf_counter() - start > max_wall:
            raise _WallLimit

    kw: dict[str, Any] = {"outcome": "stable"}
    try:
        sim.advance(duration, progress=watch)
    except SolverDivergence as exc:
        kw = {"outcome": "stopped", "reason": exc.reason, "step": exc.step, "particle": exc.particle}
    except _WallLimit:
        kw = {"outcome": "not finished", "reason": f"wall-time guard: {max_wall:g} s used before t = {duration:g} s"}
    return row_from_simulation(name, case, sim, wall_time=_time.perf_counter() - start, duration=duration,
                               particles_start=n0, max_height=highest[0], physics=physics, **kw)


def stability_table(rows: Sequence[Mapping[str, Any]]) -> xr.Dataset:
    """Rows -> a Dataset with one variable per row field along the ``case`` dimension (bounds as attrs)."""
    if not rows:
        raise InputError("rows", list(rows), "at least one stability row")
    data = {}
    for key in ROW_FIELDS[1:]:
        values = [row[key] for row in rows]
        if all(isinstance(v, str) for v in values):
            data[key] = ("case", np.array(values, dtype=object))
        else:
            data[key] = ("case", np.array(values, dtype=float if isinstance(values[0], float) else None))
    ds = xr.Dataset(data, coords={"case": [row["case"] for row in rows]})
    units = {"time": "s", "duration": "s", "wall_time": "s", "still_level_drift": "dr"}
    for key, unit in units.items():
        ds[key].attrs["units"] = unit
    ds.attrs.update({f"bound_{k}": v for k, v in BOUNDS.items()})
    ds.attrs["title"] = "SPH stability at the extremes (issue 7)"
    return ds
