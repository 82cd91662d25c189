# WC-MPS dam break of Martin & Moyce (1952) against an obstacle on the bed, built by the
# geometry scene: column a x 2a (a = 2.25 in = 0.05715 m, 20 particles across), tank 7a x 4a
# (walls left, right and bottom), an obstacle box 0.5a wide and 0.5a tall whose front face
# stands 4a downstream of the left wall (x = 4a to 4.5a). The box reaches 0.5a below the bed,
# so that its foot merges with the bed's wall layers instead of getting a wall layer of its own.
# The surge reaches the obstacle's front face at about t = 0.18 s and climbs it as a jet
# (measured at this resolution); the same column without the obstacle: configs/dam_break_wc.yaml.
scene:
  name: geometry
  dim: 2
  spacing: 0.0028575                           # a / 20 [m]
  domain: {lo: [0.0, 0.0], hi: [0.40005, 0.2286]}   # 7a x 4a
  tank: {walls: [x_min, x_max, z_min]}
  fluid:
    - box: {lo: [0.0, 0.0], hi: [0.05715, 0.1143]}  # a x 2a against the left wall
  solids:
    obstacle: {box: {lo: [0.2286, -0.028575], hi: [0.257175, 0.028575]}}  # x 4a..4.5a, up to 0.5a above the bed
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
stabilisation:
  artificial_viscosity: 0.1
time:
  end: 0.54                                    # T = t sqrt(2 g / a) = 10
probes:
  - {name: front}                              # the surge front (connected body)
  - name: force                                # force and moment of the water on the obstacle
    label: obstacle
    solid: obstacle
    every: 0.001
  - name: pressure_sensor                      # on the obstacle's upstream face, 0.1a and 0.3a above the bed
    label: face_pressure
    every: 0.0005
    points: [[0.2286, 0.005715], [0.2286, 0.017145]]
    names: ["0.1a", "0.3a"]
    normal: [-1.0, 0.0]
output:
  path: dam_break_obstacle.nc
  every: 0.005
