"""Physics terms of an SPH run that follow the scene: documented recommendations on SPHSettings.

The reference model (``SPHSettings.preset("reference")``) switches on Smagorinsky LES everywhere.
A standing sloshing wave that does not steepen is irrotational outside thin laminar Stokes layers
that SPH does not resolve anyway; there the sub-grid viscosity nu_T = (Cs l)^2 |D| only adds
damping and costs a strain evaluation per pair. ``recommend_sph`` keeps LES where

- the Reynolds number Re = U h / nu of the predicted flow reaches ``les_reynolds`` (a flow that
  can become turbulent; U = omega |beta1| / tanh(k1 h), the surface velocity of the standing
  wave, docs/theory.md 2), **and**
- the resolved strain concentrates at the particle scale: the predicted wave slope
  max(k1 |beta1|, k3 |beta3|) (``SceneMeasures.wave_slope``: mode 3 too, which resonates near
  T/T1 = 0.52 and is the steep wave there) reaches ``breaking_steepness`` (breaking, docs/theory.md 6)
  or the predicted elevation reaches the roof (impact jets);

and switches it off (with van Driest damping, which only acts inside LES) elsewhere. The
estimate nu_T / nu at the wave strain |D| ~ k1 U is reported with the advice.

Particle shifting repairs the disorder a flow makes in the particle arrangement. In a standing
wave of slope S = max(k1 |beta1|, k3 |beta3|) (``SceneMeasures.wave_slope``) the particles run
on closed paths whose strain amplitude is S, so below ``shifting_slope`` (no roof impact) the
arrangement stays close to its start lattice without shifting, while every shifting law gains
energy over a long record (the stability matrix's forced-300s and still-300s: docs/stability.md); there
``shifting`` is advised ``none``, elsewhere the base law is kept. Every change is a
:class:`TermAdvice` with its reason; ``overrides`` (a mapping of SPHSettings fields) always win
and are logged, as is every automatic change. Nothing here edits the solver: the result is a new
SPHSettings (``SPHSettings.replace``).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any, Mapping

from campaign.fidelity.criteria import DEFAULT_THRESHOLDS, FidelityThresholds
from campaign.fidelity.measures import SceneMeasures
from campaign.scene import Scene
from campaign.sph.settings import SPHSettings

__all__ = ["TermAdvice", "SPHAdvice", "recommend_sph"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TermAdvice:
    """One setting: ``name`` (an SPHSettings field), the ``value`` advised, whether it ``changed``
    the base settings, ``source`` ("auto" or "override") and the ``reason`` with its numbers."""

    name: str
    value: Any
    changed: bool
    source: str
    reason: str

    def to_dict(self) -> dict:
        return {"name": self.name, "value": self.value, "changed": self.changed, "source": self.source,
                "reason": self.reason}


@dataclass(frozen=True)
class SPHAdvice:
    """The advised ``settings``, the ``advice`` per setting, and the flow estimates behind it."""

    settings: SPHSettings
    advice: tuple[TermAdvice, ...]
    reynolds: float
    eddy_viscosity_ratio: float

    def to_dict(self) -> dict:
        return {"settings": self.settings.to_dict(), "advice": [a.to_dict() for a in self.advice],
                "reynolds": self.reynolds, "eddy_viscosity_ratio": self.eddy_viscosity_ratio}


def _flow(scene: Scene, m: SceneMeasures, settings: SPHSettings) -> tuple[float, float, float]:
    """Surface velocity U (m/s), Re = U h / nu, and nu_T / nu at the wave strain k1 U."""
    L, h = scene.tank.length, scene.tank.fill_depth
    k1 = math.pi / L
    u = scene.sway.angular_frequency * m.beta1 * L / math.tanh(k1 * h)
    nu = max(settings.viscosity, 1e-12)
    dr = h / settings.resolution
    length = settings.filter_length_ratio * 2.0 * settings.smoothing_ratio * dr
    nu_t = (settings.smagorinsky * length) ** 2 * k1 * u
    return u, u * h / nu, nu_t / nu


def recommend_sph(scene: Scene, measures: SceneMeasures, base: SPHSettings | None = None,
                  thresholds: FidelityThresholds = DEFAULT_THRESHOLDS,
                  overrides: Mapping[str, Any] | None = None) -> SPHAdvice:
    """Advised SPHSettings for ``scene`` starting from ``base`` (default: the reference preset)."""
    base = base or SPHSettings.preset("reference", resolution=thresholds.sph_resolution)
    overrides = dict(overrides or {})
    u, re, eddy = _flow(scene, measures, base)
    breaking = measures.wave_slope >= thresholds.breaking_steepness
    roof = measures.eta_max >= measures.freeboard
    turbulent = re >= thresholds.les_reynolds
    les = bool(turbulent and (breaking or roof))
    gentle = measures.wave_slope < thresholds.shifting_slope
    quiet = bool(gentle and not roof)
    shifting = "none" if quiet else base.shifting
    why = (f"Re = U h/nu = {re:.3g} ({'>=' if turbulent else '<'} {thresholds.les_reynolds:g}, U = {u:.3g} m/s), "
           f"wave slope max(k1|beta1|, k3|beta3|) = {measures.wave_slope:.3g} "
           f"({'>=' if breaking else '<'} {thresholds.breaking_steepness:g}), "
           f"eta_max = {measures.eta_max:.3g} {'>=' if roof else '<'} freeboard {measures.freeboard:.3g}, "
           f"nu_T/nu at the wave strain = {eddy:.3g}")
    slope = (f"wave slope max(k1|beta1|, k3|beta3|) = {measures.wave_slope:.3g} "
             f"({'<' if gentle else '>='} {thresholds.shifting_slope:g}), "
             f"roof impact {'predicted' if roof else 'not predicted'}")
    reasons = {
        "les": f"LES {'on' if les else 'off'}: {why}",
        "van_driest": f"van Driest damping acts only inside LES (les = {les})",
        "shifting": (f"shifting off: the particles' paths stay closed ({slope})" if quiet
                     else f"shifting as the base sets it ({base.shifting}): the flow may disorder the particles ({slope})"),
    }
    advised = {"les": les, "van_driest": les and base.van_driest, "shifting": shifting}
    advice = []
    for name, value in advised.items():
        if name in overrides:
            continue
        advice.append(TermAdvice(name, value, getattr(base, name) != value, "auto", reasons[name]))
    for name, value in overrides.items():
        advice.append(TermAdvice(name, value, getattr(base, name, None) != value, "override", "set by the caller"))
    changes = {a.name: a.value for a in advice}
    settings = base.replace(**changes)
    for a in advice:
        if a.changed:
            log.info("sph.%s = %r (%s): %s", a.name, a.value, a.source, a.reason)
    return SPHAdvice(settings=settings, advice=tuple(advice), reynolds=re, eddy_viscosity_ratio=eddy)
