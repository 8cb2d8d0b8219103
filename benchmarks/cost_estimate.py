"""How good is `campaign run`'s SPH cost estimate? Runs a few SPH runs and prints estimated against
measured wall time: prints figures, asserts nothing.

    python benchmarks/cost_estimate.py                      # the default cases, one thread each
    python benchmarks/cost_estimate.py --threads 2 --case 20:1.044:4

Each case ``N:T/T1:periods`` (A/L = 0.01, reference preset) runs as its own ``campaign run``
process, one after the other, after the calibration of ``campaign.runner.cost`` (measured once,
cached; the first case pays it). Printed per case: particles, estimated and measured steps,
estimated and measured wall seconds (the run file's ``wall_time``: the solver loop, without process
start-up and numba's cache load) and their ratio. The last line is the median ratio.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from campaign.io import read_run

DEFAULT_CASES = ("10:1.5:20", "10:1.044:10", "20:1.5:3", "20:1.044:3", "30:1.044:1")


def run_case(case: str, threads: int, folder: Path) -> dict:
    resolution, ratio, periods = case.split(":")
    out = folder / f"N{resolution}-T{ratio}.nc"
    subprocess.run([sys.executable, "-m", "campaign", "run", "--model", "sph", "--amplitude", "0.01",
                    "--period-ratio", ratio, "--resolution", resolution, "--periods", periods,
                    "--threads", str(threads), "--quiet", "--restart", "--out", str(out)], check=True)
    attrs = read_run(out).attrs
    return {"case": case, "particles": int(attrs["particle_count"]),
            "estimated_steps": int(attrs["estimated_steps"]), "steps": int(attrs["steps"]),
            "estimated": float(attrs["estimated_wall_time"]), "measured": float(attrs["wall_time"])}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--case", action="append", metavar="N:T/T1:PERIODS", help=f"default: {' '.join(DEFAULT_CASES)}")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    rows = []
    print(f"{'case':<14}{'particles':>10}{'est. steps':>11}{'steps':>9}{'est. s':>9}{'wall s':>9}{'wall/est':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for case in args.case or DEFAULT_CASES:
            r = run_case(case, args.threads, Path(tmp))
            rows.append(r)
            print(f"{r['case']:<14}{r['particles']:>10}{r['estimated_steps']:>11}{r['steps']:>9}"
                  f"{r['estimated']:>9.1f}{r['measured']:>9.1f}{r['measured'] / r['estimated']:>9.2f}", flush=True)
    ratios = [r["measured"] / r["estimated"] for r in rows]
    print(f"median wall/estimate {statistics.median(ratios):.2f} (range {min(ratios):.2f} ... {max(ratios):.2f}) "
          f"over {len(rows)} runs, {args.threads} thread(s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
