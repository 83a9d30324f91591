# A sphere resting on a horizontal plane under gravity: it must stay at rest and the plane
# must carry exactly its weight m g.
case_type: spheres
case_name: sphere-at-rest
world:
  dt: 1e-3
  gravity: 0,0,-9.81
  mu: 0.3
spheres:
  x: 0,0,1e-3
  radius: 1e-3
  density: 2400
planes:
  point: 0,0,0
  normal: 0,0,1
run:
  steps: 200
output:
  dir: runs/verification/sphere-at-rest
  snapshot_every: 10
fc:
  rtol: 1e-12
