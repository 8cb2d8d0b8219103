"""The fidelity ladder: the models of a scene, cheapest first, in a registry.

Each level names the ``campaign run`` model that produces its run file (``run_model``; None for
the Duffing steady state, which is a table, not a series) and a rough cost per scene measured on
a 2-core box (docs/theory.md 7 and benchmarks/): linear milliseconds, Duffing tens of milliseconds,
modal ODEs seconds (120 periods), SPH hours at N = 40. The criteria of each level live in
``campaign.fidelity.criteria``; a new level is one entry here and one function there.
"""

from __future__ import annotations

from dataclasses import dataclass

from campaign.errors import InputError

__all__ = ["Level", "LEVELS", "LEVEL_NAMES", "RUN_LEVELS", "level", "levels_up_to"]


@dataclass(frozen=True)
class Level:
    """One rung: ``name``, ``run_model`` (the campaign run model or None), ``cost`` (s per scene,
    order of magnitude on a 2-core box) and what it is (``description``)."""

    name: str
    run_model: str | None
    cost: float
    description: str


LEVELS: tuple[Level, ...] = (
    Level("linear", "linear", 3e-3, "linear modal theory, steady damped response (docs/theory.md 2)"),
    Level("duffing", None, 2e-2,
          "secular (Duffing) steady branches of the first mode with modes 2, 3 (docs/theory.md 4)"),
    Level("modal", "modal", 4.0, "nonlinear multimodal ODEs integrated from rest (docs/theory.md 3)"),
    Level("sph", "sph", 3.6e3, "delta-LES-SPH at resolution N = h/dr (cost grows like N^3)"),
)
"""The ladder, cheapest first."""

LEVEL_NAMES: tuple[str, ...] = tuple(lv.name for lv in LEVELS)

RUN_LEVELS: tuple[str, ...] = tuple(lv.name for lv in LEVELS if lv.run_model is not None)
"""Levels that write a run file (what a campaign grid point can be run with)."""


def level(name: str) -> Level:
    """The level called ``name`` (InputError naming ``fidelity`` otherwise)."""
    for lv in LEVELS:
        if lv.name == name:
            return lv
    raise InputError("fidelity", name, f"must be one of {', '.join(LEVEL_NAMES)} or auto")


def levels_up_to(ceiling: str, names=LEVEL_NAMES) -> tuple[str, ...]:
    """The levels of ``names`` no more expensive than ``ceiling``, cheapest first."""
    top = LEVEL_NAMES.index(level(ceiling).name)
    return tuple(n for n in LEVEL_NAMES[: top + 1] if n in names)
