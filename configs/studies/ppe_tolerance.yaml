# The PPE's CG tolerance against what it leaves: the Martin & Moyce dam break of
# ../dam_break_ppe.yaml at 40 particles across (a/40) and the resting tank of
# ../hydrostatic_ppe.yaml (l0 = 0.01 m, 1 s), at relative tolerances 1e-4 to 1e-10. Scores: the
# front against Martin & Moyce (T <= 3), the interior number-density error n/n0 - 1 the solve
# leaves (probe number_density_error), the bed pressure, the cost. The front curves are kept so
# that each can be compared with the tightest tolerance's.
#   mpsframe study configs/studies/ppe_tolerance.yaml --workers 1 --plot-dir docs/studies
# 12 cases.
name: ppe_tolerance
description: PPE-MPS CG tolerance 1e-4 to 1e-10, dam break at a/40 and resting tank
set:
  output.variables: [position, velocity, number_density, kind]
sweeps:
  - name: dam_break
    base: ../dam_break_ppe.yaml
    set:
      scene.spacing: 0.00142875    # a/40
      time.end: 0.17               # T = 3.1
      output.every: 0.002
      probes: [{name: front}, {name: number_density_error}]
    axes: &tolerances
      pressure.tolerance: [1.0e-4, 1.0e-5, 1.0e-6, 1.0e-7, 1.0e-8, 1.0e-10]
    metrics: [{name: front_error, t_max: 3.0}, number_density_error, time_to_failure]
  - name: tank
    base: ../hydrostatic_ppe.yaml
    set:
      output.every: 0.02
      probes: [{name: tank}, {name: number_density_error}]
    axes: *tolerances
    metrics: [{name: bed_pressure, window: 0.2}, number_density_error, time_to_failure]
keep_outputs: true
plots:
  density_error: {kind: accuracy_cost, error: number_density_error_rms, cost: run_time_s, colour_by: sweep}
