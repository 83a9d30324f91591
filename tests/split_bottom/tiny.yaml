# The tiny split-bottom cell of the CTest checks (tests/split_bottom): 16 x 6 R_max, about 190
# grains, dt 5e-4 s. Lengths in metres.
case_type: split_bottom
case_name: sb-tiny
world:
  dt: 5e-4
sb:
  lx: 0.016
  ly: 0.006
  height: 0.010
  preshear_lambda: 0.5
  window_lambda: 2
  windows: 1
fc:
  rtol: 1e-5
  max_it: 2000
  on_failure: continue
run:
  progress_seconds: 0
output:
  snapshot_every: 0
