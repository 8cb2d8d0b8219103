# A campaign of one's own, complete: copy this file, change the grid, run
#
#     campaign sweep --configfile config/example.yaml --cores 2 --report example-report.html
#
# This file is the whole campaign: nothing else is merged in, and every key it leaves out takes
# its default from config/schema.yaml (docs/workflow.md lists them all). Results go to
# results/example/ (the name below); a second file with the same name is refused.
name: example
periods: 100             # forcing periods simulated by every region that does not say otherwise
transient_periods: 60    # the WEFD window: maxima of the last 40 periods
regions:
  - name: modal          # nonlinear multimodal ODEs: about a second per point
    model: modal
    amplitude: [0.01]
    period_ratio: "0.8:1.2:0.05"   # start:stop:step, stop included: 9 points
    numerics: {damping: 0.01}      # modal damping ratio xi (config/numerics/modal.yaml: every key)
  - name: sph            # one coarse SPH run away from resonance, where linear theory holds
    model: sph
    amplitude: [0.01]
    period_ratio: [1.5]
    resolution: 10       # N = h/dr: coarse and cheap (docs/accuracy.md: what N costs and how accurate it is)
    periods: 20
    transient_periods: 10
    numerics:            # the terms this scene needs (docs/fidelity.md: below a wave slope of 0.1 LES only
      les: false         # damps the wave and shifting gains energy); config/numerics/sph.yaml lists every key
      van_driest: false
      shifting: none
theory:
  models: [linear, duffing]
  period_ratio: "0.7:1.6:0.005"
  damping: 0.01          # as the modal region
figures:
  probe: eta5
  cases:                 # runs that get their signals, spectrum, phase map (and particles, for SPH) drawn
    - {region: modal, amplitude: 0.01, period_ratio: 1.0}
    - {region: sph, amplitude: 0.01, period_ratio: 1.5}
