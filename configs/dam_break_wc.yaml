# WC-MPS dam break of Martin & Moyce (1952): square-base column, n^2 = 2 (height = 2 x width),
# a = 2.25 in = 0.05715 m, 20 particles across the column. Front error: see README.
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
  eos:                        # read only with solver eos (--set pressure.solver=ppe ignores it)
    gamma: 7.0
    sound_speed_factor: 10.0  # c0 = 10 sqrt(2 g H)
stabilisation:
  gradient: difference        # p_j - p_hat_i (Koshizuka et al. 1998)
  artificial_viscosity: 0.1   # Monaghan alpha, MPS form (acoustic damping)
time:
  end: 0.54                   # T = t sqrt(2 g / a) = 10
  courant: 0.2
output:
  path: dam_break_wc.nc
  every: 0.005
