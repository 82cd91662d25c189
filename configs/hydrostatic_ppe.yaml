# The resting tank of configs/hydrostatic.yaml with the projection method (PPE, Jacobi-CG):
# bed pressure within 3 % of rho g H after 1 s, less bed-pressure noise than WC-MPS.
# Measured at l0 = 0.01 m: 1.013 rho g H, std 9 Pa (WC-MPS of hydrostatic.yaml: std 16 Pa).
# The plain difference gradient is kept here: with the corrective matrix the PPE tank reads
# 0.973 rho g H and its noise triples (31 Pa).
scene:
  name: hydrostatic
  dim: 2
  spacing: 0.01
  tank_length: 0.4
  tank_height: 0.4
  water_depth: 0.3
viscosity:
  model: newtonian
  mu: 1.0e-3
pressure:
  solver: ppe
time:
  end: 1.0
output:
  path: hydrostatic_ppe.nc
  every: 0.02
