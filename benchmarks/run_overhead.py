"""What `campaign run` adds to an SPH run: checkpoint size and write/read time, run-file write.

For each resolution N the script builds the SPH state (no stepping), then times
``write_checkpoint`` of ``Simulation.get_state()``, ``read_checkpoint`` + ``Simulation.from_state``,
and the run-file write of a 100-period probe series; it prints one line per N (``--json``: one
JSON object per line). Nothing is asserted: these are figures for the README and issue notes.

    python benchmarks/run_overhead.py --resolutions 10 40 200
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from campaign.config import build_run_config
from campaign.io import build_run_dataset, read_checkpoint, write_checkpoint, write_netcdf
from campaign.sph.solver import Simulation


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def measure(resolution: int, folder: Path, repeat: int) -> dict:
    config = build_run_config({"model": "sph", "resolution": resolution, "amplitude": 0.01, "period_ratio": 1.044})
    sim = Simulation(config.scene, config.settings, config.output_interval)
    state = sim.get_state()
    path = folder / f"n{resolution}.nc.ckpt"
    write_s = _best(lambda: write_checkpoint(path, config.fingerprint(), config.record(), state), repeat)
    read_s = _best(lambda: Simulation.from_state(config.scene, config.settings, config.output_interval,
                                                 read_checkpoint(path).state), repeat)
    n = config.n_samples
    eta = np.zeros((len(config.scene.probes), n))
    ds = build_run_dataset(config.scene, "sph", np.arange(n) * config.output_interval, eta,
                           settings=config.settings.to_dict())
    run_s = _best(lambda: write_netcdf(ds, folder / "run.nc"), repeat)
    size = path.stat().st_size
    return {
        "resolution": resolution,
        "fluid_particles": sim.n_fluid,
        "checkpoint_bytes": size,
        "checkpoint_bytes_per_particle": size / sim.n_fluid,
        "checkpoint_write_s": write_s,
        "checkpoint_resume_s": read_s,
        "run_file_write_s_100_periods": run_s,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--resolutions", type=int, nargs="+", default=[10, 40, 200])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.resolutions:
            row = measure(n, Path(tmp), args.repeat)
            if args.json:
                print(json.dumps(row))
            else:
                print(f"N = {n:4d}: {row['fluid_particles']:7d} particles, checkpoint {row['checkpoint_bytes'] / 1e6:7.2f} MB "
                      f"({row['checkpoint_bytes_per_particle']:.0f} B/particle), write {row['checkpoint_write_s'] * 1e3:7.1f} ms, "
                      f"resume {row['checkpoint_resume_s'] * 1e3:7.1f} ms; run file (100 periods) "
                      f"{row['run_file_write_s_100_periods'] * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
