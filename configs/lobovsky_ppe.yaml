# Projection-MPS (PPE) dam break of Lobovsky, Botia-Vera, Castellana, Mas-Soler & Souto-Iglesias
# (2014), J. Fluids Struct. 48:407-434, the H = 300 mm case: the scene and sensors of
# configs/lobovsky_wc.yaml (column H = 0.3 m high, 2H long, tank 1.61 m long, pressure sensors 1, 3, 4
# on the downstream wall at z = 3, 30, 80 mm, every step) with the pressure Poisson equation;
# numerical settings of configs/dam_break_ppe.yaml but an artificial viscosity of 0.02. H / spacing = 50, to t* = t sqrt(g/H) = 7.
# H / spacing = 100:
#   mpsframe run configs/lobovsky_ppe.yaml --set scene.spacing=0.003 --set output.path=lobovsky_ppe_100.nc
# Table and charts against the experiment:
#   python -m mpsframe.analysis.impact_report lobovsky lobovsky_wc.nc lobovsky_ppe.nc --labels WC PPE --out report
scene:
  name: geometry
  dim: 2
  spacing: 0.006              # H / 50 [m]
  domain: {lo: [0.0, 0.0], hi: [1.61, 1.0]}   # walls 1 m high (the tank of the experiment: 0.6 m): the run-up jet and its spray stay inside
  tank: {walls: [x_min, x_max, z_min]}
  fluid:
    - box: {lo: [0.0, 0.0], hi: [0.6, 0.3]}   # 2H x H
  initial_pressure: hydrostatic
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
  solver: ppe
  # shared by both solvers (also used with --set pressure.solver=eos):
  beta: 0.97                  # free surface: n* < beta n0 -> p = 0 (Koshizuka & Oka 1996)
  surface_asymmetry: 0.2      # ... or n* < n0 and |sum r_ij w|/(n0 l0) > 0.2 (as the eos solver)
  clip_negative: true
  ppe:                        # read only with solver ppe (--set pressure.solver=eos ignores it)
    source: number_density    # gamma (n* - n0)/(n0 dt^2)
    relaxation: 0.5
    compressibility: 4.5e-10  # alpha [Pa-1]
    gravity_dt: 0.03          # dt_max = min(l0/U, 0.03 sqrt(l0/g))
    preconditioner: jacobi
    cg_backend: scipy
    tolerance: 1.0e-8
    maxiter: 5000
    initial_guess: previous
    clipped_step: reuse       # the step shortened to land on a frame reuses the last pressure
stabilisation:
  gradient: difference        # p_j - p_hat_i (Koshizuka et al. 1998)
  artificial_viscosity: 0.02  # Monaghan alpha, MPS form: 0.1 (the dam break's) delays the impact (docs/impact_pressure.md)
  collision:
    enabled: false
time:
  end: 1.2242                 # t* = t sqrt(g/H) = 7.0
  courant: 0.1                # as configs/dam_break_ppe.yaml (dt convergence there)
probes:
  - name: pressure_sensor
    label: wall_pressure
    every: 0.0                # every step
    points: [[1.61, 0.003], [1.61, 0.03], [1.61, 0.08]]
    names: ["1", "3", "4"]
    normal: [-1.0, 0.0]       # into the water
output:
  path: lobovsky_ppe.nc
  every: 0.02
