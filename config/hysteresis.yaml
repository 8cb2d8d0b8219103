# Both branches of the first-mode resonance (docs/fidelity.md, "Both branches of the resonance"):
# A/L = 0.01 and 0.03 across T/T1 = 0.90 ... 1.20, swept up and down with the modal model, each
# point started from its neighbour's final state (campaign run --start-from) and stopped as soon
# as its maxima are steady; the same grid from rest beside it (about a second per modal run); and
# the sweeps with SPH at a coarse N = 10 in steps of 0.02, about 4.5 core-hours (a continued SPH
# point stops once its maxima are steady against its own particle noise, after about 140 periods
# at the default tolerance: docs/fidelity.md, "A continued SPH sweep and the adaptive stop"; drop
# the region for the modal study alone).
#
#   campaign sweep --configfile config/hysteresis.yaml --cores 2   # the chains run two side by side
name: hysteresis
periods: 300             # from rest: the full duration; a continued point: its longest
transient_periods: 200   # from-rest WEFD window: the last 100 periods (continued points: their stop window)
threads: 1
regions:
  - name: sweep
    model: modal
    amplitude: [0.01, 0.03]
    period_ratio: "0.9:1.2:0.01"
    continuation: both        # one up and one down chain per amplitude; the first point from rest
  - name: rest
    model: modal
    amplitude: [0.01, 0.03]
    period_ratio: "0.9:1.2:0.01"
  - name: sph_sweep
    model: sph
    resolution: 10
    amplitude: [0.01, 0.03]
    period_ratio: "0.9:1.2:0.02"
    continuation: both
theory:
  models: [linear, duffing, modal]
  period_ratio: "0.85:1.25:0.005"
  damping: 0.01
figures:
  probe: eta5
