"""Stability at the extremes (issue 7): run the matrix of campaign.fidelity.stability, print its table.

One line per case (nothing is asserted): outcome (stable / stopped / violated / not finished),
the reason with time, step and particle, wall time, particle counts, the largest density
deviation, volume drift, energy budget fraction, still-level drift (dr), the largest change of a
particle's mass (mass deviation: with the mass flux), the highest particle over the tank height
and the share of samples at which each time-step bound was active.
``--json FILE`` also writes the rows. The bounds and the cases are documented in
``campaign.fidelity.stability``; the workflow target ``stability_table``
(workflow/rules/stability.smk) runs the same cases as Snakemake jobs.

    NUMBA_NUM_THREADS=1 python studies/stability_matrix.py [--resolution 10] [--periods 8] [--only NAME] \
        [--max-wall 1800] [--json rows.json] [--numerics '{"shifting": "sun2019_balanced"}'] [--physics auto]

Measured (N = 10, 8 periods, one thread beside another run, 8.5 minutes, solver of 2ba41ee: vicinity
unshifted, wall crossings reflected): stable: resonant, A0.05-T1 (2 reflections), A0.05-T0.5
(21 reflections), A0.05-T1.6 (energy -0.08), coarsest-N10, c0-limit (1 reflection),
cfl-acoustic-0.6 (energy +0.003, level 0.003 dr) and 1.5, fill-0.1, fill-0.6, still-noshift
(300 s: level 0.003 dr, energy -0.005); stopped: roof (weakly compressible rule at t = 1.03 s),
c0-below and c0-far-below (the rule at t = 2.96 s and 0), cfl-diffusion-0.1 (time-step floor,
t = 3.49 s) and cfl-diffusion-0.2 (the rule at t = 0.73 s); violated: still-300s (energy gain
0.82, level 0.022 dr: particle shifting packs the surface band, studies/still_water_lift.py).
2026-12-16 (solver of 962f39d, one thread beside two others): ``--only still-300s --only forced-300s
--numerics '{"shifting": "sun2019_flow"}'``: still-300s stable (energy -0.015, level 0.0024 dr,
947 s wall), forced-300s violated (energy +0.41, 1117 s); ``--only forced-300s --numerics
'{"shifting": "none"}'``: stable (energy +0.011, 872 s).
2026-12-17 (solver of 7b56d3f, one thread beside one or two others): ``--only forced-300s --only
still-300s --numerics '{"mass_flux": true}'``: forced-300s violated (energy +0.134, 870 s; +0.145 with
sort_interval 49), still-300s stable (+0.011, level 0.0052 dr, 1123 s); the other fifteen cases with
it as with fixed masses; with ``'{"mass_flux": true, "shifting": "sun2019_flow"}'`` forced-300s
stable (+0.027, 762 s), still-300s stable (-0.011, level 0.0030 dr, 902 s), the other fifteen as
with fixed masses (ten stable, five stopped on the same named reasons).
2026-12-17 (solver of 80114f9, which samples the masses; the mass bound 0.5): the fifteen short cases
with ``'{"shifting": "sun2019_flow", "mass_flux": true}'`` (14 minutes): A0.05-T1, A0.05-T0.5 and
c0-limit violated on the mass bound (0.64, 0.71, 0.67), the rest as before; ``--only
still-300s-mass-flux``: stable (+0.011, mass deviation 0.36, 1251 s).
2026-12-17 (solver of bab46d7, one thread beside another run): ``--only forced-300s-mass-flux
--numerics '{"cfl_acoustic": 0.3}'``: violated (+0.137, mass deviation 0.557, 1612 s; +0.134 at the
default 0.6), so the reference law's remainder is not the time step's. ``--only forced-300s --only
still-300s --numerics '{"shifting": "sun2019_flow", "mass_flux": true}'`` with a throw-away
relaxation of the masses toward their start masses (tau = 3 s): forced-300s violated (+0.354, mass
deviation 0.007, 832 s), still-300s stable (-0.015, 878 s): bounding the masses gives the gain back.
With ``'{"shifting": "sun2019_flow", "mass_flux": true, "surface_shifting": "none"}'`` (solver of
70c9e1d): forced-300s stable (+0.022, mass deviation 0.27, 897 s), still-300s stable (-0.011, 0.021,
909 s), the fifteen short cases as with fixed masses (mass deviation at most 0.27, A0.05-T1),
violent-300s violated on the mass bound (0.612, energy -0.99, 353 reflections, 784 s); ``--only
violent-300s`` with the reference: stable (energy -0.99, density 0.0107, 14 reflections, 791 s).
2026-12-17 (solver of 45560fe, one thread beside two or three others): ``--numerics '{"shifting":
"none"}'`` on the fifteen short cases: ten stable, five stopped on the same reasons (cfl-diffusion-0.1
at 4.75 s instead of 3.49 s). ``--physics auto`` (the nine cases whose terms differ): still-300s
stable (-0.005, level 0.0032 dr, 724 s), forced-300s stable (+0.0275, 1045 s), A0.05-T1.6 stable
(+0.040), cfl-acoustic-0.6 and fill-0.1 stable, cfl-acoustic-1.5 stopped (weakly compressible rule at
4.59 s); the mass-flux twins and still-noshift are the same runs as still-300s and forced-300s.
``--physics auto --only A0.05-T1.6 --periods 150`` (303.6 s): stable (energy -0.617, 1109 s).
``--only A0.05-T0.5 --numerics '{"les": false, "van_driest": false}'``: stopped (weakly compressible
rule at 1.085 s, particle 29), so LES stays where mode 3's slope reaches 0.3 (fidelity.physics).
"""

