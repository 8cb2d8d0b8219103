# One `campaign run` job per grid point (shell, not script: touching a script must not re-run
# simulations; the kernels live in the package, where numba caches them). A point of a
# continuation sweep takes its predecessor's run file as input and starts from its final state.
#
# A run that diverges still writes its run file (status = the reason, series up to the failure)
# and its status file RUN.status.json, and exits with status 3. The status file is this rule's output,
# so the failure does not stop the campaign; the WEFD table marks the point and the report lists
# it. Any other exit (bad option: 2, crash) fails the job. A killed job leaves
# RUN.nc.ckpt beside the missing run file, and the rerun continues from it (campaign run resumes
# by default from a checkpoint of the same settings). A sweep point whose predecessor failed is
# not run: its run file (no samples) and status file say why, with exit status 3 as well.

import yaml

from campaign.grid import default_runtime_minutes
from campaign.io import write_atomic


def _numerics_path(spec):
    return f"{RESULTS}/{spec.numerics_path}"


def _snapshot_times(spec):
    """SPH runs save the particles half a period and one period before the end (s)."""
    periods = float(spec.options["periods"])
    return ",".join(f"{(periods - k) * spec.period:.6f}" for k in (1.0, 0.5) if periods > k)


def run_arguments(wildcards):
    """Only result-changing options: params are a rerun trigger, so controls (threads, the
    checkpoint interval) go through threads and resources, which never re-run a completed run."""
    spec = RUNS[wildcards.run_id]
    args = spec.arguments()
    if spec.numerics:
        args += ["--numerics", _numerics_path(spec)]
    if spec.model == "sph":
        args += ["--snapshots", _snapshot_times(spec)]
    if spec.start_from:
        args += ["--start-from", f"{RESULTS}/{spec.start_from}"]
    return " ".join(args)


def run_predecessor(wildcards):
    """A continued run's input: the run file of the point before it in its chain (campaign.grid)."""
    spec = RUNS[wildcards.run_id]
    return [f"{RESULTS}/{spec.start_from}"] if spec.start_from else []


def run_resource(name):
    def value(wildcards):
        spec = RUNS[wildcards.run_id]
        return REGIONS[spec.region].get(name, config[name])
    return value


def run_runtime(wildcards):
    """Minutes: the region's or the campaign's runtime, else (SPH) the run's cost estimate with a margin."""
    spec = RUNS[wildcards.run_id]
    explicit = REGIONS[spec.region].get("runtime", config.get("runtime"))
    if explicit is not None:
        return explicit
    return default_runtime_minutes(spec, run_resource("threads")(wildcards))


onstart:
    # Content-named numerics files: written once, never changed, so they never re-trigger runs.
    for spec in SPECS:
        path = Path(_numerics_path(spec))
        if spec.numerics and not path.exists():
            text = yaml.safe_dump(dict(spec.numerics), sort_keys=True)
            write_atomic(path, lambda tmp, text=text: tmp.write_text(text))


rule run:
    input:
        run_predecessor,
    output:
        run=f"{RESULTS}/runs/{{model}}/{{run_id}}.nc",
        status=f"{RESULTS}/runs/{{model}}/{{run_id}}.status.json",
    log:
        f"{RESULTS}/logs/run/{{model}}/{{run_id}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/run/{{model}}/{{run_id}}.tsv"
    params:
        args=run_arguments,
    threads: run_resource("threads")
    resources:
        mem_mb=run_resource("mem_mb"),
        runtime=run_runtime,
        checkpoint_wall=config["checkpoint_wall"],
    shell:
        "rc=0; campaign run {params.args} --threads {threads} --checkpoint-wall {resources.checkpoint_wall} "
        "--out {output.run} > {log} 2>&1 || rc=$?; "
        "if [ $rc -ne 0 ]; then "
        "{{ [ $rc -eq 3 ] && [ -s {output.status} ]; }} || exit $rc; "
        "echo \"campaign run exited with status $rc; its status file records the failure\" >> {log}; "
        "fi"
