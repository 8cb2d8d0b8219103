"""Snakemake adapter: status files + benchmark files -> the report's summary page (HTML)."""

import logging
from pathlib import Path

from campaign.figures.summary import rule_wall_times, summary_html
from campaign.io import write_atomic
from campaign.io.status import read_status

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

statuses = {Path(p).name[: -len(".status.json")]: read_status(p) for p in snakemake.input.status}
regions = [
    {"periods": snakemake.config["periods"], "transient_periods": snakemake.config["transient_periods"], **r}
    for r in snakemake.params.regions
]
page = summary_html(snakemake.params.name, regions, statuses, rule_wall_times(snakemake.params.benchmarks))
write_atomic(Path(snakemake.output[0]), lambda tmp: tmp.write_text(page))
logging.info("%d runs, %d failed", len(statuses), sum(s["status"] != "ok" for s in statuses.values()))
