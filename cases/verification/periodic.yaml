# Periodic y in [0, 10 mm): sphere 0 near y_hi moves +y and meets sphere 1 near y_lo across the
# boundary (centres 3 mm apart through the boundary, 7 mm apart inside the box).
case_type: spheres
case_name: periodic
world:
  dt: 1e-4
  mu: 0.3
  periodic_y: true
  y_range: 0,1e-2
spheres:
  x: 0,8.5e-3,0, 0,1.5e-3,0
  radius: 1e-3
  v: 0,0.1,0, 0,0,0
run:
  steps: 300
output:
  snapshot_every: 1
fc:
  rtol: 1e-13
