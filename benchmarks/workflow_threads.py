"""Two one-thread `campaign run` jobs side by side against the same two jobs one after the other
with two threads each: which way should a campaign use 2 cores? Prints figures, asserts nothing.

    python benchmarks/workflow_threads.py                       # SPH, N = 20, 0.5 forcing periods
    python benchmarks/workflow_threads.py --resolution 40 --periods 0.3 --repeat 2

Each `campaign run` is a fresh process (start-up, numba cache load, run-file write included), as in
the workflow's `run` rule. Printed: wall seconds of both schedules and their ratio (> 1: the
one-thread jobs side by side finish sooner). On a shared machine the figures vary with its load:
the script prints the 1-minute load average before each schedule.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _command(out: Path, ratio: str, threads: int, args: argparse.Namespace) -> list[str]:
    return [sys.executable, "-m", "campaign", "run", "--model", "sph", "--amplitude", "0.03", "--period-ratio", ratio,
            "--resolution", str(args.resolution), "--periods", str(args.periods), "--threads", str(threads),
            "--quiet", "--restart", "--out", str(out)]


def _wall(commands: list[list[str]], parallel: bool) -> float:
    start = time.perf_counter()
    if parallel:
        procs = [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for c in commands]
        codes = [p.wait() for p in procs]
    else:
        codes = [subprocess.call(c, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for c in commands]
    if any(code not in (0, 3) for code in codes):
        raise SystemExit(f"campaign run failed with exit codes {codes}")
    return time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--resolution", type=int, default=20, help="SPH N = h/dr (default 20)")
    parser.add_argument("--periods", type=float, default=0.5, help="forcing periods per run (default 0.5)")
    parser.add_argument("--repeat", type=int, default=1, help="repetitions of both schedules (default 1)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        # warm the numba cache once so neither schedule pays the compilation
        subprocess.call(_command(folder / "warm.nc", "0.9", 1, args), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for k in range(args.repeat):
            load = os.getloadavg()[0]
            side = _wall([_command(folder / f"a{i}.nc", r, 1, args) for i, r in enumerate(("0.9", "1.1"))], True)
            load2 = os.getloadavg()[0]
            seq = _wall([_command(folder / f"b{i}.nc", r, 2, args) for i, r in enumerate(("0.9", "1.1"))], False)
            print(f"N = {args.resolution}, {args.periods:g} periods per run: two 1-thread jobs side by side "
                  f"{side:.1f} s (load {load:.1f}); one 2-thread job after the other {seq:.1f} s (load {load2:.1f}); "
                  f"ratio {seq / side:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
