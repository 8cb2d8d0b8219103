"""Stability at the extremes (issue 7): run the matrix of campaign.fidelity.stability, print its table.

One line per case (nothing is asserted): outcome (stable / stopped / violated / not finished),
the reason with time, step and particle, wall time, particle counts, the largest density
deviation, volume drift, energy budget fraction, still-level drift (dr), the highest particle
over the tank height and the share of samples at which each time-step bound was active.
``--json FILE`` also writes the rows. The bounds and the cases are documented in
``campaign.fidelity.stability``; the workflow target ``stability_table``
(workflow/rules/stability.smk) runs the same cases as Snakemake jobs.

    NUMBA_NUM_THREADS=1 python benchmarks/stability_matrix.py [--resolution 10] [--periods 8] [--only NAME] \
        [--max-wall 1800] [--json rows.json]

Measured (N = 10, 8 periods, one thread, solver of c90c0c1; the 17 cases took 10.6 minutes as
Snakemake jobs on a shared 2-core box, still-300s 229 s of it): stable: resonant, A0.05-T1,
coarsest-N10, still-noshift (300 s: level 0.025 dr, energy -0.005), c0-limit, fill-0.1, fill-0.6;
stopped: A0.05-T0.5 and roof (particle outside the tank at t = 0.31 s and 0.95 s), c0-below and
c0-far-below (weakly compressible rule, t = 2.3 s and 0), cfl-acoustic-1.5 and cfl-diffusion-0.2
(weakly compressible rule at t = 1.76 s and 0.49 s: the instability beyond the limit),
cfl-diffusion-0.1 (time-step floor, diffusion bound, t = 5.4 s); violated: still-300s (level
0.148 dr, energy gain 0.89), cfl-acoustic-0.6 (0.178 dr, 0.68) and A0.05-T1.6 (energy gain 0.49),
all with particle shifting on.
"""

from __future__ import annotations

import argparse
import json
import math

from campaign.fidelity.stability import CASES, run_case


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
            f"max y/H {num('max_height_ratio', '.2f')}; dt by {row['dt_limited_by']}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, default=10)
    p.add_argument("--periods", type=float, default=8.0)
    p.add_argument("--only", action="append", choices=list(CASES), help="run only these cases")
    p.add_argument("--max-wall", type=float, default=1800.0, help="wall seconds allowed per case (default 1800)")
    p.add_argument("--json", help="also write the rows to this JSON file")
    args = p.parse_args()
    rows = []
    for name in args.only or CASES:
        rows.append(run_case(name, resolution=args.resolution, periods=args.periods, max_wall=args.max_wall))
        print(_line(rows[-1]), flush=True)
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
