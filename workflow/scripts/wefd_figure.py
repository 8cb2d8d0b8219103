"""Snakemake adapter: WEFD tables of the regions + theory tables -> WEFD figure of one amplitude."""

import logging
from pathlib import Path

from campaign.figures.snapshot import save_figure
from campaign.figures.wefd import plot_wefd
from campaign.io import read_wefd
from campaign.io.status import read_status

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

tables = {Path(p).stem: read_wefd(p) for p in snakemake.input.tables}
theory = {Path(p).stem: read_wefd(p) for p in snakemake.input.theory}
scene = snakemake.params.scene
costs = []
for region, paths in snakemake.params.status.items():
    records = [read_status(p) for p in paths]
    wall = sum(float(r.get("wall_time", 0.0)) for r in records)
    failed = sum(r["status"] != "ok" for r in records)
    costs.append(f"{region}: {len(records)} runs, {wall:.0f} s wall in all, {failed} failed")
fig = plot_wefd(
    snakemake.params.amplitude, tables, theory, probe=snakemake.params.probe,
    fill_depth=scene["fill_depth"], tank_length=scene["tank_length"], gravity=scene["gravity"],
    note="; ".join(costs),
)
save_figure(fig, snakemake.output[0], dpi=snakemake.params.dpi)
logging.info("wrote %s from %d tables and %d theory curves", snakemake.output[0], len(tables), len(theory))
