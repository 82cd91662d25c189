# Geometry scene, 3D: a water column released towards a ramp read from an STL file
# (ramp.stl, written in millimetres: scale 0.001) and a vertical cylinder, both reaching
# below the bed.
scene:
  name: geometry
  dim: 3
  spacing: 0.01
  domain: {lo: [0.0, 0.0, 0.0], hi: [0.4, 0.1, 0.2]}
  fluid:
    - box: {lo: [0.0, 0.0, 0.0], hi: [0.1, 0.1, 0.12]}
  solids:
    ramp: {mesh: {path: ramp.stl, scale: 0.001}}
    pillar: {cylinder: {center: [0.34, 0.05, 0.04], radius: 0.025, axis: z, length: 0.12}}
time: {end: 0.5}
output: {path: geometry_mesh.nc, every: 0.01}
