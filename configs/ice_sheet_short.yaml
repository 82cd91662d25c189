# A reduced ice-sheet case (configs/ice_sheet.yaml) that runs in minutes on one core:
# the same sheet (10.1 cm thick, 3 cm draft, 50 cm long), depth 0.30 m, mean
# velocity 0.5 m/s and the seed's spacing 0.01 m, but a 1.8 m channel (7.5 m) with
# the leading edge at 0.8 m (0.5 m behind the sheet), starting at the inflow
# velocity, and 6 s of flow (90 s), i.e. about 1.7 flow-through times.
# Stabilisation chosen to keep the numerical dissipation low (it smooths the flow
# under the leading edge): corrective-matrix gradient, artificial viscosity 0.02
# with c0 = 10 m/s (alpha c0 = 0.2 m/s against 1.7 with the defaults).
# Profiles at 0.02 m and 0.0801 m downstream of the leading edge (2 s window).
# Measured (docs/open_boundaries.md 3.4): no backflow under the leading edge; the
# first row under the sheet slows to 0.27-0.28 m/s (window mean at 6 s).
# Chart: docs/ice_sheet_profiles.png. An earlier version (spacing 0.015 m, 2.4 m,
# default stabilisation) stopped at 6.8 s on inlet compression.
scene:
  name: ice_sheet
  spacing: 0.01
  channel_length: 1.8
  water_depth: 0.30
  sheet_leading_edge: 0.8
  sheet_length: 0.5
  sheet_thickness: 0.101
  sheet_draft: 0.03
  wall_layers: 4
  initial_velocity: inflow    # no start-up surge at the inlet (the thesis: zero, see docs)
  prepare: hydrostatic
fluid:
  density: 1000.0
  gravity: 9.81
viscosity:
  model: newtonian
  mu: 1.0e-3
pressure:
  solver: eos
  surface_depth: 0.5          # free-surface particles at rho g l0/2
  eos:                        # read only with solver eos
    sound_speed: 10.0         # 5.8 x sqrt(g H): Mach 0.06 at 0.6 m/s, g H / c0^2 = 3 %; halves the artificial viscosity and the step count
boundaries:
  inflow:
    mode: auto
    profile: uniform
    velocity: 0.5
    ramp_time: 0.0
    ghost_pressure: measured  # ghost and entry pressure from the depth measured at the inlet
  outflow:
    mode: auto
probes:
  - name: velocity_profile
    x: 0.82
    label: le002
    window: 2.0
    height: 0.30
  - name: velocity_profile
    x: 0.8801
    label: le0801
    window: 2.0
    height: 0.30
  - name: velocity_profile
    x: 0.5
    label: up
    window: 2.0
    height: 0.33
  - name: free_surface
    window: 2.0
  - name: discharge
    x: 0.4
    window: 2.0
stabilisation:
  gradient_correction: true   # corrective-matrix gradient (Khayyer & Gotoh 2011)
  artificial_viscosity: 0.02  # 0.01 ran 3 s once, failed at 0.6 s once; 0 failed at 1.0 s (docs/open_boundaries.md 3.4)
time:
  end: 6.0
output:
  path: ice_sheet_short.nc
  every: 0.1
  variables: [position, velocity, kind]
