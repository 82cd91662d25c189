# The WC-MPS dam break of configs/dam_break_wc.yaml (Martin & Moyce 1952, a = 0.05715 m,
# 20 particles across the column) with the XSPH smoothed-velocity advection of mpsframe-xsph
# (Monaghan 1989) after each step, its per-particle correction |du| in the output and the
# fluid's kinetic energy per unit depth as a probe. Needs: pip install plugins/mpsframe-xsph
scene:
  name: dam_break
  dim: 2
  spacing: 0.0028575          # a / 20 [m]
  column_width: 0.05715       # a [m]
  column_height: 0.1143       # 2a [m]
  tank_length: 0.40005        # 7a [m]
  tank_height: 0.2286         # 4a [m]
fluid:
  density: 1000.0
  gravity: 9.81
viscosity:
  model: newtonian
  mu: 1.0e-3
kernel:
  name: spiky
  re: 2.1
  re_laplacian: 3.1
pressure:
  solver: eos
  eos:
    gamma: 7.0
    sound_speed_factor: 10.0  # c0 = 10 sqrt(2 g H)
stabilisation:
  gradient: difference
  artificial_viscosity: 0.1
stabilisers:
  - name: xsph                # dr_i/dt = u_i + epsilon sum_j (u_j - u_i) w_ij / n0 over fluid neighbours
    epsilon: 0.3              # the default (Monaghan 1989 uses 0.5); the velocities are not changed
probes:
  - name: front               # the dam break's surge front (a probes list replaces the scene's default)
  - name: kinetic_energy      # sum 0.5 rho l0^2 |u|^2 over the fluid [J m-1]
time:
  end: 0.54                   # T = t sqrt(2 g / a) = 10
  courant: 0.2
output:
  path: dam_break_xsph.nc
  every: 0.005
  variables: [position, velocity, pressure, number_density, kind, xsph_correction]
