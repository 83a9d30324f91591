# Height series for W_top(H): the small cell's footprint (Lx = 40, Ly = 12.5 R_max, R_max = 1 mm)
# with the number of grains set by the filling height -sb_height (m) at phi ~ 0.60. Run one
# file per height, e.g.
#   for H in 0.010 0.015 0.020 0.025; do
#     build/delassus -options_file_yaml cases/split-bottom-height.yaml -sb_height $H \
#       -output_dir runs/split-bottom-height/H$H
#   done
# and the gravity series with -sb_gravity (p = 25 Pa) and another -output_dir; then
#   tools/sb-analyze runs/split-bottom-height/*/run.h5
case_type: split_bottom
case_name: split-bottom-height
# Time step: in CD the per-step displacement must stay a small fraction of R: dt = 2e-3 s gives
# v_shear dt = 0.014 R_max (36 steps per unit lambda), well inside the alert distance 0.08 R_max.
# dt/2 and dt/4 from one prepared small cell (lambda 20 + 2 windows of 10) gave the same packing
# fraction (0.6064, 0.6069, 0.6062), filling height (19.42-19.44 R_max) and central shear stress
# (161-176 Pa); W_top (7.0, 6.1, 7.3 R_max) differs by realization noise (+-0.6 R_max over lambda 20).
# The compression runs at -sb_prepare_dt 5e-4 (piston at 5 cm/s).
world:
  dt: 2e-3
sb:
  prepare_dt: 5e-4
  # Compression and settling must come to rest (r.m.s. grain speed < 5% of v_shear): a solver
  # tolerance 5x tighter than the shear's. With the shear's, the small cell had not passed the
  # rest test after 14000 steps (r.m.s. grain speed stuck at ~8e-4 m/s); with this one, 1100-2300.
  prepare_fc_atol: 3.7e-4
  r_max: 1e-3
  lx: 0.040
  ly: 0.0125
  height: 0.015
  preshear_lambda: 60
  window_lambda: 10
  windows: 4
# Solver tolerance: absolute, on the natural-map residual e (a norm of the contact velocity
# errors, m/s): e <= eps sqrt(n_contacts) with eps = 2.5e-5 m/s (0.35% of v_shear per contact,
# r.m.s.; n_contacts ~ 7000 at H = 20 R_max). A relative -fc_rtol would be scaled by |q|, which the piston's
# free velocity dt F/m_p dominates (its meaning would change with dt and the piston mass), and a
# 10x looser tolerance widened W_top by ~30% on the small cell.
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
