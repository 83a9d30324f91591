# A sphere on a plane inclined by theta (downhill along +x; the plane's normal is
# (sin theta, 0, cos theta)). The test sets the angle and the rotation lock:
#   free rotation: rolls with 5/7 g sin(theta) if tan(theta) < 7/2 mu, else slides with
#   g (sin(theta) - mu cos(theta));  locked rotation: sticks if tan(theta) < mu, else slides.
# Defaults below: theta = 20 degrees, mu = 0.3 (rolling).
case_type: spheres
case_name: incline
world:
  dt: 1e-4
  gravity: 0,0,-9.81
  mu: 0.3
spheres:
  x: 3.42020143325669e-4,0,9.39692620785908e-4
  radius: 1e-3
planes:
  point: 0,0,0
  normal: 0.342020143325669,0,0.939692620785908
run:
  steps: 300
output:
  snapshot_every: 1
fc:
  rtol: 1e-13
