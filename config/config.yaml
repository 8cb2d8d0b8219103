# The default campaign (make campaign): the reference grid A/L = 0.01, 0.03, T/T1 = 0.5 ... 1.6
# with the nonlinear modal model at every point, two coarse SPH points at A/L = 0.01, and the
# linear, Duffing and modal theory curves: about 8 minutes on a quiet 2-core machine (docs/accuracy.md: costs).
name: default
periods: 150             # forcing periods simulated (the paper's 300 s are ~240 periods at T1)
transient_periods: 80    # WEFD window: the maxima of the last 70 periods (as in the paper: 80 skipped)
threads: 1               # numba threads per run job: two 1-thread jobs beat one 2-thread job on 2 cores
regions:
  - name: modal
    model: modal
    amplitude: [0.01, 0.03]
    period_ratio: "0.5:1.6:0.02"
    numerics: {damping: 0.01}      # modal damping ratio xi (free modes decay by 0.7% over 80 periods)
  - name: sph
    model: sph
    amplitude: [0.01]
    period_ratio: [0.9, 1.1]
    resolution: 12                 # N = h/dr: coarse (2.4 CPU s per simulated s, docs/accuracy.md)
    periods: 24                    # 27 and 33 simulated s: 65 and 79 s of one core
    transient_periods: 14          # WEFD over the last 10 periods
theory:
  models: [linear, duffing, modal]
  period_ratio: "0.5:1.6:0.005"
  damping: 0.01                    # as the modal region
figures:
  probe: eta5
  cases:
    - {region: modal, amplitude: 0.03, period_ratio: 1.28}   # near 2 T2: doubling frequency
    - {region: modal, amplitude: 0.03, period_ratio: 0.9}
    - {region: sph, amplitude: 0.01, period_ratio: 1.1}
