# The default case of tools/run-case: a short version of the small split-bottom cell that runs
# in about a minute on one core. 20 x 8 R_max (R_max = 1 mm), about 300 grains, no gravity,
# p = 500 Pa: gas -> compression by the piston until at rest -> shear at v_shear = 0.7 cm/s for
# a shear displacement lambda = 2 (not measured) and one measurement window of lambda = 4.
# Output: runs/default/run.h5 (+ .xdmf); the velocity field is /fields/window_0/v, the shear
# zone shows as v_y(x) going from -v_shear to +v_shear across x = lx/2. The real cases are
# cases/split-bottom-*.yaml.
case_type: split_bottom
case_name: default
world:
  dt: 2e-3
sb:
  prepare_dt: 5e-4
  # Compression and settling must come to rest (r.m.s. grain speed < 5% of v_shear): a solver
  # tolerance 5x tighter than the shear's. With the shear's, the small cell had not passed the
  # rest test after 14000 steps (r.m.s. grain speed stuck at ~8e-4 m/s); with this one, 1100-2300.
  prepare_fc_atol: 1.7e-4
  lx: 0.020
  ly: 0.008
  height: 0.010
  preshear_lambda: 2
  window_lambda: 4
  windows: 1
  rest_force_tol: 0.06   # with fc rtol 1e-4 the piston force settles within a few per cent
# Solver tolerance: absolute, on the natural-map residual e (a norm of the contact velocity
# errors, m/s): e <= eps sqrt(n_contacts) with eps = 2.5e-5 m/s (0.35% of v_shear per contact,
# r.m.s.; n_contacts ~ 1000). A relative -fc_rtol would be scaled by |q|, which the piston's
# free velocity dt F/m_p dominates (its meaning would change with dt and the piston mass), and a
# 10x looser tolerance widened W_top by ~30% on the small cell.
fc:
  rtol: 0
  atol: 8e-4
  max_it: 3000
  on_failure: continue
run:
  progress_seconds: 10
output:
  snapshot_every: 200
