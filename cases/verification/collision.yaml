# Head-on collision of two equal spheres (no gravity): contact dynamics with the gap term is
# perfectly inelastic, both move at v0/2 after contact, momentum is conserved to round-off.
case_type: spheres
case_name: collision
world:
  dt: 1e-4
  mu: 0.3
spheres:
  x: 0,0,0, 3e-3,0,0
  radius: 1e-3
  v: 0.1,0,0, 0,0,0
run:
  steps: 300
output:
  snapshot_every: 1
fc:
  rtol: 1e-13
