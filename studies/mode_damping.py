"""Numerical damping of the first sloshing mode in SPH: free decay, per resolution and per set of terms.

A free first-mode standing wave eta = a cos(pi x / L) (a = ``--amplitude`` m, still tank, no sway)
runs ``--periods`` natural periods; the antisymmetric wall signal s = (eta1 - eta99) / 2 has one
crest per period, and a least-squares line through log(crest) against the crest's time gives the
decay rate, so the damping ratio is xi = -slope / sigma1 (sigma1 = 2 pi / T1), and a line through
the zero crossings' times against their index gives the mode's period in SPH. Near resonance the forced
response hangs on that period: undamped and linear, eta ~ 1 / (sigma1^2 - sigma^2), so at
T/T1 = 1.044 d ln(eta) / d ln(sigma1) = -2 / (1 - (T1/T)^2) = -24, and a period 0.5 % off moves
the resonant scene's maxima by about 12 %. The period is printed against the incompressible T1
and against the weakly compressible tank's own, T1 (1 + c0 correction) (campaign.theory.linear.
compressible_period_ratio: +0.23 % at c0 = 20 m/s), which an exact solver at that c0 would show.
The damping ratio is printed
against the laminar boundary-layer value of the same tank (campaign.theory.damping, 2D: bottom
and end walls, water nu = 1e-6 m^2/s), the modal runs' default xi = 0.01, and with the CPU seconds
per simulated second. Why: a forced run's maxima near resonance, and its transient's decay in a
finite window, are set by this damping (docs/accuracy.md, "The free decay of mode 1"), so it is the
error the terms and the resolution trade against cost.

    NUMBA_NUM_THREADS=1 python studies/mode_damping.py [--resolution 10 --resolution 20] \
        [--terms reference --terms quiet] [--periods 8] [--amplitude 0.005] [--numerics '{"sound_speed": 40}']

Terms: ``reference`` (every term on), ``les-off``, ``shifting-off``, ``quiet`` (both off: what
campaign.fidelity.physics advises below the wave slope 0.1).

Next to the crest decay, each case prints the energy damping ratio and where the energy went, from
the solver's term-resolved budget (docs/solver.md 14): the wave's energy E_w(t) = E(t) - E_still
(E_still: the same lattice without the initial elevation) falls as exp(-2 xi_E sigma1 t) when
only dissipation takes it, so xi_E = ln(E_w(0) / E_w(t_end)) / (2 sigma1 t_end), and each term's
share of the energy lost. At a large amplitude the crest decay of mode 1 also counts the energy
mode 1 hands to the other modes (nonlinear exchange, not dissipation): xi from the crests then
exceeds xi_E.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import math
import sys
import time
from pathlib import Path

import numpy as np

from campaign.analysis.energy import window_budget
from campaign.analysis.maxima import peak_offsets, refine_peaks
from campaign.cli.options import json_object
from campaign.errors import InputError, SolverDivergence
from campaign.scene import Probe, Scene, Sway, Tank
from campaign.sph import Simulation, SPHSettings
from campaign.sph.model import sound_speed
from campaign.theory.linear import compressible_period_ratio, natural_period
from campaign.theory.damping import laminar_damping
from provenance import git_commit

TERMS = {
    "reference": {},
    "les-off": {"les": False, "van_driest": False},
    "shifting-off": {"shifting": "none"},
    "quiet": {"les": False, "van_driest": False, "shifting": "none"},
}
"""SPHSettings fields over the reference preset for each set of terms."""


def crests(t: np.ndarray, s: np.ndarray, floor: float) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and heights of the crests of ``s`` above ``floor``, each refined by the parabola
    through its sample and the two beside it (the samples are T1/50 apart: unrefined, a crest's time
    is known to 2 % of a period)."""
    k = np.arange(1, len(s) - 1)
    k = k[(s[k] > s[k - 1]) & (s[k] >= s[k + 1]) & (s[k] > floor)]
    return t[k] + peak_offsets(s, k) * (t[1] - t[0]), refine_peaks(s, k)


