# SPHERIC benchmark test 2: the 3D dam break on a box of Kleefsman, Fekken, Veldman, Iwanowski &
# Buchner (2005), J. Comput. Phys. 206:363-393 (experiment at MARIN; SPHERIC test-case document,
# Issa & Violeau 2006). x along the tank from the wall on the box side, y across, z up.
# Tank 3.22 x 1.0 x 1.0 m, open roof; water column x = 1.992-3.22 m, the full width, 0.55 m deep;
# the box (0.161 x 0.403 x 0.161 m) on the bed at x = 0.6635-0.8245, y = 0.295-0.698.
# Pressure sensors P1-P4 on the box face toward the reservoir (x = 0.8245) at z = 0.021-0.141,
# P5-P8 on its top, all at y = 0.471 (0.176 from the box's side edge); water heights on the centre
# line, named as the record's columns (H4 the reservoir probe, H1 nearest the door, H2 the middle
# one, H3 behind the box). WC-MPS, numerical settings of configs/dam_break_wc.yaml.
# 20 particles over the depth (spacing 0.55/20). The benchmark document's resolution, 30 over the depth:
#   mpsframe run configs/spheric_test2.yaml --set scene.spacing=0.018333333 --set output.path=spheric_test2_30.nc
# Table (H2, H4 RMS error; P1, P3 impact, peak, mean over 0.5-2 s) and charts against the record:
#   python -m mpsframe.analysis.impact_report spheric spheric_test2.nc --out report
scene:
  name: geometry
  dim: 3
  spacing: 0.0275             # 0.55 / 20 [m]
  domain: {lo: [0.0, 0.0, 0.0], hi: [3.22, 1.0, 1.0]}   # tank walls: the default, every face but z_max
  fluid:
    - box: {lo: [1.992, 0.0, 0.0], hi: [3.22, 1.0, 0.55]}
  solids:
    box_obstacle: {box: {lo: [0.6635, 0.295, 0.0], hi: [0.8245, 0.698, 0.161]}}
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
  eos:
    gamma: 7.0
    sound_speed_factor: 10.0  # c0 = 10 x the scene's velocity scale
stabilisation:
  gradient: difference        # p_j - p_hat_i (Koshizuka et al. 1998)
  artificial_viscosity: 0.1   # Monaghan alpha, MPS form (0.02 over-compresses at a side wall at t = 0.59 s: docs/impact_pressure.md)
time:
  end: 2.0
  courant: 0.2
probes:
  - name: pressure_sensor
    label: box_pressure
    every: 0.0                # every step
    points: [[0.8245, 0.471, 0.021], [0.8245, 0.471, 0.061], [0.8245, 0.471, 0.101], [0.8245, 0.471, 0.141]]
    names: [P1, P2, P3, P4]
    normal: [1.0, 0.0, 0.0]   # the face toward the reservoir
  - name: pressure_sensor
    label: box_top_pressure
    every: 0.0
    points: [[0.8035, 0.471, 0.161], [0.7635, 0.471, 0.161], [0.7235, 0.471, 0.161], [0.6835, 0.471, 0.161]]
    names: [P5, P6, P7, P8]
    normal: [0.0, 0.0, 1.0]   # the top
  - name: wave_gauge
    label: height
    every: 0.001              # the record's rate
    points: [[1.488, 0.5], [0.992, 0.5], [0.496, 0.5], [2.638, 0.5]]
    names: [H1, H2, H3, H4]
output:
  path: spheric_test2.nc
  every: 0.05
