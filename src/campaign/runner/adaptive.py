"""Adaptive stopping of a run (``campaign run --adaptive-stop``): end when the answer is known.

The rule is ``campaign.analysis.stopping.StoppingRule``; its ``max_periods`` is the run's own
duration (``--periods``). An SPH run is advanced one forcing period at a time and stops at the
first whole period where ``stop_decision`` says so (snapshots due before then are taken on the
way, later ones are skipped with a warning); the theory models (seconds) run to the end and their
series is cut where ``first_stop`` finds the stop, which is the series an adaptive run gives.
The run file records ``adaptive_stop`` (the reason), ``adaptive_stop_periods`` (where it
stopped), ``adaptive_stop_window_start`` (the transient, in periods, that reduces the stopped run
over its converged trailing window) and the rule.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace
from typing import Any, Callable

import numpy as np

from campaign.analysis.stopping import StopDecision, StoppingRule, first_stop, stop_decision
from campaign.config import RunConfig
from campaign.runner.models import ModelOutput

__all__ = ["rule_for", "stop_attrs", "truncate_at_stop", "advance_adaptive"]

log = logging.getLogger(__name__)


def rule_for(config: RunConfig, rule: StoppingRule) -> StoppingRule:
    """``rule`` with ``max_periods`` set to the run's duration (and min_periods no larger)."""
    return replace(rule, max_periods=config.periods, min_periods=min(rule.min_periods, config.periods))


def stop_attrs(decision: StopDecision | None, rule: StoppingRule) -> dict[str, Any]:
    """Run-file attributes of an adaptive run: the decision that ended it (a stop, or the one at the
    maximum duration, whose window is the one its WEFD uses), or None (ran to the end)."""
    if decision is None:
        return {"adaptive_stop": "ran to the end", **rule.to_attrs()}
    return {"adaptive_stop": decision.reason, "adaptive_stop_periods": int(decision.periods),
            "adaptive_stop_window_start": int(decision.periods - decision.window), **rule.to_attrs()}


def truncate_at_stop(config: RunConfig, result: ModelOutput, rule: StoppingRule) -> ModelOutput:
    """The series a theory run would have produced with adaptive stopping (cut at the stop)."""
    if result.status != "ok":
        return result
    scene = config.scene
    decision = first_stop(result.time, result.eta, scene.sway.period, scene.natural_period(1), rule)
    attrs = {**result.attrs, **stop_attrs(decision if decision.stop else None, rule)}
    if not decision.stop:
        return replace(result, attrs=attrs)
    keep = result.time <= decision.periods * scene.sway.period + 0.5 * config.output_interval
    steps = int(round(result.steps * decision.periods / config.periods))
    log.info("adaptive stop at %d of %g periods: %s", decision.periods, config.periods, decision.reason)
    state = None if result.state is None else {k: v[:, keep] for k, v in result.state.items()}
    return replace(result, time=result.time[keep], eta=result.eta[:, keep], steps=steps, attrs=attrs, state=state)


def advance_adaptive(sim: Any, config: RunConfig, rule: StoppingRule, progress: Callable[[Any], None],
                     pending: list[tuple[float, float]], snapshot: Callable[[Any, float], None]) -> StopDecision | None:
    """Advance ``sim`` period by period to the stop or to ``config.duration``.

    Returns the decision that stopped it; at the end, None for the noise-free rule (ran to the
    end) and, for the noise-aware rule, the decision there (its window, sized by the noise, is the
    stopped run's WEFD window). ``pending`` (sample time, requested time) snapshots are taken when
    the run passes them.
    """
    period = config.scene.sway.period
    t1 = config.scene.natural_period(1)
    k = int(math.floor(sim.time / period + 1e-9)) + 1
    queue = sorted(pending)
    while True:
        t_k = min(k * period, config.duration)
        while queue and queue[0][0] <= t_k + 1e-12:
            sample, requested = queue.pop(0)
            sim.advance(sample, progress=progress)
            snapshot(sim, requested)
        sim.advance(t_k, progress=progress)
        if t_k >= config.duration - 1e-12:
            if rule.noise_z == 0 or k < rule.window_periods:
                return None
            time, eta = sim.series()
            return stop_decision(np.asarray(time), np.asarray(eta), period, t1, rule)
        if k >= rule.min_periods:
            time, eta = sim.series()
            decision = stop_decision(np.asarray(time), np.asarray(eta), period, t1, rule)
            if decision.stop:
                for _, requested in queue:
                    log.warning("snapshot at t = %.6g s skipped: the run stopped at t = %.6g s", requested, t_k)
                log.info("adaptive stop at %d of %g periods: %s", k, config.periods, decision.reason)
                return decision
        k += 1
