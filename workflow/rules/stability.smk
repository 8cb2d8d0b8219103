# Stability at the extremes (issue 7): one SPH job per case of campaign.fidelity.stability.CASES,
# each writing its row (outcome, reason, time, step, particle, bounds) as JSON, and a table of all
# rows (CSV + netCDF + an HTML page in the report). Enabled by a `stability:` section in the config
# (config/schema.yaml); the default campaign has none, so it never runs there. Ask for it:
#   snakemake stability_table --cores 2 --configfile <config with a stability section>

if "stability" in config:
    import re

    from campaign.fidelity.stability import case_names

    STABILITY = config["stability"]
    STABILITY_CASES = case_names(STABILITY["cases"])
    STABILITY_FILES = [f"{RESULTS}/stability.{ext}" for ext in ("csv", "nc", "html")]
    # The table joins the campaign's report (rule all) whenever the section is present.
    REPORT_FILES.append(f"{RESULTS}/stability.html")

    rule stability_case:
        output:
            f"{RESULTS}/stability/{{case}}.json",
        log:
            f"{RESULTS}/logs/stability/{{case}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/stability/{{case}}.tsv"
        wildcard_constraints:
            case="|".join(re.escape(name) for name in STABILITY_CASES),
        threads: STABILITY["threads"]
        resources:
            runtime=lambda wildcards: int(STABILITY["max_wall"] / 60) + 10,
        params:
            resolution=STABILITY["resolution"],
            periods=STABILITY["periods"],
            max_wall=STABILITY["max_wall"],
            physics=STABILITY["physics"],
        script:
            "../scripts/stability_case.py"

    rule stability_table:
        input:
            [f"{RESULTS}/stability/{name}.json" for name in STABILITY_CASES],
        output:
            csv=f"{RESULTS}/stability.csv",
            table=f"{RESULTS}/stability.nc",
            html=report(f"{RESULTS}/stability.html", caption="../report/stability.rst", category="Stability"),
        log:
            f"{RESULTS}/logs/stability_table.log",
        script:
            "../scripts/stability_table.py"
