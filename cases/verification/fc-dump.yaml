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
