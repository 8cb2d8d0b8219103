"""Cost of reducing a campaign of run files into a WEFD table: dask (2 workers) against a loop.

Generates ``--files`` synthetic run files (``--duration`` s at ``--rate`` samples per second,
``--probes`` probes; a steady response with per-period crest jitter) into a temporary folder, then
reduces them in fresh child processes, one per method, and prints the wall time and the peak
resident memory (``ru_maxrss`` of the child) of each:

* ``dask``: ``campaign.analysis.reduction.reduce_campaign`` with the threads scheduler and
  ``--workers`` workers (streams: ``BATCH_FILES`` files opened and computed at a time, each file's
  series read inside its own task);
* ``loop``: ``reduce_campaign_loop``, one file after the other in one process, no dask.

The issue's case is the default (500 files of 300 s at 100 samples/s, 5 probes); ``--files``,
``--duration`` and ``--rate`` scale it down. ``--scaling`` also reduces a fifth of the files with
dask, to show that its peak memory does not grow with the number of files.

    python benchmarks/reduce_cost.py [--files 500] [--duration 300] [--rate 100] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from campaign.io import build_run_dataset, write_netcdf
from campaign.scene import DEFAULT_PROBE_POSITIONS, Probe, Scene, probe_name


def generate(folder: Path, files: int, duration: float, rate: float, probes: int) -> None:
    """``files`` run files on a near-square (amplitude x period_ratio) grid, one per point."""
    n_amp = max(1, int(math.sqrt(files / 5)))
    while files % n_amp:
        n_amp -= 1
    n_ratio = files // n_amp
    amplitudes = np.round(np.linspace(0.005, 0.05, n_amp), 6)
    ratios = np.round(np.linspace(0.5, 1.6, n_ratio), 6)
    positions = (DEFAULT_PROBE_POSITIONS + tuple(np.linspace(0.1, 0.9, max(0, probes - 5))))[:probes]
    probe_set = tuple(Probe(probe_name(x), x) for x in positions)
    t = np.arange(int(round(duration * rate))) / rate
    rng = np.random.default_rng(0)
    for i, a in enumerate(amplitudes):
        for j, r in enumerate(ratios):
            scene = Scene.from_ratios(float(a), float(r), probes=probe_set)
            w = 2 * np.pi / scene.sway.period
            jitter = 1 + 0.02 * rng.standard_normal((probes, 1))
            eta = a * jitter * (np.sin(w * t) + 0.2 * np.sin(2 * w * t + 0.4))[None, :]
            eta = eta + 0.001 * a * rng.standard_normal(eta.shape)
            write_netcdf(build_run_dataset(scene, "modal", t, eta), folder / f"run_{i:03d}_{j:03d}.nc")


def child(method: str, files: list[str], workers: int, transient: float) -> None:
    """Reduce in this process and print one JSON line: wall time, peak RSS, table size."""
    from campaign.analysis.reduction import reduce_campaign, reduce_campaign_loop

    start = time.perf_counter()
    if method == "dask":
        table = reduce_campaign(files, transient_periods=transient, workers=workers, scheduler="threads")
    else:
        table = reduce_campaign_loop(files, transient_periods=transient)
    wall = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux reports KiB
    print(json.dumps({"method": method, "files": len(files), "wall_s": wall, "peak_bytes": peak,
                      "points": int(table["n_maxima"].size)}))


def measure(method: str, files: list[Path], workers: int, transient: float) -> dict:
    cmd = [sys.executable, __file__, "--child", method, "--workers", str(workers),
           "--transient-periods", str(transient), *map(str, files)]
    done = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--files", type=int, default=500)
    p.add_argument("--duration", type=float, default=300.0, help="s per run")
    p.add_argument("--rate", type=float, default=100.0, help="samples per second")
    p.add_argument("--probes", type=int, default=5)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--transient-periods", type=float, default=80.0)
    p.add_argument("--scaling", action="store_true", help="also reduce a fifth of the files with dask")
    p.add_argument("--child", choices=("dask", "loop"), help=argparse.SUPPRESS)
    p.add_argument("paths", nargs="*", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        child(args.child, args.paths, args.workers, args.transient_periods)
        return 0
    folder = Path(tempfile.mkdtemp(prefix="reduce_cost_"))
    try:
        start = time.perf_counter()
        generate(folder, args.files, args.duration, args.rate, args.probes)
        files = sorted(folder.glob("*.nc"))
        size = sum(f.stat().st_size for f in files)
        print(f"generated {len(files)} run files ({args.duration:g} s at {args.rate:g} /s, {args.probes} probes; "
              f"{size / 2**20:.0f} MiB on disk) in {time.perf_counter() - start:.1f} s; {os.cpu_count()} CPUs")
        runs = [("dask", files), ("loop", files)]
        if args.scaling:
            runs.insert(1, ("dask", files[: max(1, len(files) // 5)]))
        print(f"{'method':<28}{'files':>7}{'wall s':>9}{'ms/file':>9}{'peak MiB':>10}")
        for method, subset in runs:
            r = measure(method, subset, args.workers, args.transient_periods)
            label = f"dask threads x {args.workers}" if method == "dask" else "loop (1 process, no dask)"
            print(f"{label:<28}{r['files']:>7}{r['wall_s']:>9.1f}{1000 * r['wall_s'] / r['files']:>9.1f}"
                  f"{r['peak_bytes'] / 2**20:>10.0f}")
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
