"""Stated stability bounds of an SPH run, judged from its diagnostics (issue 7).

One rule for every SPH run: the stability matrix (campaign.fidelity.stability) applies it to its
cases, ``campaign run`` to every campaign run (run-file attributes, carried into the WEFD table
as ``bounds_broken``), and studies/run_file_bounds.py to a finished run file. A run that
breaks a bound still gives its numbers, but never silently: the broken bounds are named.

The measures (``run_bounds``): the particle count, particles outside the tank, the drift of the
fluid volume sum(m / rho), the largest density deviation, the energy budget's gain
(``energy_budget_fraction``), the largest change of a particle's mass (``mass_deviation``: only
the mass flux changes masses) and, in still water, the drift of the still-water level.
Diagnostics are the solver's: ``kinetic_energy``, ``potential_energy``, ``compressible_energy``,
``frame_work`` (J per metre of breadth), ``volume`` (m^2), ``max_density_deviation``,
``mass_ratio_min`` and ``mass_ratio_max`` (a run file written before the solver sampled these two
has no mass measure: NaN, which breaks nothing).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

__all__ = [
    "VOLUME_DRIFT_BOUND",
    "DENSITY_DEVIATION_BOUND",
    "ENERGY_GAIN_BOUND",
    "STILL_LEVEL_BOUND",
    "MASS_DEVIATION_BOUND",
    "BOUNDS",
    "NONE_BROKEN",
    "NOT_CHECKED",
    "broke_a_bound",
    "energy_budget",
    "energy_budget_fraction",
    "still_level_drift",
    "mass_deviation",
    "bound_violations",
    "run_bounds",
]

VOLUME_DRIFT_BOUND = 0.01
"""Largest |V_end / V_0 - 1| of the fluid volume V = sum m / rho. The mass is fixed, so this is the
drift of the mean density: the weakly compressible rule c0 >= 10 U_max keeps density fluctuations
near Ma^2 = 1 %; a mean drift of that size is a systematic loss or gain (density diffusion pulling
the hydrostatic profile, leaking wall pressure), not a wave."""

DENSITY_DEVIATION_BOUND = 0.03
"""Largest |rho / rho0 - 1| of any particle at any sample. At c0 = 10 max(U, sqrt(g h)) the
hydrostatic part g h / c0^2 and the dynamic part U^2 / c0^2 are each at most 1 %; 3 % leaves a
factor 3 for impacts and is ten times below the solver's own stop at 30 % (sph.checks). A
compression is stopped earlier by the solver's compressibility guard, F sqrt(p / rho0) >
``compressibility_margin`` c0 (F = ``sound_speed_factor``), i.e. at (margin / F)^2 = 2.25 % with
the preset's 1.5 and 10: in a run that goes on, this bound can only be broken by a tension
(rho < rho0) or with a larger margin."""

ENERGY_GAIN_BOUND = 0.05
"""Largest gain of the energy budget B = E_k + E_p + E_c - W_frame over the run, as a fraction of
the run's energy scale (``energy_budget_fraction``). Viscosity, LES and density diffusion only
dissipate, so B may fall (that is the damping of the model); a rise means the numerics created
energy. The terms are sampled exactly and W_frame is integrated per step (midpoint rule), so with
dissipative terms alone the gain is the time-integration error, far below 5 %: 5 % separates
"closed" from an energy source with room for that error."""

STILL_LEVEL_BOUND = 0.1
"""Largest drift of the still-water level (mean of the probes) from its t = 0 value, in particle
spacings dr (issue 7: "no drift of the still-water level beyond 0.1 dr")."""

MASS_DEVIATION_BOUND = 0.5
"""Largest |m_i(t) / m_i(0) - 1| of any particle at any sample. Fixed masses keep 0; with the mass
flux (sph.settings ``mass_flux``) a particle's volume m / rho follows the fluid it carries while the
shifting keeps the particles about dr apart, so the masses drift apart. Beyond the bound a
particle's volume differs from the dr^2 cell the shifting keeps it in by more than half, and the
kernel sums (sum_j V_j W_ij = 1) rest on neighbours' volumes that differ by that much. A
tolerance, not a derived limit, set before the measurements: 300 s
of the linear forced scene at N = 10 reach 0.27 with the flow-scaled shifting law and 0.70 with
the reference law, 8 periods of A/L = 0.05 at T/T1 = 0.5 reach 0.71 with the flow law and keep
growing (docs/stability.md)."""

BOUNDS = {
    "volume_drift": VOLUME_DRIFT_BOUND,
    "max_density_deviation": DENSITY_DEVIATION_BOUND,
    "energy_budget_fraction": ENERGY_GAIN_BOUND,
    "still_level_drift": STILL_LEVEL_BOUND,
    "mass_deviation": MASS_DEVIATION_BOUND,
}
"""Measure -> its stated bound (``bound_violations``); the energy bound is one-sided (a gain)."""

NONE_BROKEN = "none"
"""``bounds_broken`` of a run that kept every bound (netCDF attributes cannot be empty strings)."""

NOT_CHECKED = "not checked"
"""``bounds_broken`` of an SPH run file written before runs recorded their bounds."""


def broke_a_bound(flag: str) -> bool:
    """Whether a ``bounds_broken`` value names broken bounds: not ``NONE_BROKEN``, not
    ``NOT_CHECKED`` and not empty (a theory run, which has no bounds to keep)."""
    return flag not in ("", NONE_BROKEN, NOT_CHECKED)


def energy_budget(diagnostics: Mapping[str, np.ndarray]) -> np.ndarray:
    """B = E_k + E_p + E_c - W_frame at each diagnostics sample (J per metre of breadth): constant
    for an exact, non-dissipative model; the dissipative terms make it fall."""
    ek, ep, ec, work = (np.asarray(diagnostics[k], dtype=float)
                        for k in ("kinetic_energy", "potential_energy", "compressible_energy", "frame_work"))
    return ek + ep + ec - work


def energy_budget_fraction(diagnostics: Mapping[str, np.ndarray], fluid_mass: float, gravity: float,
                           dr: float) -> float:
    """Change of B = E_k + E_p + E_c - W_frame from the first to the last sample over the energy scale.

    Scale: the largest of max_t (E_k + E_p - E_p(0) + E_c - E_c(0)) (the energy of the motion),
    max_t |W_frame| (the work fed in) and M g STILL_LEVEL_BOUND dr (raising the fluid mass M by the
    still-level bound: the floor that still water is measured against). Negative: dissipated;
    positive: gained. J per metre of breadth in, dimensionless out; NaN with fewer than 2 samples.
    """
    ek = np.asarray(diagnostics["kinetic_energy"], dtype=float)
    if ek.size < 2:
        return math.nan
    ep = np.asarray(diagnostics["potential_energy"], dtype=float)
    ec = np.asarray(diagnostics["compressible_energy"], dtype=float)
    work = np.asarray(diagnostics["frame_work"], dtype=float)
    budget = energy_budget(diagnostics)
    motion = ek + (ep - ep[0]) + (ec - ec[0])
    scale = max(float(np.max(motion)), float(np.max(np.abs(work))), fluid_mass * gravity * STILL_LEVEL_BOUND * dr)
    return float((budget[-1] - budget[0]) / scale)


def still_level_drift(eta: np.ndarray, tank_length: float, dr: float) -> float:
    """Largest |level(t) - level(0)| / dr, level the mean over the probes of eta L (m); eta (probes, time)."""
    eta = np.asarray(eta, dtype=float)
    if eta.ndim != 2 or eta.shape[1] < 1:
        return math.nan
    level = eta.mean(axis=0) * tank_length
    return float(np.max(np.abs(level - level[0])) / dr)


def mass_deviation(diagnostics: Mapping[str, np.ndarray]) -> float:
    """Largest |m_i / m_i(0) - 1| over the samples, from the sampled ``mass_ratio_min`` and
    ``mass_ratio_max`` (dimensionless); NaN when the diagnostics have no mass ratios (an older run
    file) or only NaN samples (a run resumed from an older checkpoint measures its later samples)."""
    if "mass_ratio_min" not in diagnostics or "mass_ratio_max" not in diagnostics:
        return math.nan
    low = np.asarray(diagnostics["mass_ratio_min"], dtype=float)
    high = np.asarray(diagnostics["mass_ratio_max"], dtype=float)
    excess = np.concatenate((1.0 - low, high - 1.0))
    excess = excess[np.isfinite(excess)]
    return float(np.max(excess)) if excess.size else math.nan


def bound_violations(row: Mapping[str, Any]) -> list[str]:
    """Names of the stated bounds (``BOUNDS``) that ``row`` breaks, plus particle count and position.

    ``row`` holds ``particles_start``, ``particles_end``, ``particles_outside`` and each measure of
    ``BOUNDS``. NaN values break nothing (not measured); the energy bound is a gain bound (one-sided).
    """
    broken = []
    if row["particles_end"] != row["particles_start"]:
        broken.append("particle_count")
    if row["particles_outside"] > 0:
        broken.append("particles_outside")
    for name, limit in BOUNDS.items():
        value = row[name]
        if value is None or not math.isfinite(value):
            continue
        excess = value if name == "energy_budget_fraction" else abs(value)
        if excess > limit:
            broken.append(name)
    return broken


def run_bounds(diagnostics: Mapping[str, np.ndarray], eta: np.ndarray, *, fluid_mass: float, gravity: float,
               dr: float, tank_length: float, still: bool, particles_start: int, particles_end: int,
               particles_outside: int) -> dict[str, Any]:
    """The measures of ``BOUNDS`` for one run and ``bounds_broken``: ";"-joined broken bounds, or
    ``NONE_BROKEN``.

    ``diagnostics`` as the solver samples them (module docstring), ``eta`` (probes, time) the probe
    series (dimensionless), ``fluid_mass`` (kg per metre of breadth), ``gravity`` (m/s^2), ``dr``
    and ``tank_length`` (m), ``still``: the tank does not move (the still-level bound applies;
    NaN otherwise). NaN measures without samples.
    """
    volume = np.asarray(diagnostics["volume"], dtype=float)
    deviation = np.asarray(diagnostics["max_density_deviation"], dtype=float)
    row: dict[str, Any] = {
        "particles_start": int(particles_start),
        "particles_end": int(particles_end),
        "particles_outside": int(particles_outside),
        "max_density_deviation": float(np.max(deviation)) if deviation.size else math.nan,
        "volume_drift": float(volume[-1] / volume[0] - 1.0) if volume.size else math.nan,
        "energy_budget_fraction": energy_budget_fraction(diagnostics, fluid_mass, gravity, dr),
        "still_level_drift": still_level_drift(eta, tank_length, dr) if still else math.nan,
        "mass_deviation": mass_deviation(diagnostics),
    }
    row["bounds_broken"] = ";".join(bound_violations(row)) or NONE_BROKEN
    return row
