"""Sloshing campaign: one `campaign run` job per (A/L, T/T1) point, WEFD tables, theory, report.

    campaign sweep --configfile config/config.yaml --report report.html   # run or resume, then the report
    snakemake --cores 2 --configfile config/config.yaml                  # the same workflow, by hand

The file given with --configfile is the whole campaign: no other campaign file is merged in, and
every value it leaves out comes from config/schema.yaml. A campaign writes only into its own
results folder (results/<name>/): the folder records the campaign file that created it, and
another file naming the same folder is refused (campaign.io.ownership).
The config is checked against config/schema.yaml before any job runs: unknown keys and
out-of-range values stop the workflow with the key, the value and the allowed range. Every run
is named by its grid point and the fingerprint of its result-changing settings (campaign.grid),
so completed runs are reused and changed settings produce new runs.
"""

import os
import sys
from pathlib import Path

from snakemake.utils import min_version, validate

min_version("9.0")

# Jobs call the `campaign` console script of the interpreter that runs Snakemake.
os.environ["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])

from campaign.config.campaign_file import check_campaign_config, load_schema, results_folder
from campaign.errors import InputError
from campaign.grid import expand_runs, theory_amplitudes, format_value
from campaign.io.ownership import claim_results_folder

if not workflow.overwrite_configfiles:
    raise InputError("--configfile", None, "required: the campaign file (e.g. config/config.yaml, config/example.yaml); "
                     "it is the whole campaign, nothing else is merged in")
check_campaign_config(config, load_schema(Path(workflow.basedir) / "config" / "schema.yaml"))
validate(config, "config/schema.yaml")

RESULTS = results_folder(config)
SPECS = expand_runs(config)
claim_results_folder(RESULTS, workflow.overwrite_configfiles, check_only=workflow.dryrun)
RUNS = {spec.run_id: spec for spec in SPECS}
REGIONS = {region["name"]: region for region in config["regions"]}
THEORY_MODELS = config["theory"]["models"]
THEORY_AMPLITUDES = theory_amplitudes(config)
FIGURE_AMPLITUDES = sorted({s.amplitude for s in SPECS} | set(THEORY_AMPLITUDES), key=float)

report: "workflow/report/workflow.rst"

wildcard_constraints:
    model="linear|modal|sph",
    run_id=r"A[0-9.e+-]+-T[0-9.e+-]+-[0-9a-f]+",
    region=r"[A-Za-z0-9_]+",
    amplitude=r"[0-9.e+-]+",
    theory="linear|duffing|modal",

include: "workflow/rules/simulate.smk"
include: "workflow/rules/reduce.smk"
include: "workflow/rules/theory.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/convergence.smk"
include: "workflow/rules/stability.smk"


rule all:
    default_target: True
    input:
        REPORT_FILES,
