"""Snakemake adapter: the convergence table -> the Pareto figure (error against cost) and the presets.

The presets (campaign.figures.convergence.recommend_presets, budgets PRESET_BUDGETS; where none
meets a budget, the closest configuration and its worst error) go to a CSV file and to an HTML
table for the report; the knob regions' resolutions come from params.
"""

import logging
from pathlib import Path

from campaign.figures.convergence import closest_candidate, plot_convergence, presets_frame, recommend_presets
from campaign.figures.snapshot import save_figure
from campaign.io import write_atomic
from campaign.io.runfile import load_netcdf

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

table = load_netcdf(Path(snakemake.input.table), "convergence table")
save_figure(plot_convergence(table, snakemake.params.resolutions), snakemake.output.figure, dpi=snakemake.params.dpi)
presets = presets_frame(recommend_presets(table), closest_candidate(table))
write_atomic(Path(snakemake.output.csv), lambda tmp: presets.to_csv(tmp, index=False, float_format="%.6g"))
html = presets.to_html(index=False, float_format=lambda v: f"{v:.4g}", na_rep="-")
write_atomic(Path(snakemake.output.presets), lambda tmp: tmp.write_text(f"<html><body>{html}</body></html>\n"))
for row in presets.itertuples():
    logging.info("%s: %s (cost %.4g CPU s/s, worst error %.4g)%s", row.preset, row.configuration,
                 row.cost_cpu_s_per_s, row.worst_error, f"; closest: {row.closest}" if row.closest else "")
