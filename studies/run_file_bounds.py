"""A finished SPH run file against the stability matrix's stated bounds (issues 3 and 7).

The matrix (campaign.fidelity.stability) checks its cases while they run; a long campaign run
(for example 300 s at N = 40, far beyond the matrix's budget) can be checked afterwards from its
diagnostics: largest density deviation, volume drift, energy budget fraction (the matrix's
definition: gain of E_k + E_p + E_c - W_frame over the run's energy scale), wall reflections,
and, per stretch of ``--stretch`` seconds, the energy budget change (J/m) and the mean of the
kinetic energy, so a slow drift shows against the run's own level. Prints; asserts nothing.

    python studies/run_file_bounds.py RUN.nc [RUN.nc ...] [--stretch 50]

Measured on the speed-accuracy study's reference runs (solver of c392607, 16 periods): density
deviation 0.009-0.011 and volume drift below 5e-4 everywhere; energy budget -0.83 / -0.79 / -0.73
at T/T1 = 1.044 (N = 10 / 20 / 40), -0.80 / -0.61 at 0.55 (N = 10 / 40), -0.87 / -0.82 at A/L = 0.03,
T/T1 = 0.867 (N = 10 / 20): dissipated; but +0.18 / +0.052 at T/T1 = 1.5 (N = 10 / 40), where the
motion is small and the shifting's still-water lift (studies/still_water_lift.py) shows.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from campaign.analysis.bounds import BOUNDS, bound_violations, energy_budget, run_bounds
from campaign.io.runfile import read_diagnostics, read_run, scene_from_attrs, settings_from_attrs
from campaign.sph import Simulation, SPHSettings


def report(path: str, stretch: float) -> None:
    """Print the bounds of the SPH run file at ``path`` and its budget per ``stretch`` seconds."""
    ds = read_run(path)
    if ds.attrs["model"] != "sph":
        raise SystemExit(f"{path}: model {ds.attrs['model']!r}, not an SPH run")
    scene = scene_from_attrs(ds.attrs, ds["probe"].values, ds["probe_x"].values)
    settings = SPHSettings.from_dict(settings_from_attrs(ds.attrs))
    start = Simulation(scene, settings, float(ds.attrs["output_interval"]))  # the lattice: masses, dr
    d = read_diagnostics(ds)
    t = d["time"]
    n = int(ds.attrs["particle_count"])
    # a finished run (status ok) kept its particles inside: the solver stops on any outside
    row = run_bounds(d, ds["eta"].values, fluid_mass=float(np.sum(start.mass)), gravity=scene.gravity,
                     dr=start.model.dr, tank_length=scene.tank.length, still=scene.sway.amplitude_ratio == 0.0,
                     particles_start=n, particles_end=n, particles_outside=0)
    broken = bound_violations(row)
    print(f"{path}: status {ds.attrs['status']}, {t[-1]:.1f} s simulated, N = {settings.resolution}, "
          f"{start.n_fluid} fluid particles, {int(ds.attrs['steps'])} steps, "
          f"{float(ds.attrs['wall_time']) / 3600:.2f} h wall")
    for name, bound in BOUNDS.items():
        if math.isfinite(row[name]):
            print(f"  {name}: {row[name]:+.4g} (bound {bound:g}: {'BROKEN' if name in broken else 'within'})")
    if "wall_reflections" in d:
        print(f"  wall reflections: {int(d['wall_reflections'][-1])}")
    budget = energy_budget(d)
    edges = np.arange(0.0, t[-1] + stretch, stretch)
    for lo, hi in zip(edges[:-1], edges[1:]):
        keep = (t >= lo) & (t <= hi)
        if np.count_nonzero(keep) < 2:
            continue
        b = budget[keep]
        print(f"  {lo:5.0f}-{min(hi, t[-1]):5.0f} s: budget change {b[-1] - b[0]:+8.3f} J/m, "
              f"mean kinetic energy {np.mean(d['kinetic_energy'][keep]):.3f} J/m, "
              f"max |rho/rho0 - 1| {np.max(d['max_density_deviation'][keep]):.4f}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", metavar="RUN.nc")
    p.add_argument("--stretch", type=float, default=50.0, help="seconds per line of the budget table (default 50)")
    args = p.parse_args()
    if not (math.isfinite(args.stretch) and args.stretch > 0):
        p.error(f"--stretch {args.stretch}: must be a positive number of seconds")
    for path in args.runs:
        report(path, args.stretch)


if __name__ == "__main__":
    main()
