# Geometry scene, 2D: water at rest over a sloping beach, the bed a half-space
# z < 0.02 + 0.25 x (normal pointing up the slope's outward side, into the water).
scene:
  name: geometry
  spacing: 0.005
  domain: {lo: [0.0, 0.0], hi: [0.4, 0.2]}
  fluid:
    - box: {lo: [0.0, 0.0], hi: [0.4, 0.08]}
  solids:
    beach: {half_space: {point: [0.0, 0.02], normal: [-0.25, 1.0]}}
time: {end: 0.5}
output: {path: geometry_half_space.nc, every: 0.01}
