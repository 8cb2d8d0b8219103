# WEFD reduction: one table per region (its own model, duration and transient window), reduced
# from every run file of the region with dask by `campaign wefd` (netCDF + CSV).


def region_runs(wildcards):
    return sorted({f"{RESULTS}/{s.path}" for s in SPECS if s.region == wildcards.region})


def region_transient(wildcards):
    region = REGIONS[wildcards.region]
    return format_value(region.get("transient_periods", config["transient_periods"]))


rule wefd:
    input:
        region_runs,
    output:
        table=f"{RESULTS}/wefd/{{region}}.nc",
        csv=f"{RESULTS}/wefd/{{region}}.csv",
    log:
        f"{RESULTS}/logs/wefd/{{region}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/wefd/{{region}}.tsv"
    params:
        transient=region_transient,
        probe=config["figures"]["probe"],
    threads: 2
    shell:
        "campaign wefd {input} --transient-periods {params.transient} --probe {params.probe} --workers {threads} "
        "--out {output.table} > {log} 2>&1"
