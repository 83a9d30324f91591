# 50 grains falling under gravity onto the bottom of a periodic box, 20 steps, with steps
# 15, 10 and 20 dumped as FCLIB files (problem, solution, warm-start guess) into the output
# dir. tests/fclib/check_dump.py re-solves step 15 with delassus-fc and compares.
case_type: packing
case_name: fc-dump
world:
  dt: 1e-3
  mu: 0.3
  gravity: 0,0,-9.81
packing:
  n: 50
  lx: 6e-3
  ly: 6e-3
  height: 1.5e-2
  pressure: 500
  seed: 2
# The default piston (3.6e-5 kg under 0.018 N) falls freely at ~500 m/s^2 and moves 13 alert
# distances in step 2, which the time-step guard stops; 10 g falls at ~12 m/s^2 (0.23 m/s, 3
# alert distances per step, at step 20).
piston:
  mass: 1e-2
run:
  steps: 20
  progress_seconds: 0
output:
  dir: runs/verification/fc-dump
  snapshot_every: 0
fc:
  type: nsgs
  rtol: 1e-8
  residual: siconos
  max_it: 10000
  dump_steps: 15
  dump_every: 10
