# Theory curves on a fine T/T1 grid for every amplitude of the campaign (campaign theory):
# linear steady response, Duffing-like steady branches (with their jumps) and the modal time
# integration reduced like a simulation. Each is a WEFD table of its own.


def theory_arguments(wildcards):
    args = []
    for amplitude in THEORY_AMPLITUDES:
        args += ["--amplitude", amplitude]
    ratios = config["theory"]["period_ratio"]
    if not isinstance(ratios, str):
        ratios = ",".join(format_value(r) for r in (ratios if isinstance(ratios, list) else [ratios]))
    args += ["--period-ratio", ratios]
    return " ".join(args)


rule theory:
    output:
        f"{RESULTS}/theory/{{theory}}.nc",
    log:
        f"{RESULTS}/logs/theory/{{theory}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/theory/{{theory}}.tsv"
    params:
        args=theory_arguments,
    shell:
        "campaign theory --model {wildcards.theory} {params.args} --out {output} > {log} 2>&1"
