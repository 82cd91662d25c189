# The reduced ice-sheet case (configs/ice_sheet_short.yaml) at a quarter of the seed's spacing,
# 0.0025 m, in a shorter channel (1.1 m, the leading edge at 0.4 m), with particle shifting, for
# 2 s: a check of whether the backflow under the leading edge appears when the draft is resolved
# by 12 particle rows instead of 3. Everything else as ice_sheet_short.yaml. About 55,000 active
# particles.
# Measured (docs/open_boundaries.md 3.4, 2 threads on the 2-core VM): 2 s in 40,000 steps,
#   3,226 s wall, 0.74 M particle-steps/s; books exact. First row under the sheet 0.02 m behind
#   the leading edge, mean of the frames after 1 s: +0.07 m/s (0.01 m: +0.27, 0.005 m: +0.10),
#   3 of 10 frames negative: slower with refinement, still no backflow in the mean. The inlet
#   depth rose to 0.335 m, 3,634 particles were returned there, and the discharge under the sheet
#   was 0.133 m2/s against 0.150 prescribed (shifting raises the inlet depth; see the doc).
scene:
  name: ice_sheet
  spacing: 0.0025             # a quarter of the seed's 0.01 m: 12 rows in the 3 cm draft
  channel_length: 1.1         # 0.4 m upstream of the sheet, 0.2 m behind it (the seed: 7.5 m)
  water_depth: 0.30
  sheet_leading_edge: 0.4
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
    x: 0.42
    label: le002
    window: 2.0
    height: 0.30
  - name: velocity_profile
    x: 0.4801
    label: le0801
    window: 2.0
    height: 0.30
  - name: velocity_profile
    x: 0.2
    label: up
    window: 2.0
    height: 0.33
  - name: free_surface
    window: 2.0
  - name: discharge
    x: 0.2
    window: 2.0
stabilisation:
  gradient_correction: true   # corrective-matrix gradient (Khayyer & Gotoh 2011)
  artificial_viscosity: 0.02
  shifting:
    enabled: true             # Fickian particle shifting (README, "Particle shifting")
time:
  end: 2.0
output:
  path: ice_sheet_fine.nc
  every: 0.1
  variables: [position, velocity, kind]
