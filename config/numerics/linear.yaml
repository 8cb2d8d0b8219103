# Linear modal theory numerics for `campaign run --model linear --numerics config/numerics/linear.yaml`
# (in a campaign file the same keys go, unsectioned, under a region's `numerics:`): every key with its
# default. Keep only the keys you change. docs/theory.md section 2 gives the formulas.
linear:
  # damping ratio xi of every mode; inviscid theory has 0; allowed: 0 <= xi < 1
  damping: 0.0
  # rest: fluid at rest in the tank at t = 0 (free modes included); impulsive: at rest in the lab frame;
  # steady: the steady state only; allowed: rest, impulsive, steady
  start: rest
  # modes summed (the series converges like 1/n^2); allowed: integer 1 ... 10000
  n_modes: 201
