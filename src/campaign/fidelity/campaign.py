"""``fidelity: auto`` for campaign runs: one level per grid point, recorded with the run.

A campaign point needs a run file, so the automatic choice of a campaign considers the levels
with a ``campaign run`` model (``RUN_LEVELS``: linear, modal, sph) up to the region's ``model``,
which becomes the ceiling: ``model: sph, resolution: 20, fidelity: auto`` runs each point with
the cheapest of linear, modal and SPH(20) that is valid there. The Duffing steady state is a
table, not a series; where it is valid the campaign's duffing theory table shows it.

- ``auto_numerics(numerics)``: the --numerics document of an auto run: the theory models
  (linear, modal) get one damping ratio, the modal section's if it sets one, else
  ``FidelityThresholds.damping`` (0.01), unless their own section sets it; the choice's
  estimates use that damping too, so a point judged by the damped steady response is also run
  damped (the linear model's own default is undamped, whose free modes never decay).
- ``auto_run_options(options, numerics)``: the ``campaign run`` options with the model (and the
  resolution, dropped below SPH) chosen for the scene they describe, the filled numerics, and
  the run-file attributes that record the choice (``FidelityChoice.to_attrs``: level, reason,
  alternatives, criteria, thresholds). ``campaign run --fidelity auto`` and ``campaign.grid``
  both call it, so the run id the workflow expects and the run ``campaign run`` makes agree.
  Where the choice is SPH the physics terms follow the scene too: the automatic changes of
  ``campaign.fidelity.physics.recommend_sph`` (LES, shifting) go into the ``sph`` numerics, under
  any key the caller's ``sph`` section sets (an override always wins), are logged, and the whole
  advice is recorded as the run-file attribute ``fidelity_sph_advice`` (JSON).
- ``physics_run_options(options, numerics)``: ``physics: auto`` (``campaign run --physics auto``):
  the model stays SPH at every point and only its terms follow the scene, as above. It is the
  long-run setting: every shifting law with fixed masses gains energy over a 300 s record in a
  quiet scene, and the advised terms (no shifting below the wave slope 0.1) keep such a run
  within the stated bounds (docs/stability.md).
"""

from __future__ import annotations

import json
from dataclasses import replace
from typing import Any, Mapping

from campaign.config import build_run_config
from campaign.errors import InputError
from campaign.fidelity.choice import FidelityChoice, choose
from campaign.fidelity.criteria import DEFAULT_THRESHOLDS, FidelityThresholds
from campaign.fidelity.levels import RUN_LEVELS, levels_up_to
from campaign.fidelity.measures import scene_measures
from campaign.fidelity.physics import recommend_sph
from campaign.scene import Scene

__all__ = ["FIDELITY_MODES", "PHYSICS_MODES", "grid_choice", "auto_numerics", "auto_run_options",
           "physics_run_options"]

FIDELITY_MODES = ("fixed", "auto")
"""``fixed``: every point runs the given model; ``auto``: the model is the ceiling of the choice."""

PHYSICS_MODES = ("reference", "auto")
"""SPH terms of a run: ``reference``: as its settings say; ``auto``: LES and shifting follow the scene."""


def grid_choice(scene: Scene, ceiling: str, resolution: int | None = None,
                thresholds: FidelityThresholds = DEFAULT_THRESHOLDS) -> FidelityChoice:
    """The choice among the run levels up to ``ceiling`` (a ``campaign run`` model) for ``scene``."""
    if ceiling not in RUN_LEVELS:
        raise InputError("model", ceiling, f"the ceiling of fidelity: auto must be one of {', '.join(RUN_LEVELS)}")
    return choose(scene, thresholds, levels=levels_up_to(ceiling, RUN_LEVELS), resolution=resolution)


def auto_numerics(numerics: Mapping[str, Mapping[str, Any]] | None,
                  thresholds: FidelityThresholds = DEFAULT_THRESHOLDS) -> dict[str, dict[str, Any]]:
    """``numerics`` with the damping of the theory models filled in (module docstring)."""
    out = {k: dict(v) for k, v in (numerics or {}).items()}
    damping = out.get("modal", {}).get("damping", thresholds.damping)
    for model in ("linear", "modal"):
        out.setdefault(model, {}).setdefault("damping", damping)
    return out


def _advise_sph(base, measures, numerics: dict[str, dict[str, Any]], thresholds: FidelityThresholds) -> str:
    """Put ``recommend_sph``'s automatic changes for ``base`` (a RunConfig of model sph) into
    ``numerics["sph"]`` under every key that section sets itself (an override always wins); returns
    the whole advice as the JSON of the run-file attribute ``fidelity_sph_advice``."""
    own = dict(numerics.get("sph", {}))
    advice = recommend_sph(base.scene, measures, base=base.settings, thresholds=thresholds, overrides=own)
    numerics["sph"] = {**{a.name: a.value for a in advice.advice if a.source == "auto" and a.changed}, **own}
    return json.dumps([a.to_dict() for a in advice.advice])


def auto_run_options(options: Mapping[str, Any], numerics: Mapping[str, Mapping[str, Any]] | None = None,
                     thresholds: FidelityThresholds = DEFAULT_THRESHOLDS
                     ) -> tuple[dict[str, Any], dict[str, dict[str, Any]], dict[str, Any]]:
    """The chosen ``campaign run`` options, the filled numerics and the attributes recording the choice.

    ``options["model"]`` (default sph) is the ceiling; its resolution (SPH) is the sph level's N.
    """
    ceiling = options.get("model") or RUN_LEVELS[-1]
    numerics = auto_numerics(numerics, thresholds)
    damping = float(numerics["modal"]["damping"])
    if damping > 0 and damping != thresholds.damping:
        thresholds = replace(thresholds, damping=damping)
    base = build_run_config({**options, "model": ceiling}, numerics)
    resolution = base.settings.resolution if ceiling == "sph" else None
    choice = grid_choice(base.scene, ceiling, resolution, thresholds)
    chosen = dict(options)
    chosen["model"] = choice.run_model
    attrs = {**choice.to_attrs(), "fidelity": "auto", "fidelity_ceiling": ceiling}
    if choice.run_model == "sph":
        attrs["fidelity_sph_advice"] = _advise_sph(base, choice.measures, numerics, thresholds)
    else:
        chosen["resolution"] = None
        chosen["backend"] = None  # --backend applies to the SPH model only
    return chosen, numerics, attrs


def physics_run_options(options: Mapping[str, Any], numerics: Mapping[str, Mapping[str, Any]] | None = None,
                        thresholds: FidelityThresholds = DEFAULT_THRESHOLDS
                        ) -> tuple[dict[str, dict[str, Any]], dict[str, Any]]:
    """The numerics of an SPH run whose terms follow its scene, and the attributes recording it.

    ``options`` are ``campaign run`` options of model sph; the advised changes of ``recommend_sph``
    go into the ``sph`` section under every key it sets itself (an override always wins).
    """
    if (options.get("model") or "sph") != "sph":
        raise InputError("physics", "auto", f"applies to model sph only (model: {options.get('model')})")
    out = {k: dict(v) for k, v in (numerics or {}).items()}
    base = build_run_config({**options, "model": "sph"}, out)
    advice = _advise_sph(base, scene_measures(base.scene, thresholds.damping), out, thresholds)
    return out, {"physics": "auto", "fidelity_sph_advice": advice}
