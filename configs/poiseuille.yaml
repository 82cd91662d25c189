# Plane Poiseuille flow from rest (Morris, Fox & Zhu 1997): a Newtonian fluid between two no-slip
# plates L = 0.01 m apart, periodic in x, driven by a body force F along x from t = 0.
# nu = mu / rho = 1e-4 m2 s-1, F = 0.08 m s-2: steady centre-line velocity u_max = F L^2 / (8 nu)
# = 0.01 m/s; 20 particles across, a period of 12 spacings. The run stops at t = 0.225 s, i.e.
# tau = nu t / L^2 = 0.225 (the profile is still developing: the comparison is with the start-up
# series solution, mpsframe.analysis.metric_plugins.poiseuille_startup). WC-MPS, extrapolated
# no-slip walls (viscosity.wall_velocity default). Checks: `mpsframe validate poiseuille`,
# tests/test_rheology_poiseuille.py (the same flow, within 2 % of u_max at every frame).
scene:
  name: channel
  dim: 2
  spacing: 0.0005             # L / 20 [m]
  channel_length: 0.006       # period along x, 12 spacings [m]
  channel_height: 0.01        # L [m]
  body_force: 0.08            # F [m s-2] along x
fluid:
  density: 1000.0
  gravity: 0.0
viscosity:
  model: newtonian
  mu: 0.1                     # [Pa s]: nu = 1e-4 m2 s-1
pressure:
  solver: eos
time:
  end: 0.225                  # tau = nu t / L^2 = 0.225
output:
  path: poiseuille.nc
  every: 0.0225               # tau steps of 0.0225, as Morris et al.'s figure
