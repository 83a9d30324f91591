# A random gas of 150 grains compressed by the piston under p = 500 Pa until at rest. Side walls
# are frictionless so that all vertical load reaches the bottom: normal force on the bottom =
# p A (+ the weight of grains and piston with gravity).
case_type: packing
case_name: packing
world:
  dt: 5e-5
  mu: 0.3
packing:
  n: 150
  lx: 8e-3
  ly: 8e-3
  height: 4e-2
  pressure: 500
  wall_mu: 0
  seed: 3
piston:
  mass: 1e-3
run:
  until_rest: true
  rest_velocity: 1e-4
  rest_fraction: 0.9
  min_steps: 100
  t_end: 0.5
output:
  snapshot_every: 0
fc:
  rtol: 1e-6
  max_it: 2000
  on_failure: continue
