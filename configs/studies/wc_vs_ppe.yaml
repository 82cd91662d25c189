# Which pressure solver wins at which accuracy: WC-MPS (eos) against projection MPS (ppe) on the
# Martin & Moyce (1952) dam break, 2 kernels x 3 spacings each, front error RMS(Z) for T <= 3.
#   mpsframe study configs/studies/wc_vs_ppe.yaml --plot-dir docs/studies   # -> ./wc_vs_ppe.nc + charts
# Each solver runs its shipped config (../dam_break_wc.yaml, ../dam_break_ppe.yaml), so each keeps
# its own tuned settings; the sweeps differ only in the base. Spacings a/10, a/14, a/20
# (a = 0.05715 m: 10, 14, 20 particles across the column), t <= 0.17 s (T = 3.1): 12 cases.
name: wc_vs_ppe
description: WC-MPS vs PPE-MPS dam break, kernel x spacing per solver, front error vs cost
set:                               # every case
  time.end: 0.17                   # T = t sqrt(2 g / a) = 3.1
  output.every: 0.005
  output.variables: [position, velocity, number_density, kind]
sweeps:
  - name: eos
    description: weakly compressible, c0 = 10 sqrt(2 g H)
    base: ../dam_break_wc.yaml
    axes: &grid
      kernel.name: [spiky, rational]
      scene.spacing: [0.005715, 0.00408214285714, 0.0028575]   # a/10, a/14, a/20
  - name: ppe
    description: pressure Poisson equation (CG), the shipped PPE settings
    base: ../dam_break_ppe.yaml
    axes: *grid
metrics:
  - {name: front_error, t_max: 3.0}
  - conservation
  - time_to_failure
keep_outputs: false
plots:
  accuracy_cost: {error: front_rms}                                            # cost: wall time, compilation included
  accuracy_steady: {kind: accuracy_cost, error: front_rms, cost: run_time_s}   # time stepping only
  convergence: {error: front_rms, group_by: [pressure.solver, kernel.name]}
