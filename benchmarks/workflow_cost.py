"""Wall time of a campaign per rule, from Snakemake's benchmark files: prints figures, asserts nothing.

    python benchmarks/workflow_cost.py results/default          # after `make campaign`
    python benchmarks/workflow_cost.py --run config/test.yaml    # run the campaign first, in a temporary folder

Prints, for each rule, the number of jobs and their total, mean and maximum wall-clock seconds
(``benchmark:`` files, one per job), the sum over all jobs, and with ``--run`` the end-to-end wall
time of ``campaign sweep`` (with --cores, default 2) including Snakemake's own start-up.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from campaign.figures.summary import rule_wall_times

REPO = Path(__file__).resolve().parents[1]


def _fail(message: str) -> None:
    print(f"workflow_cost.py: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def report(folder: Path) -> None:
    """Print the per-rule table of the campaign in ``folder``; exit 2 naming it when it holds no campaign."""
    if not (folder / "benchmarks").is_dir():
        _fail(f"{folder} does not exist" if not folder.exists()
              else f"{folder} has no benchmarks/ folder (not a campaign's results folder?)")
    times = rule_wall_times(folder / "benchmarks")
    if not times:
        _fail(f"{folder}/benchmarks holds no benchmark files (no job has run)")
    print(f"{'rule':<16}{'jobs':>6}{'total s':>10}{'mean s':>9}{'max s':>9}")
    for rule, values in sorted(times.items()):
        print(f"{rule:<16}{len(values):>6}{sum(values):>10.1f}{sum(values) / len(values):>9.2f}{max(values):>9.2f}")
    print(f"{'all jobs':<16}{sum(len(v) for v in times.values()):>6}{sum(sum(v) for v in times.values()):>10.1f}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", nargs="?", type=Path, help="a campaign's results folder (results/<name>)")
    parser.add_argument("--run", type=Path, metavar="CONFIG.yaml", help="run this campaign first (temporary folder)")
    parser.add_argument("--cores", type=int, default=2)
    args = parser.parse_args()
    if args.run is None:
        if args.folder is None:
            parser.error("give a results folder or --run CONFIG.yaml")
        report(args.folder)
        return 0
    if not args.run.is_file():
        parser.error(f"--run {args.run}: no such file")
    name = yaml.safe_load(args.run.read_text())["name"]
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        code = subprocess.call([sys.executable, "-m", "campaign", "sweep", "--snakefile", str(REPO / "Snakefile"),
                                "--configfile", str(args.run.resolve()), "--directory", tmp,
                                "--cores", str(args.cores), "--report", str(Path(tmp) / "report.html")],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - start
        print(f"campaign {name}: exit {code}, {wall:.1f} s end to end on --cores {args.cores} (report included)")
        report(Path(tmp) / "results" / name)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
