# A water column collapsing against a step: a layout made outside mpsframe (step_tank.csv,
# one particle per line: x, y, kind), read by the `particles` scene. The path is relative
# to this file's folder.
scene:
  name: particles
  dim: 2
  spacing: 0.01               # l0 [m] of the layout
  path: step_tank.csv
time:
  end: 0.5
output:
  path: step_tank.nc
  every: 0.01
