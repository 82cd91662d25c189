# Self-convergence of the dam break against an obstacle (configs/dam_break_obstacle.yaml): WC-MPS at
# 20, 40 and 80 particles across the column (spacing a/20, a/40, a/80, refinement ratio 2), to
# t = 0.3 s (the surge reaches the obstacle at about 0.18 s). There is no experiment for this
# geometry; the study shows what the horizontal force on the obstacle and the pressure on its
# upstream face converge to, with the observed order and GCI (Celik et al. 2008).
#   mpsframe study configs/studies/obstacle_convergence.yaml --workers 1 --plot-dir docs/studies
# 3 cases; the a/80 run takes most of the time (about 8,000 particles).
name: obstacle_convergence
description: dam break against an obstacle at 20, 40, 80 particles across, self-convergence of the force on it
base: ../dam_break_obstacle.yaml
set:
  time.end: 0.3
  output.every: 0.01
  output.variables: [position, velocity, kind]
axes:
  scene.spacing: [0.0028575, 0.00142875, 0.000714375]   # a/20, a/40, a/80
metrics:
  - conservation
  - time_to_failure
keep_outputs: true                 # the curves are read from the case files
refinement:
  axis: scene.spacing
  curves:
    obstacle_force_x:              # horizontal force on the obstacle [N per m of width]
      variable: obstacle_force
      select: {dim: x}
      grid: [0.16, 0.3, 0.002]
      window: [0.17, 0.3]
    face_pressure_low:             # pressure 0.1a above the bed on the upstream face [Pa]
      variable: face_pressure
      select: {face_pressure_point: "0.1a"}
      grid: [0.16, 0.3, 0.002]
      window: [0.17, 0.3]
plots:
  force_curve: {kind: curve_convergence, curve: obstacle_force_x}
  pressure_curve: {kind: curve_convergence, curve: face_pressure_low}
