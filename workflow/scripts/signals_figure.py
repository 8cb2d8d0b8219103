"""Snakemake adapter: one run file -> its signals/spectrum figure and its phase-map figure."""

import logging

import matplotlib.pyplot as plt

from campaign.errors import CampaignError
from campaign.figures.signals import plot_phase, plot_signals, run_title
from campaign.figures.snapshot import save_figure
from campaign.io import read_run

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

ds = read_run(snakemake.input[0])
probe, transient = snakemake.params.probe, snakemake.params.transient
for draw, out in ((plot_signals, snakemake.output.signals), (plot_phase, snakemake.output.phase)):
    try:
        fig = draw(ds, probe=probe, transient_periods=transient)
    except CampaignError as exc:  # a failed run too short for its window: say so in the figure
        logging.warning("%s: %s", out, exc)
        fig, ax = plt.subplots(figsize=(8.0, 2.0))
        ax.axis("off")
        ax.text(0.5, 0.5, f"{run_title(ds)}\nno figure: {exc}", ha="center", va="center", wrap=True)
    save_figure(fig, out, dpi=110)
    logging.info("wrote %s", out)
