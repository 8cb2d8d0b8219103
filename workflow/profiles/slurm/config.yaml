# Snakemake profile for a SLURM cluster (needs the executor plugin:
#     pip install snakemake-executor-plugin-slurm
# then, from the repository root on the login node:
#     snakemake --profile workflow/profiles/slurm --configfile config/paper.yaml
# Each `run` job becomes one SLURM job with the threads, mem_mb and runtime (minutes) of its
# region (config keys threads, mem_mb, runtime); the same workflow runs unchanged on a laptop.
executor: slurm
jobs: 200                      # SLURM jobs queued or running at once
latency-wait: 60               # shared file systems show finished outputs late
keep-going: true               # a failed job does not stop the other runs
rerun-incomplete: true         # a job killed by the scheduler (time limit, preemption) reruns ...
retries: 2                     # ... up to twice; campaign run resumes from its checkpoint
printshellcmds: true
# Job states from squeue, not sacct: sacct reports a cancelled job as "CANCELLED by <uid>", which
# the plugin (2.8) does not take for a failure, so a job cancelled by scancel (the user, an admin)
# left the workflow waiting for ever; squeue says "CANCELLED" and the retry goes out. The plugin
# itself falls back to sacct where the cluster's MinJobAge is under 120 s.
slurm-status-command: squeue
rerun-triggers: [mtime, params, input, software-env]   # not code: run ids name every setting
default-resources:
  # slurm_partition: "compute"  # your partition
  # slurm_account: "project"    # your account, if the cluster requires one
  mem_mb: 2000
  runtime: 60
set-resources:
  wefd:
    mem_mb: 4000
    runtime: 60
  theory:
    runtime: 30
