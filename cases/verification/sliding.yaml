# A sphere launched along a horizontal plane with v0 and no spin: friction decelerates it at
# mu g while it spins up, until it rolls without slipping at 5/7 v0 from t* = 2 v0 / (7 mu g).
case_type: spheres
case_name: sliding
world:
  dt: 1e-4
  gravity: 0,0,-9.81
  mu: 0.3
spheres:
  x: 0,0,1e-3
  radius: 1e-3
  v: 0.1,0,0
planes:
  point: 0,0,0
  normal: 0,0,1
run:
  steps: 200
output:
  snapshot_every: 1
fc:
  rtol: 1e-13
