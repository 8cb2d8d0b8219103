# The reference study (Bardazzi et al., SPHERIC 2023; docs/solver.md):
# A/L = 0.01 and 0.03, T/T1 from 0.5 to 1.6 in steps of 0.01, SPH at N = h/dr = 100, 200 forcing
# periods with the WEFD window after 80 (the experiments recorded 300 s, i.e. about 240 periods
# at T1). 222 SPH runs of hours each: meant for a cluster,
#     snakemake --profile workflow/profiles/slurm --configfile config/paper.yaml
# The modal region covers the same grid in minutes, for the comparison.
name: paper
periods: 200
transient_periods: 80
threads: 4
mem_mb: 4000
runtime: 2880            # minutes per SPH run job on the cluster (48 h)
checkpoint_wall: 900     # a checkpoint every 15 wall minutes: a preempted job loses little
regions:
  - name: sph
    model: sph
    amplitude: [0.01, 0.03]
    period_ratio: "0.5:1.6:0.01"
    resolution: 100
    # 200 periods is a long record: the terms follow each scene (no shifting below the wave slope
    # 0.1, LES where the flow can turn turbulent), which keeps such runs within the stability
    # bounds (docs/stability.md); physics: reference runs the study's terms at every point
    physics: auto
  - name: modal
    model: modal
    amplitude: [0.01, 0.03]
    period_ratio: "0.5:1.6:0.01"
    numerics: {damping: 0.01}
    threads: 1
    runtime: 30
theory:
  models: [linear, duffing, modal]
  period_ratio: "0.5:1.6:0.002"
  damping: 0.01
figures:
  probe: eta5
  cases:
    - {region: sph, amplitude: 0.03, period_ratio: 0.9}
    - {region: sph, amplitude: 0.03, period_ratio: 1.28}
    - {region: sph, amplitude: 0.01, period_ratio: 1.1}
