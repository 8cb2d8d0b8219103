# The stability matrix (docs/stability.md): every case of campaign.fidelity.stability.CASES as one
# SPH job at N = 10 for 8 forcing periods, then the table results/stability/stability.csv|nc|html.
#
#     snakemake stability_table --cores 2 --configfile config/stability.yaml
#
# A campaign file needs a region: the one below is a single modal run (seconds), so that the
# default target (rule all) is a small campaign too; the matrix is the stability_table target.
name: stability
periods: 40
transient_periods: 14
regions:
  - name: modal
    model: modal
    amplitude: [0.01]
    period_ratio: [1.5]
    numerics: {damping: 0.01}
stability:
  resolution: 10         # N of every case that does not fix its own
  periods: 8             # forcing periods of every case that does not fix its own duration
  cases: all             # or a list of case names
  physics: reference     # every term on (the solver's stress test); auto: the terms each scene needs
