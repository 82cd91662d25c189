# Geometry scene, 2D: a water column released towards a ramp, a polygon that reaches below the
# bed and into the right wall (so that its foot and back merge with the tank's wall layers).
scene:
  name: geometry
  spacing: 0.005
  domain: {lo: [0.0, 0.0], hi: [0.4, 0.2]}
  fluid:
    - box: {lo: [0.0, 0.0], hi: [0.1, 0.15]}
  solids:
    ramp: {polygon: {points: [[0.16, -0.02], [0.42, -0.02], [0.42, 0.09]]}}
time: {end: 0.5}
output: {path: geometry_polygon.nc, every: 0.01}
