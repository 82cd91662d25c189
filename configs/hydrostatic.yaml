# A resting 2D tank (WC-MPS): bed pressure must stay within 3 % of rho g H after 1 s, the
# surface flat. Two settings differ from the dam-break defaults, because a fluid at rest
# shows the O(l0) errors of the free surface that a violent flow hides (README, "Resting tank"):
#  - stabilisation.gradient_correction: the corrective-matrix gradient (Khayyer & Gotoh 2011),
#    exact for a linear pressure in the truncated neighbourhood of a surface particle. Without
#    it the surface rows need about twice their hydrostatic pressure to stay up, the tank
#    slowly loses that weight (bed -3.8 % at 1 s) and its kinetic energy grows (8e-4 m2/s2).
#  - pressure.surface_depth: 0.5: surface particles (and dry wall particles) carry
#    rho g l0 / 2, the weight of the half spacing of water above their centres (p = 0 there
#    is an O(l0 / 2H) bias: 1.7 % here).
# Measured at l0 = 0.01 m: bed -0.7 % at 1 s (std 16 Pa), -0.7 % at 3 s, kinetic energy
# below 4e-5 m2/s2 throughout (plain gradient, p = 0: -3.8 %, 8e-4 and growing).
# The same tank with the projection method: configs/hydrostatic_ppe.yaml.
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
  solver: eos
  surface_depth: 0.5
stabilisation:
  gradient_correction: true
time:
  end: 1.0
output:
  path: hydrostatic.nc
  every: 0.02
