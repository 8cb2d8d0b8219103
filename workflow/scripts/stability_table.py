"""Snakemake adapter: the stability rows (JSON) -> the table as netCDF, CSV and an HTML page for the report."""

import json
import logging
from pathlib import Path

from campaign.analysis.bounds import BOUNDS
from campaign.fidelity.stability import stability_table
from campaign.io import write_atomic, write_netcdf

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")

rows = [json.loads(Path(path).read_text()) for path in snakemake.input]
table = stability_table(rows)
write_netcdf(table, Path(snakemake.output.table))
frame = table.drop_vars("description").to_dataframe()
write_atomic(Path(snakemake.output.csv), lambda tmp: frame.to_csv(tmp, float_format="%.6g"))
bounds = ", ".join(f"{name} {value:g}" for name, value in BOUNDS.items())
page = (f"<html><head><meta charset='utf-8'><title>{table.attrs['title']}</title></head><body>"
        f"<h1>{table.attrs['title']}</h1><p>Stated bounds: {bounds} (still level in dr; energy: gain only).</p>"
        f"{frame.to_html(float_format=lambda v: f'{v:.4g}', na_rep='')}</body></html>")
write_atomic(Path(snakemake.output.html), lambda tmp: tmp.write_text(page))
logging.info("%d cases: %s", len(rows), ", ".join(f"{r['case']} {r['outcome']}" for r in rows))
