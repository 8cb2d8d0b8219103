# Nonlinear multimodal ODE numerics for `campaign run --model modal --numerics config/numerics/modal.yaml`
# (in a campaign file the same keys go, unsectioned, under a region's `numerics:`): every key with its
# default. Keep only the keys you change; an unknown key or an out-of-range value stops the run with
# the key, the value and what is allowed. docs/theory.md section 3 gives the equations.
modal:
  # modal damping ratio xi, the same for every mode (docs/theory.md 2.4); allowed: 0 <= xi < 1
  damping: 0.01
  # implicit: the modal system as written; explicit: consistently truncated (docs/theory.md 3.3); allowed: implicit, explicit
  form: implicit
  # modes kept: 1..3 nonlinear, 4..n_modes linear; 61 puts the wall probes within 0.4 % of 201 modes; allowed: integer >= 3
  n_modes: 61
  # fixed RK4 steps per forcing period (a multiple of the probe samples per period); allowed: integer >= 8
  steps_per_period: 200
  # |beta_1| / L beyond which the run stops as invalid (docs/theory.md 3.3); allowed: > 0
  blowup_ratio: 0.8
