"""Numerical damping of the first sloshing mode in SPH: free decay, per resolution and per set of terms.

A free first-mode standing wave eta = a cos(pi x / L) (a = ``--amplitude`` m, still tank, no sway)
runs ``--periods`` natural periods; the antisymmetric wall signal s = (eta1 - eta99) / 2 has one
crest per period, and a least-squares line through log(crest) against the crest's time gives the
decay rate, so the damping ratio is xi = -slope / sigma1 (sigma1 = 2 pi / T1). It is printed
against the laminar boundary-layer value of the same tank (campaign.theory.damping, 2D: bottom
and end walls, water nu = 1e-6 m^2/s), the modal runs' default xi = 0.01, and with the CPU seconds
per simulated second. Why: a forced run's maxima near resonance, and its transient's decay in a
finite window, are set by this damping (README, "Model only what a scene requires"), so it is the
error the terms and the resolution trade against cost.

    NUMBA_NUM_THREADS=1 python benchmarks/mode_damping.py [--resolution 10 --resolution 20] \
        [--terms reference --terms quiet] [--periods 8] [--amplitude 0.005]

Terms: ``reference`` (every term on), ``les-off``, ``shifting-off``, ``quiet`` (both off: what
campaign.fidelity.physics advises below the wave slope 0.1).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from campaign.scene import Probe, Scene, Sway, Tank
from campaign.sph import Simulation, SPHSettings
from campaign.theory.coefficients import natural_frequencies
from campaign.theory.damping import laminar_damping

TERMS = {
    "reference": {},
    "les-off": {"les": False, "van_driest": False},
    "shifting-off": {"shifting": "none"},
    "quiet": {"les": False, "van_driest": False, "shifting": "none"},
}
"""SPHSettings fields over the reference preset for each set of terms."""


def decay(t: np.ndarray, s: np.ndarray, floor: float) -> tuple[float, int]:
    """The decay rate (1/s) of the crests of ``s`` above ``floor`` (least squares on their log) and
    how many crests it used."""
    k = np.arange(1, len(s) - 1)
    crest = k[(s[k] > s[k - 1]) & (s[k] >= s[k + 1]) & (s[k] > floor)]
    if crest.size < 3:
        return math.nan, int(crest.size)
    slope = np.polyfit(t[crest], np.log(s[crest]), 1)[0]
    return float(-slope), int(crest.size)


def run(resolution: int, terms: str, periods: float, amplitude: float) -> dict:
    tank = Tank()
    sigma1 = float(natural_frequencies(1, tank.length, tank.fill_depth, 9.81)[0])
    t1 = 2 * math.pi / sigma1
    scene = Scene(tank=tank, sway=Sway(amplitude_ratio=0.0, period=t1),
                  probes=(Probe("eta1", 0.01), Probe("eta99", 0.99)))
    settings = SPHSettings.preset("reference", resolution=resolution, **TERMS[terms])
    sim = Simulation(scene, settings, t1 / 50, initial_elevation=lambda x: amplitude * np.cos(math.pi * x / tank.length))
    cpu = time.process_time()
    sim.advance(periods * t1)
    cpu = time.process_time() - cpu
    t, eta = sim.series()
    s = 0.5 * (eta[0] - eta[1]) * tank.length  # m
    rate, crests = decay(t, s, 0.1 * amplitude)
    return {"resolution": resolution, "terms": terms, "xi": rate / sigma1, "crests": crests,
            "cpu_per_s": cpu / (periods * t1)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, action="append", help="N = h/dr (repeatable; default 10 and 20)")
    p.add_argument("--terms", action="append", choices=list(TERMS), help="sets of terms (repeatable; default all)")
    p.add_argument("--periods", type=float, default=8.0, help="natural periods of free decay (default 8)")
    p.add_argument("--amplitude", type=float, default=0.005, help="initial mode-1 amplitude a (m; default 0.005)")
    args = p.parse_args()
    if not (args.amplitude > 0 and args.periods >= 3):
        p.error(f"--amplitude {args.amplitude} must be > 0 m and --periods {args.periods} at least 3 (three crests)")
    laminar = float(laminar_damping(1)[0])
    print(f"free decay of mode 1, a = {args.amplitude} m, {args.periods:g} periods; laminar xi1 = {laminar:.5f}, "
          f"modal default 0.01")
    for resolution in args.resolution or [10, 20]:
        for terms in args.terms or list(TERMS):
            r = run(resolution, terms, args.periods, args.amplitude)
            print(f"N = {resolution:3d} {terms:>12}: xi = {r['xi']:.5f} ({r['xi'] / laminar:.1f} x laminar, "
                  f"{r['crests']} crests), {r['cpu_per_s']:.2f} CPU s per simulated s", flush=True)


if __name__ == "__main__":
    main()
