# Geometry scene, 2D: a water column released towards a cylinder (a disc) above the bed.
scene:
  name: geometry
  spacing: 0.005
  domain: {lo: [0.0, 0.0], hi: [0.4, 0.2]}
  fluid:
    - box: {lo: [0.0, 0.0], hi: [0.1, 0.15]}
  solids:
    cylinder: {cylinder: {center: [0.25, 0.06], radius: 0.03}}
time: {end: 0.5}
output: {path: geometry_cylinder.nc, every: 0.01}
