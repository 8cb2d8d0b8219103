"""Snakemake adapter: an SPH run's particle snapshots (RUN.snap.nc) -> particles coloured by pressure.

The run rule asks every SPH run for snapshots one period and half a period before its end; the
figure shows the last one taken. A run that failed before its first snapshot has none, and the
figure says so.
"""

import logging
from pathlib import Path

import matplotlib.pyplot as plt

from campaign.figures.snapshot import draw_snapshot, save_figure
from campaign.io import read_run
from campaign.io.snapshots import read_snapshots, select_snapshot, snapshot_path

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

run = Path(snakemake.input[0])
snap = snapshot_path(run)
if snap.is_file():
    snapshots = read_snapshots(snap)
    fig = draw_snapshot(select_snapshot(snapshots, float(snapshots["time"].values[-1])))
else:
    status = read_run(run).attrs["status"]
    fig, ax = plt.subplots(figsize=(6.0, 2.0))
    ax.axis("off")
    ax.text(0.5, 0.5, f"no particle snapshot: the run ended with status {status!r}", ha="center")
save_figure(fig, snakemake.output[0], dpi=110)
logging.info("wrote %s", snakemake.output[0])
