# Linear split-bottom cell, small: about 2000 grains, Lx = 40, Ly = 12.5 (R_max units), no gravity.
case_type: split_bottom
case_name: split-bottom-small
world:
  dt: 5e-4
sb:
  r_max: 1e-3
  lx: 0.040
  ly: 0.0125
  n: 2000
  pressure: 500
  preshear_lambda: 60
  window_lambda: 10
  windows: 6
fc:
  rtol: 1e-4
  max_it: 2000
  on_failure: continue
run:
  progress_seconds: 30
output:
  snapshot_every: 20000
checkpoint:
  every: 2000
