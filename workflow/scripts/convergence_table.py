"""Snakemake adapter: region WEFD tables + run benchmark files -> the convergence table (netCDF + CSV).

The cost of a run is its CPU seconds over all sessions (campaign.fidelity.convergence.run_cpu_seconds:
the run file's cpu_time, else the benchmark's) over its simulated duration (periods x T), the
benchmark's max_rss, and for SPH runs the work read from the run file (fluid particles x RHS evaluations per
simulated second: the load-independent cost); regions and runs come from params (run id -> region,
A/L, T/T1, simulated seconds, benchmark file, run file).
"""

import csv
import logging
from pathlib import Path

import math

import xarray as xr

from campaign.fidelity.convergence import convergence_table, run_cpu_seconds
from campaign.io import write_atomic, write_netcdf

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")


def _benchmark(path):
    """(cpu_time, wall s, max_rss) of a Snakemake benchmark file."""
    with open(path, newline="") as fh:
        row = next(csv.DictReader(fh, delimiter="\t"))
    return float(row["cpu_time"]), float(row["s"]), float(row["max_rss"])


def _run(path):
    """(attributes, fluid particles x RHS evaluations per simulated second) of a run file: the work
    is NaN for a theory run; ({}, NaN) without a file."""
    if not Path(path).exists():
        return {}, math.nan
    with xr.open_dataset(path) as run:
        attrs = dict(run.attrs)
        if "diagnostic_evaluations" not in run or float(attrs.get("simulated_time", 0.0)) <= 0.0:
            return attrs, math.nan
        evaluations = float(run["diagnostic_evaluations"].values[-1])
        return attrs, float(attrs["particle_count"]) * evaluations / float(attrs["simulated_time"])


tables = {Path(p).stem: xr.load_dataset(p) for p in snakemake.input.tables}
costs = {}
for region, amplitude, ratio, simulated, path, run_file in snakemake.params.runs.values():
    if Path(path).exists():
        bench_cpu, bench_wall, rss = _benchmark(path)
        attrs, work = _run(run_file)
        cpu, source = run_cpu_seconds(attrs, bench_cpu, bench_wall)
        if source != "benchmark":
            logging.info("%s %s: %.1f CPU s (%s; its last job's benchmark %.1f)", region, Path(run_file).name,
                         cpu, source, bench_cpu)
        costs[(region, amplitude, ratio)] = (cpu / simulated, rss, work)
    else:
        logging.warning("no benchmark file %s: its cost is NaN", path)
table = convergence_table(tables, costs, probe=snakemake.params.probe)
write_netcdf(table, Path(snakemake.output.table))
frame = table.to_dataframe()
write_atomic(Path(snakemake.output.csv), lambda tmp: frame.to_csv(tmp, float_format="%.8g"))
logging.info("%d rows from %d regions", table.sizes["row"], len(tables))
