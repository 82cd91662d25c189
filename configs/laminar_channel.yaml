# Laminar sloped open channel with inflow, outflow and storage particles (issue 5):
# a check of the open boundaries against the analytic half-Poiseuille profile
#     u(z) = (f / nu) (H z - z^2 / 2),  f = g S,  surface velocity u_s = f H^2 / (2 nu),
#     depth-mean velocity U = f H^2 / (3 nu)   (steady uniform laminar film flow).
# Chosen to run in minutes on one core (not a seed case):
#   H = 0.1 m, 10 particle rows (spacing 0.01 m), L = 1 m (10 H),
#   nu = mu/rho = 0.025 m2/s (a syrup), U = 0.5 m/s
#   -> Re = U H / nu = 2 (laminar), Fr = U / sqrt(g H) = 0.50 (sub-critical),
#   f = 3 nu U / H^2 = 3.75 m/s2 along the bed (scene.body_force; the model problem
#   is the film driven by f with the vertical gravity g, which is what the analytic
#   profile solves: no small-slope approximation is involved), u_s = 0.75 m/s.
# Why Re = 2: at Re = 10 (nu = 5e-3, f = 0.75, the same profile) the depth rose
# by 8-13 % within 4 s and the profile flattened (L2 11-15 %): the particle
# disorder of the sheared WC-MPS flow adds a numerical shear stress of roughly
# 25 % (no artificial viscosity) to 45 % (alpha = 0.1) of the physical one at this
# resolution (docs/open_boundaries.md); at Re = 2 it is a few per cent.
# Flow-through time L / U = 2 s; viscous time H^2 / nu = 0.4 s; steady from ~4 s.
# The profile is taken at x = 0.5 m, averaged over the frames of the last 2 s.
# Stabilisation (measured, docs/open_boundaries.md 3.1; 6 s, Re = 2): the WC-MPS
# defaults (plain difference gradient, artificial viscosity 0.1, surface p = 0)
# give depth +3.0 %, profile L2 3.7 %: the disordered sheared flow adds resistance.
# The corrective-matrix gradient (+1.9 %, 2.0 %), no artificial viscosity and the
# free-surface pressure rho g l0/2 (+1.1 %, 1.6 %; at 12 s +1.4 %, 1.5 %) meet the
# issue's 2 % depth and 5 % profile.
scene:
  name: open_channel
  spacing: 0.01
  channel_length: 1.0
  water_depth: 0.1
  body_force: 3.75            # f [m s-2]
  initial_velocity: inflow
  profile_x: 0.5
fluid:
  density: 1000.0
  gravity: 9.81
viscosity:
  model: newtonian
  mu: 25.0                    # nu = 0.025 m2/s
pressure:
  solver: eos
  surface_depth: 0.5          # free-surface particles at rho g l0/2 (the surface half a spacing above them)
stabilisation:
  gradient_correction: true   # corrective-matrix pressure gradient (Khayyer & Gotoh 2011)
  artificial_viscosity: 0.0   # alpha = 0.1 adds shear resistance (depth +1.9 % with it, +1.1 % without)
boundaries:
  inflow:
    mode: auto                # -> known_velocity (Fr < 1)
    profile: table             # u(z) = (f/nu)(H z - z^2/2), z above the bed [m, m/s]
    table:
      - [0.000, 0.000000]
      - [0.005, 0.073125]
      - [0.010, 0.142500]
      - [0.015, 0.208125]
      - [0.020, 0.270000]
      - [0.025, 0.328125]
      - [0.030, 0.382500]
      - [0.035, 0.433125]
      - [0.040, 0.480000]
      - [0.045, 0.523125]
      - [0.050, 0.562500]
      - [0.055, 0.598125]
      - [0.060, 0.630000]
      - [0.065, 0.658125]
      - [0.070, 0.682500]
      - [0.075, 0.703125]
      - [0.080, 0.720000]
      - [0.085, 0.733125]
      - [0.090, 0.742500]
      - [0.095, 0.748125]
      - [0.100, 0.750000]
  outflow:
    mode: auto                # -> known_pressure (Fr < 1)
probes:
  - name: velocity_profile
    x: 0.5
    window: 2.0
    height: 0.15
  - name: free_surface
    window: 2.0
  - name: discharge
    x: 0.5
    window: 2.0
time:
  end: 6.0                    # 3 flow-through times
output:
  path: laminar_channel.nc
  every: 0.1
  variables: [position, velocity, pressure, kind]
