"""The term-resolved energy budget of an SPH run over a time window (docs/solver.md 14).

An SPH run's diagnostics carry, next to the energies E_k, E_p, E_c (J per metre of breadth), one
cumulative series ``energy_<term>`` per term of the discrete equations (the work that term has
done on the fluid since t = 0: pressure, the viscosities and their wall parts, density diffusion,
shifting, the mass flux and the frame force's ``energy_frame``). Over a window [t0, t1] the change
of E = E_k + E_p + E_c equals the sum of the terms' work plus a remainder (the time integration's
error), and each dissipative term's share of what the frame feeds in says which term sets a forced
wave's size. Analysis reads the term names from the diagnostics' keys, so it imports no solver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from campaign.errors import InputError

__all__ = ["TermBudget", "window_budget", "budget_terms"]

PREFIX = "energy_"


def budget_terms(diagnostics: Mapping[str, np.ndarray]) -> list[str]:
    """Names of the budget terms a run's diagnostics hold (without the ``energy_`` prefix), in order."""
    return [k[len(PREFIX):] for k in diagnostics if k.startswith(PREFIX)]


@dataclass(frozen=True)
class TermBudget:
    """Energy budget of one window (J per metre of breadth).

    ``work``: each term's work on the fluid over the window (negative: it took energy out);
    ``energy_change``: E(t1) - E(t0); ``remainder``: energy_change - sum(work), the part no term
    accounts for; ``t0``, ``t1``: the window's sample times (s)."""

    t0: float
    t1: float
    work: dict[str, float]
    energy_change: float
    remainder: float

    @property
    def frame_work(self) -> float:
        """The frame force's work over the window (J/m): what the sway fed in."""
        return self.work.get("frame", 0.0)

    @property
    def dissipated(self) -> float:
        """Energy the terms other than the frame took out, net (J/m, > 0 when dissipative)."""
        return -sum(v for k, v in self.work.items() if k != "frame")

    def shares(self) -> dict[str, float]:
        """Each term's work over the reference scale: the frame's work when the frame fed energy in
        (a forced run: the share of the input each term takes, negative), else the magnitude of
        the energy change (a free decay: the share of the loss each term makes). The remainder's
        share is under the key ``remainder``."""
        scale = self.frame_work if abs(self.frame_work) > 1e-12 * max(1.0, abs(self.energy_change)) \
            else abs(self.energy_change)
        if scale == 0.0 or not math.isfinite(scale):
            return {k: math.nan for k in (*self.work, "remainder")}
        return {**{k: v / scale for k, v in self.work.items()}, "remainder": self.remainder / scale}

    def percent_row(self) -> dict[str, str]:
        """One table row: the reference scale of ``shares`` (J/m), then each term's, the energy
        change's and the remainder's share of it in per cent (docs/studies/energy_budget.csv)."""
        frame = abs(self.frame_work) > 1e-12 * max(1.0, abs(self.energy_change))
        scale = self.frame_work if frame else abs(self.energy_change)
        shares = self.shares()
        row = {"scale": "frame work" if frame else "energy lost", "scale_J_per_m": f"{scale:.4g}"}
        row.update({f"{k}_pct": f"{100 * v:+.1f}" for k, v in shares.items() if k != "remainder"})
        row["energy_change_pct"] = f"{100 * self.energy_change / scale:+.1f}" if scale else "nan"
        row["remainder_pct"] = f"{100 * shares['remainder']:+.2f}"
        return row


def window_budget(diagnostics: Mapping[str, np.ndarray], t0: float, t1: float) -> TermBudget:
    """The budget between the diagnostic samples nearest to ``t0`` and ``t1`` (s).

    Raises InputError when the run recorded no budget (no ``energy_*`` series, or NaN ones: a run
    without the budget) or the window is empty."""
    terms = budget_terms(diagnostics)
    if not terms:
        raise InputError("diagnostics", "(no energy_* series)", "a run that recorded the energy budget "
                         "(an SPH run of this version)")
    t = np.asarray(diagnostics["time"], dtype=float)
    if not (math.isfinite(t0) and math.isfinite(t1)) or t1 <= t0:
        raise InputError("window", (t0, t1), "t0 < t1, both finite (s)")
    i0 = int(np.argmin(np.abs(t - t0)))
    i1 = int(np.argmin(np.abs(t - t1)))
    if i1 <= i0:
        raise InputError("window", (t0, t1), f"a window holding two diagnostic samples; they span {t[0]:g}-{t[-1]:g} s")
    energy = sum(np.asarray(diagnostics[k], dtype=float) for k in
                 ("kinetic_energy", "potential_energy", "compressible_energy"))
    work = {name: float(diagnostics[PREFIX + name][i1] - diagnostics[PREFIX + name][i0]) for name in terms}
    if not all(math.isfinite(v) for v in work.values()):
        raise InputError("diagnostics", "(NaN energy_* series)", "a run that recorded the energy budget over "
                         "the whole window (a run without it, or continued from a checkpoint without it)")
    change = float(energy[i1] - energy[i0])
    return TermBudget(t0=float(t[i0]), t1=float(t[i1]), work=work, energy_change=change,
                      remainder=change - sum(work.values()))
