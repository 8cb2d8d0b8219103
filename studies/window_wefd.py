"""WEFD points of several run files over one common window of forcing periods (issue 7).

For each run file (finished or stopped: a run that failed keeps its series up to the failure)
prints eta_max_mean and eta_max_std of the per-period maxima at ``--probe`` over periods
[--from-period, --to-period) (default end: the most whole periods every file holds), so that a
resolution series can be compared where its finest run stopped early. When three or more files
form a resolution series (SPH, one scene, distinct N), also prints the observed order and the
Richardson extrapolation of the three finest (campaign.fidelity.convergence.richardson) and each
file's error against it and against the finest.

    python studies/window_wefd.py RUN.nc [RUN.nc ...] [--from-period 8] [--to-period 14] [--probe eta5]

Measured (2026-12-15): the study's T/T1 = 0.55 series, N = 80 stopped at period 14.26,
docs/accuracy.md.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from campaign.analysis.wefd import maxima_statistics
from campaign.cli.options import nonnegative_float, positive_int
from campaign.errors import InputError, RunFileError
from campaign.fidelity.convergence import richardson
from campaign.io.runfile import read_run


def _whole_periods(ds) -> int:
    """Whole forcing periods the file's series holds from t = 0."""
    t = ds["time"].values
    dt = float(np.median(np.diff(t)))
    return int(math.floor((t[-1] + dt) / float(ds.attrs["period"]) + 1e-6))


def _window(ds, probe: str, first: float, last: int) -> tuple[float, float, int]:
    """(mean, std, count) of the per-period maxima of ``probe`` over periods [first, last)."""
    names = list(ds["probe"].values)
    if probe not in names:
        raise SystemExit(f"--probe {probe!r}: not a probe of this file (probes: {', '.join(names)})")
    t = ds["time"].values
    dt = float(np.median(np.diff(t)))
    keep = t < last * float(ds.attrs["period"]) - 0.5 * dt
    eta = ds["eta"].values[names.index(probe)][keep]
    stats = maxima_statistics(t[keep], eta, float(ds.attrs["period"]), first)
    return float(stats.eta_max_mean[0]), float(stats.eta_max_std[0]), int(stats.n_maxima[0])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", metavar="RUN.nc")
    p.add_argument("--from-period", type=nonnegative_float, default=8.0,
                   help="first period of the window (default 8)")
    p.add_argument("--to-period", type=positive_int, default=None, help="end of the window, in whole periods")
    p.add_argument("--probe", default="eta5", help="probe (default eta5)")
    args = p.parse_args()
    try:
        files = [(path, read_run(path)) for path in args.runs]
    except RunFileError as exc:
        p.error(str(exc))
    held = {path: _whole_periods(ds) for path, ds in files}
    last = args.to_period if args.to_period is not None else min(held.values())
    if not last > args.from_period:
        p.error(f"--to-period {last}: must be after --from-period {args.from_period:g}")
    short = [path for path in held if held[path] < last]
    if short:
        p.error(f"--to-period {last}: these files hold fewer whole periods: {', '.join(short)}")
    print(f"window: periods {args.from_period:g} to {last}, probe {args.probe}")
    rows = []
    for path, ds in files:
        n = int(ds.attrs.get("setting_resolution", -1)) if ds.attrs["model"] == "sph" else -1
        mean, std, count = _window(ds, args.probe, args.from_period, last)
        rows.append((n, mean))
        print(f"{path}: {ds.attrs['model']} N = {n if n > 0 else '-'}, status {ds.attrs['status'][:40]!r}, "
              f"{held[path]} periods held: mean {mean:.5g}, std {std:.3g} ({count} maxima)")
    series = sorted({n: v for n, v in rows if n > 0}.items())
    if len(series) >= 3:
        try:
            rich = richardson([n for n, _ in series], [v for _, v in series])
        except InputError as exc:
            print(f"no Richardson extrapolation: {exc}")
            return
        finest = series[-1][1]
        print(f"observed order {rich.order:.3g}, Richardson value {rich.extrapolated:.5g} (ratio {rich.ratio:g})")
        for n, v in series:
            ext = f"{v / rich.extrapolated - 1:+.2%}" if math.isfinite(rich.extrapolated) else "n/a"
            print(f"  N = {n}: against the finest {v / finest - 1:+.2%}, against Richardson {ext}")


if __name__ == "__main__":
    main()
