# The speed-accuracy table of a study (config/convergence.yaml): not part of `all`; ask for it:
#   snakemake --configfile config/convergence.yaml convergence_table
# One row per (region, scene): eta5 WEFD, regime, CPU s per simulated s, peak memory, error
# against the finest resolution and the Richardson extrapolation (campaign.fidelity.convergence).


def _convergence_runs():
    """run id -> (region, A/L, T/T1, simulated s, benchmark file); a benchmark is not an output, so the
    rule waits for the status files and reads the benchmarks beside them."""
    return {s.run_id: (s.region, float(s.amplitude), float(s.period_ratio), float(s.options["periods"]) * s.period,
                       f"{RESULTS}/benchmarks/run/{s.model}/{s.run_id}.tsv") for s in SPECS}


rule convergence_table:
    input:
        tables=WEFD_TABLES,
        status=sorted({f"{RESULTS}/runs/{s.model}/{s.run_id}.status.json" for s in SPECS}),
    output:
        table=f"{RESULTS}/convergence.nc",
        csv=f"{RESULTS}/convergence.csv",
    log:
        f"{RESULTS}/logs/convergence_table.log",
    params:
        runs=_convergence_runs(),
        probe=config["figures"]["probe"],
    script:
        "../scripts/convergence_table.py"
