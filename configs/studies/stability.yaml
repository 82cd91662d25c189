# Where each pressure solver breaks, on the Martin & Moyce dam break (t <= 0.17 s, T = 3.1):
#   wc:           WC-MPS at a/10, Courant number x sound-speed ratio c0 / sqrt(2 g H): where WC-MPS
#                 breaks as the sound speed falls toward the flow speed (about sqrt(2 g H));
#   ppe:          PPE-MPS, Courant number x spacing with the shipped settings, whose step is also
#                 capped by dt <= gravity_dt sqrt(l0 / g) (gravity_dt = 0.03);
#   ppe_uncapped: the same with gravity_dt = 1, so that the Courant number sets the step.
#   mpsframe study configs/studies/stability.yaml --plot-dir docs/studies   # -> ./stability.nc + charts
# 28 + 15 + 15 = 58 cases.
name: stability
description: time to failure over Courant number x sound-speed ratio (WC-MPS) and Courant number x spacing (PPE)
set:
  time.end: 0.17
  output.every: 0.01
  output.variables: [position, velocity, number_density, kind]
sweeps:
  - name: wc
    base: ../dam_break_wc.yaml
    set: {scene.spacing: 0.005715}                       # a/10
    axes:
      time.courant: [0.1, 0.2, 0.4, 0.8]
      pressure.sound_speed_factor: [0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0]
  - name: ppe
    base: ../dam_break_ppe.yaml
    axes: &ppe_grid
      time.courant: [0.1, 0.2, 0.3, 0.5, 0.8]
      scene.spacing: [0.005715, 0.00408214285714, 0.0028575]   # a/10, a/14, a/20
  - name: ppe_uncapped
    base: ../dam_break_ppe.yaml
    set: {pressure.gravity_dt: 1.0}
    axes: *ppe_grid
metrics:
  - time_to_failure
  - {name: front_error, t_max: 3.0}
  - conservation
keep_outputs: false
plots:
  wc: {kind: stability, x: time.courant, y: pressure.sound_speed_factor, select: {sweep: wc}}
  ppe: {kind: stability, x: time.courant, y: scene.spacing, select: {sweep: ppe}}
  ppe_uncapped: {kind: stability, x: time.courant, y: scene.spacing, select: {sweep: ppe_uncapped}}
