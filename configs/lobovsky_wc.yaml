# WC-MPS dam break of Lobovsky, Botia-Vera, Castellana, Mas-Soler & Souto-Iglesias (2014),
# J. Fluids Struct. 48:407-434, the H = 300 mm case: a water column H = 0.3 m high and 2H = 0.6 m
# long at the upstream wall of a tank 1.61 m long; pressure sensors on the downstream wall centred
# at z = 3, 30 and 80 mm above the bed (the paper's sensors 1, 3, 4), sampled at every step.
# H / spacing = 50; numerical settings of configs/dam_break_wc.yaml but an artificial viscosity of 0.02. To t* = t sqrt(g/H) = 7.
# H / spacing = 100:
#   mpsframe run configs/lobovsky_wc.yaml --set scene.spacing=0.003 --set output.path=lobovsky_wc_100.nc
# Table (impact time, first peak, mean p* over 2.4 <= t* <= 7, noise) and charts against the experiment:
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
  solver: eos
  eos:                        # read only with solver eos (--set pressure.solver=ppe ignores it)
    gamma: 7.0
    sound_speed_factor: 10.0  # c0 = 10 x the scene's velocity scale
stabilisation:
  gradient: difference        # p_j - p_hat_i (Koshizuka et al. 1998)
  artificial_viscosity: 0.02  # Monaghan alpha, MPS form: 0.1 (the dam break's) delays the impact (docs/impact_pressure.md)
time:
  end: 1.2242                 # t* = t sqrt(g/H) = 7.0
  courant: 0.2
probes:
  - name: pressure_sensor
    label: wall_pressure
    every: 0.0                # every step
    points: [[1.61, 0.003], [1.61, 0.03], [1.61, 0.08]]
    names: ["1", "3", "4"]
    normal: [-1.0, 0.0]       # into the water
output:
  path: lobovsky_wc.nc
  every: 0.02
