# Theory curves on a fine T/T1 grid for every amplitude of the campaign (campaign theory):
# linear steady response, Duffing-like steady branches (with their jumps) and the modal time
# integration reduced like a simulation (its duration and window default to the campaign's).
# Each is a WEFD table of its own; the damping ratio xi applies to every model that has one.


def theory_arguments(wildcards):
    args = []
    for amplitude in THEORY_AMPLITUDES:
        args += ["--amplitude", amplitude]
    ratios = config["theory"]["period_ratio"]
    if not isinstance(ratios, str):
        ratios = ",".join(format_value(r) for r in (ratios if isinstance(ratios, list) else [ratios]))
    args += ["--period-ratio", ratios]
    scene = config["scene"]
    args += ["--fill-depth", format_value(scene["fill_depth"]), "--tank-length", format_value(scene["tank_length"]),
             "--tank-height", format_value(scene["tank_height"]), "--gravity", format_value(scene["gravity"]),
             "--probes", ",".join(format_value(x) for x in scene["probes"])]
    theory = config["theory"]
    args += ["--damping", format_value(theory["damping"])]
    if wildcards.theory == "modal":
        args += ["--periods", format_value(theory.get("periods", config["periods"])),
                 "--transient-periods", format_value(theory.get("transient_periods", config["transient_periods"])),
                 "--ramp-periods", format_value(scene["ramp_periods"])]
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
