# A column of 5 equal spheres on a plane under gravity: the contact below sphere i carries
# the weight of the spheres above it, (k - i) m g.
case_type: spheres
case_name: column
world:
  dt: 1e-3
  gravity: 0,0,-9.81
  mu: 0.3
spheres:
  x: 0,0,1e-3, 0,0,3e-3, 0,0,5e-3, 0,0,7e-3, 0,0,9e-3
  radius: 1e-3
  density: 2400
planes:
  point: 0,0,0
  normal: 0,0,1
run:
  steps: 100
output:
  snapshot_every: 50
fc:
  rtol: 1e-13
  max_it: 100000
