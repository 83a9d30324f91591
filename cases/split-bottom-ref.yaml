# The paper's reference system (Ries, Unger, Wolf 2007, section III E): N = 10000 grains,
# Lx = 80, Ly = 25 R_max, filling height about 25.6 R_max (the outcome of N at phi ~ 0.60),
# no gravity, p = 500 Pa. Lengths in metres (R_max = 1 mm).
case_type: split_bottom
case_name: split-bottom-ref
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
  prepare_fc_atol: 9.8e-4
  r_max: 1e-3
  lx: 0.080
  ly: 0.025
  n: 10000
  pressure: 500
  preshear_lambda: 60
  window_lambda: 10
  windows: 6
# Solver tolerance: absolute, on the natural-map residual e (a norm of the contact velocity
# errors, m/s): e <= eps sqrt(n_contacts) with eps = 2.5e-5 m/s (0.35% of v_shear per contact,
# r.m.s.; n_contacts ~ 34000). A relative -fc_rtol would be scaled by |q|, which the piston's
# free velocity dt F/m_p dominates (its meaning would change with dt and the piston mass), and a
# 10x looser tolerance widened W_top by ~30% on the small cell.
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
