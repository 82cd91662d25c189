# SPHERIC benchmark test 2: the 3D dam break on a box of Kleefsman, Fekken, Veldman, Iwanowski &
# Buchner (2005), J. Comput. Phys. 206:363-393, at the benchmark document's resolution: 30 particles
# over the depth (spacing 0.55/30), 110,550 fluid particles, 263,846 in all. The scene, sensors and
# settings of configs/spheric_test2.yaml (20 over the depth); see that file for the geometry.
# With artificial_viscosity 0.1 this run fails at t = 0.573 s (a fluid particle of the splash along
# the side wall y = 1 m crosses it), so it ends at its last frame before that, t = 0.55 s. It was
# continued from there with alpha 0.2 (docs/impact_pressure.md):
#   mpsframe run --restart spheric_test2_30.nc --set stabilisation.artificial_viscosity=0.2 --set time.end=T
# Table and charts against the record:
#   python -m mpsframe.analysis.impact_report spheric spheric_test2_30.nc --labels "30 over depth" --out report
scene:
  name: geometry
  dim: 3
  spacing: 0.018333333        # 0.55 / 30 [m]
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
  artificial_viscosity: 0.1   # Monaghan alpha, MPS form; 0.2 from t = 0.55 s on in the documented run
time:
  end: 0.55                   # the last frame before the failure at 0.573 s (alpha 0.1)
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
  path: spheric_test2_30.nc
  every: 0.05