def zero_crossings(t: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Times (s) where ``s`` changes sign, each by linear interpolation between its two samples."""
    k = np.flatnonzero(np.signbit(s[:-1]) != np.signbit(s[1:]))
    return t[k] - s[k] * (t[k + 1] - t[k]) / (s[k + 1] - s[k])


def decay(t: np.ndarray, s: np.ndarray, floor: float) -> tuple[float, float, int]:
    """The decay rate (1/s, least squares on the crests' log against their times), the period (s,
    twice the slope of a least-squares line through the zero crossings' times against their index,
    up to the last crest above ``floor``) and how many crests there were.

    The period comes from the crossings, not the crests: where the signal is steepest a probe's
    noise moves a crossing least (by noise / slope, against sqrt(noise / curvature) at a crest)."""
    times, heights = crests(t, s, floor)
    if times.size < 3:
        return math.nan, math.nan, int(times.size)
    slope = np.polyfit(times, np.log(heights), 1)[0]
    crossings = zero_crossings(t, s)
    crossings = crossings[crossings <= times[-1]]
    period = 2 * np.polyfit(np.arange(crossings.size), crossings, 1)[0]
    return float(-slope), float(period), int(times.size)


def run(settings: SPHSettings, periods: float, amplitude: float) -> dict:
    """Free decay of mode 1 from amplitude ``amplitude`` (m) over ``periods`` linear T1 with
    ``settings``: its damping ratio, crest count, period error against T1 and CPU s per simulated s."""
    tank = Tank()
    t1 = natural_period(1, tank.length, tank.fill_depth, 9.81)
    sigma1 = 2 * math.pi / t1
    scene = Scene(tank=tank, sway=Sway(amplitude_ratio=0.0, period=t1),
                  probes=(Probe("eta1", 0.01), Probe("eta99", 0.99)))
    sim = Simulation(scene, settings, t1 / 50, initial_elevation=lambda x: amplitude * np.cos(math.pi * x / tank.length))
    cpu = time.process_time()
    sim.advance(periods * t1)
    cpu = time.process_time() - cpu
    t, eta = sim.series()
    s = 0.5 * (eta[0] - eta[1]) * tank.length  # m
    rate, period, count = decay(t, s, 0.1 * amplitude)
    c0 = sound_speed(settings, scene.gravity, tank.fill_depth)
    d = sim.diagnostics()
    budget = window_budget(d, 0.0, float(d["time"][-1]))
    still = Simulation(scene, settings, t1 / 50).diagnostics()
    wave0 = sum(float(d[k][0] - still[k][0]) for k in ("kinetic_energy", "potential_energy", "compressible_energy"))
    wave1 = wave0 + budget.energy_change
    return {"xi": rate / sigma1, "crests": count, "sound_speed": c0,
            "xi_energy": math.log(wave0 / wave1) / (2 * sigma1 * (budget.t1 - budget.t0)) if wave1 > 0 else math.nan,
            "wave_energy": wave0, "shares": budget.shares(), "budget": budget,
            "period_error": period / t1 - 1,
            "compressible_period_error": period / (t1 * compressible_period_ratio(1, c0, tank.length, tank.fill_depth,
                                                                                  scene.gravity)) - 1,
            "cpu_per_s": cpu / (periods * t1)}


PROVENANCE = ("commit", "date", "machine", "command")


def append_budget_row(path: Path, head: dict, budget, machine: str) -> None:
    """Append one case's budget row (TermBudget.percent_row, benchmarks/energy_budget.py's columns)
    to ``path``, with the header when the file is new."""
    row = {**head, **budget.percent_row(), "commit": git_commit(), "date": datetime.date.today().isoformat(),
           "machine": machine, "command": "python studies/mode_damping.py " + " ".join(sys.argv[1:])}
    new = not path.exists()
    with path.open("a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(row))
        if new:
            writer.writeheader()
        writer.writerow(row)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, action="append", help="N = h/dr (repeatable; default 10 and 20)")
    p.add_argument("--terms", action="append", choices=list(TERMS), help="sets of terms (repeatable; default all)")
    p.add_argument("--periods", type=float, default=8.0, help="natural periods of free decay (default 8)")
    p.add_argument("--amplitude", type=float, default=0.005, help="initial mode-1 amplitude a (m; default 0.005)")
    p.add_argument("--numerics", type=json_object, default="{}",
                   help="JSON SPHSettings fields over every set of terms, e.g. '{\"sound_speed\": 40}'")
    p.add_argument("--budget-csv", type=Path, metavar="FILE",
                   help="append each case's energy budget to FILE in the columns of benchmarks/energy_budget.py "
                        "(docs/studies/energy_budget.csv), with --machine in its machine column")
    p.add_argument("--machine", default="", help="machine description for --budget-csv")
    args = p.parse_args()
    if not (args.amplitude > 0 and args.periods >= 3):
        p.error(f"--amplitude {args.amplitude} must be > 0 m and --periods {args.periods} at least 3 (three crests)")
    laminar = float(laminar_damping(1)[0])
    t1 = natural_period(1, Tank().length, Tank().fill_depth, 9.81)
    print(f"free decay of mode 1, a = {args.amplitude} m, {args.periods:g} periods; laminar xi1 = {laminar:.5f}, "
          f"modal default 0.01; linear T1 = {t1:.4f} s; numerics {args.numerics or 'of the terms'}")
    cases = [(resolution, terms) for resolution in args.resolution or [10, 20] for terms in args.terms or list(TERMS)]
    try:  # every case's settings first: a bad --numerics or --resolution stops before any run
        settings = [SPHSettings.preset("reference", resolution=n, **{**TERMS[terms], **args.numerics})
                    for n, terms in cases]
    except InputError as err:
        p.error(str(err))
    for (resolution, terms), case_settings in zip(cases, settings):
        try:
            r = run(case_settings, args.periods, args.amplitude)
        except SolverDivergence as err:  # a named stop is this case's outcome, the others still run
            print(f"N = {resolution:3d} {terms:>12}: stopped, {err}", flush=True)
            continue
        print(f"N = {resolution:3d} {terms:>12}: xi = {r['xi']:.5f} ({r['xi'] / laminar:.1f} x laminar, "
              f"{r['crests']} crests), period {100 * r['period_error']:+.2f} % from T1 "
              f"({100 * r['compressible_period_error']:+.2f} % from the c0 = {r['sound_speed']:.3g} m/s tank's), "
              f"{r['cpu_per_s']:.2f} CPU s per simulated s", flush=True)
        lost = ", ".join(f"{name} {-100 * share:.0f} %" for name, share in
                         sorted(r["shares"].items(), key=lambda kv: kv[1]) if abs(share) >= 0.005 and name != "frame")
        print(f"          energy: xi_E = {r['xi_energy']:.5f} (wave energy {r['wave_energy']:.3g} J/m at t = 0); "
              f"share of the loss: {lost}", flush=True)
        if args.budget_csv:
            numerics = ", ".join(f"{k}: {v}" for k, v in {**TERMS[terms], **args.numerics}.items()) or "reference preset"
            head = {"run": f"free decay, a = {args.amplitude:g} m", "resolution": resolution, "numerics": numerics,
                    "window_periods": f"0-{args.periods:g}"}
            append_budget_row(args.budget_csv, head, r["budget"], args.machine)


if __name__ == "__main__":
    main()
