# The reference system with gravity (g = 9.81 m/s^2 switched on after the compression) and
# p = 25 Pa on the piston: N = 10000, Lx = 80, Ly = 25 R_max, the filling height about 25.6 R_max.
# Lengths in metres (R_max = 1 mm).
case_type: split_bottom
case_name: split-bottom-ref-gravity
# Time step and solver tolerances: why these values, see cases/split-bottom-small.yaml.
world:
  dt: 2e-3
  gravity: 0,0,-9.81   # the split-bottom case switches it on after the compression
sb:
  prepare_dt: 5e-4
  prepare_fc_atol: 9.8e-4
  r_max: 1e-3
  lx: 0.080
  ly: 0.025
  n: 10000
  pressure: 25
  preshear_lambda: 60
  window_lambda: 10
  windows: 6
# atol = 2.5e-5 m/s x sqrt(n_contacts), n_contacts ~ 34000; prepare_fc_atol 5x tighter.
fc:
  rtol: 0
  atol: 4.6e-3
  max_it: 3000
  on_failure: continue
run:
  progress_seconds: 60
output:
  snapshot_every: 20000
checkpoint:
  every: 1000
