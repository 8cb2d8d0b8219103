"""Snakemake adapter: one case of the stability matrix -> its row as JSON (written atomically).

A solver stop, a broken bound or the wall-time guard is a row like any other (the rule succeeds);
anything else (bad case name, crash) fails the job.
"""

import json
import logging
from pathlib import Path

import numba

from campaign.fidelity.stability import run_case
from campaign.io import write_atomic

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
numba.set_num_threads(snakemake.threads)

p = snakemake.params
row = run_case(snakemake.wildcards.case, resolution=p.resolution, periods=p.periods, max_wall=p.max_wall, physics=p.physics)
text = json.dumps(row, indent=1)
write_atomic(Path(snakemake.output[0]), lambda tmp: tmp.write_text(text))
logging.info("%s: %s %s", row["case"], row["outcome"], row["reason"])
