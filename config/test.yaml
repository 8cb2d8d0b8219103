# Tiny campaign for CI (tests/test_workflow_*.py): a 2 x 2 modal grid, few periods, plus one run
# that fails on purpose; well under 2 minutes.
name: test
periods: 40              # forcing periods simulated
transient_periods: 14    # the WEFD window is the last 26 periods (the regime classifier needs 24)
threads: 1
regions:
  - name: modal
    model: modal
    amplitude: [0.01, 0.03]
    period_ratio: [0.8, 1.3]
    numerics: {damping: 0.05}   # strong damping: the free modes decay within the transient
  - name: blowup                # a run made to fail (|beta_1| > 0.01 L): the campaign must go on
    model: modal
    amplitude: 0.03
    period_ratio: 1.0
    numerics: {damping: 0.05, blowup_ratio: 0.01}
theory:
  models: [linear, duffing, modal]
  period_ratio: "0.7:1.4:0.05"
  damping: 0.05
figures:
  probe: eta5
  cases:
    - {region: modal, amplitude: 0.03, period_ratio: 1.3}
