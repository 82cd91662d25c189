# The seed's straight open channel (configs/open_channel.yaml) at twice its spacing, 0.02 m, with
# the stabilisation of configs/laminar_channel.yaml (corrected gradient, free-surface pressure
# rho g l0/2) and a fifth of the default artificial viscosity: the variant that runs the seed's
# 200 s here, in under half an hour on one core.
#
# Measured (2-core x86-64 VM, one thread, the other core busy; docs/open_boundaries.md 3.3):
#   200 s in 700,400 steps, 1,399 s wall (23.3 min), 1.84 M particle-steps/s, 3,665 active
#   particles on average; books exact (0 violations of active + storage = capacity and of
#   entered - left = change of fluid; 29,850 entered, 29,786 left); inlet depth 0.207 m over the
#   last 20 s (prescribed 0.20), 50 particles (0.17 % of the inflow) returned at the inlet;
#   discharge at A 0.0597 m2/s (0.060 prescribed); profile at A 0.286-0.295 m/s from bed to surface.
#   Steady by the 1 % over 10 s test (probe Aw, the partly filled surface bin left out) first at
#   51 s (about 6 min wall), but it does not hold: later changes over 10 s are 2.4 % (median), up
#   to 4.9 %, because the flow keeps oscillating (depth-mean velocity at A 0.288-0.300 m/s).
#     python -m mpsframe.analysis.open_channel steady open_channel_coarse.nc --var profile_Aw_u
# With the defaults (artificial viscosity 0.1, plain gradient) the same spacing runs with the
# inlet 0.07 m too deep and 41 % of the inflow thrown back, and fails at 43.9 s; at 0.01 m
# these settings fail at the outlet in the start-up (1.7 s with alpha 0.02, 2.9 s with 0.04),
# which is why configs/open_channel.yaml keeps the defaults.
scene:
  name: open_channel
  spacing: 0.02
  channel_length: 5.0
  water_depth: 0.20
  slope: 0.0
  wall_layers: 4              # the seed: 4 layers, the first the wall layer
  initial_velocity: zero
  prepare: hydrostatic
  profile_x: 2.5
fluid:
  density: 1000.0
  gravity: 9.81
viscosity:
  model: newtonian
  mu: 1.0e-3
pressure:
  solver: eos
  surface_depth: 0.5          # free-surface particles at rho g l0/2 (as configs/laminar_channel.yaml)
boundaries:
  inflow:
    mode: auto                # -> known_velocity (Fr = 0.21)
    profile: uniform          # also: log_law (with roughness k_s), table
    velocity: 0.30
    ramp_time: 2.0
    ghost_pressure: measured  # ghost and entry pressure from the depth measured at the inlet
  outflow:
    mode: auto                # -> known_pressure, hydrostatic at the outflow depth 0.20 m
probes:
  - name: velocity_profile    # A, x = 2.5 m; 10 s window
    x: 2.5
    window: 10.0
    height: 0.25
  - name: velocity_profile    # A over a 0.6 m slab (|x - 2.5| < 15 spacings): the steady-state test
    x: 2.5
    label: Aw
    half_width: 15.0
    window: 10.0
    height: 0.25
  - name: velocity_profile    # the same station, 1 s window (for Figure 3-7-like snapshots)
    x: 2.5
    label: A1s
    window: 1.0
    height: 0.25
  - name: free_surface
    window: 10.0
  - name: discharge
    x: 2.5
    window: 10.0
stabilisation:
  gradient_correction: true   # corrective-matrix gradient (Khayyer & Gotoh 2011)
  artificial_viscosity: 0.02  # alpha c0 l0 = 5.6e-3 m2/s (defaults: 0.1, 2.8e-2 m2/s)
time:
  end: 200.0
output:
  path: open_channel_coarse.nc
  every: 0.5
  variables: [position, velocity, kind]
