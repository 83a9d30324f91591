# Height series for W_top(H): the small cell's footprint (Lx = 40, Ly = 12.5 R_max, R_max = 1 mm)
# with the number of grains set by the filling height -sb_height (m) at phi ~ 0.60. Run one
# file per height, e.g.
#   for H in 0.010 0.015 0.020 0.025; do
#     build/delassus -options_file_yaml cases/split-bottom-height.yaml -sb_height $H \
#       -output_dir runs/split-bottom-height/H$H
#   done
# and the gravity series with -world_gravity 0,0,-9.81 (p = 25 Pa) and another -output_dir; then
#   tools/sb-analyze runs/split-bottom-height/*/run.h5
case_type: split_bottom
case_name: split-bottom-height
# Time step and solver tolerances: why these values, see cases/split-bottom-small.yaml.
world:
  dt: 2e-3
sb:
  prepare_dt: 5e-4
  prepare_fc_atol: 3.7e-4
  r_max: 1e-3
  lx: 0.040
  ly: 0.0125
  height: 0.015
  preshear_lambda: 60
  window_lambda: 10
  windows: 4
# atol = 2.5e-5 m/s x sqrt(n_contacts) with n_contacts ~ 7000 (H = 20 R_max); prepare_fc_atol =
# 5.3e-6 m/s x sqrt(n_contacts) with ~5000 (H = 15 R_max).
fc:
  rtol: 0
  atol: 2.1e-3
  max_it: 3000
  on_failure: continue
run:
  progress_seconds: 60
output:
  snapshot_every: 20000
checkpoint:
  every: 2000