from __future__ import annotations

import argparse
import json
import math

from campaign.cli.options import json_object
from campaign.fidelity.stability import CASES, PHYSICS_MODES, run_case


def _line(row: dict) -> str:
    def num(key, fmt):
        value = row[key]
        return "nan" if isinstance(value, float) and not math.isfinite(value) else format(value, fmt)

    where = f" at t = {row['time']:.4g} s, step {row['step']}, particle {row['particle']}" if row["reason"] else ""
    return (f"{row['case']:>18}: {row['outcome']}{': ' + row['reason'] if row['reason'] else ''}{where}; "
            f"{row['wall_time']:.0f} s wall for {row['time']:.4g} of {row['duration']:.4g} s; "
            f"particles {row['particles_start']} -> {row['particles_end']} ({row['particles_outside']} outside, "
            f"{row['wall_reflections']} reflected at a wall); "
            f"max |rho/rho0-1| {num('max_density_deviation', '.3g')}; volume drift {num('volume_drift', '.2e')}; "
            f"energy budget {num('energy_budget_fraction', '.3g')}; still level {num('still_level_drift', '.3g')} dr; "
            f"mass deviation {num('mass_deviation', '.3g')}; "
            f"max y/H {num('max_height_ratio', '.2f')}; dt by {row['dt_limited_by']}; {row['physics']}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, default=10)
    p.add_argument("--periods", type=float, default=8.0)
    p.add_argument("--only", action="append", choices=list(CASES), help="run only these cases")
    p.add_argument("--max-wall", type=float, default=1800.0, help="wall seconds allowed per case (default 1800)")
    p.add_argument("--json", help="also write the rows to this JSON file")
    p.add_argument("--numerics", type=json_object, default="{}", help="JSON object of SPH settings over the "
                   "reference preset for every case (a case's own settings win), e.g. "
                   "'{\"shifting\": \"sun2019_balanced\"}'")
    p.add_argument("--physics", choices=PHYSICS_MODES, default="reference", help="the terms every case runs with: "
                   "'reference' (every term on) or 'auto' (LES and shifting follow the scene, as fidelity: auto)")
    args = p.parse_args()
    rows = []
    for name in args.only or CASES:
        rows.append(run_case(name, resolution=args.resolution, periods=args.periods, max_wall=args.max_wall,
                             numerics=args.numerics, physics=args.physics))
        print(_line(rows[-1]), flush=True)
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
