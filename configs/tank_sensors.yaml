# A resting 2D tank (0.4 m x 0.3 m of water, l0 = 0.01 m) with the three sensors
# (docs/sensors.md): the pressure at the bed and at the right wall, two wave
# gauges, and the force of the water on the bed and on the right wall. At rest
# they read rho g H (bed), the depth H, rho g V and rho g H^2 / 2.
scene:
  name: hydrostatic
  spacing: 0.01
  tank_length: 0.4
  tank_height: 0.4
  water_depth: 0.3
time:
  end: 0.1
output:
  path: tank_sensors.nc
  every: 0.02
probes:
  - name: pressure_sensor
    label: wall_pressure
    every: 0.0                      # every step
    points: [[0.2, 0.0], [0.4, 0.1]]
    names: [bed, right]
    normal: [[0.0, 1.0], [-1.0, 0.0]]   # into the fluid
    diameter: 0.02
  - name: wave_gauge
    label: gauge
    every: 0.001                    # [s]
    points: [[0.1], [0.3]]
  - name: force
    label: bed
    solid: tank
    every: 0.001
    within: {lo: [0.0, -1.0], hi: [0.4, 0.0]}
  - name: force
    label: right_wall
    solid: tank
    every: 0.001
    within: {lo: [0.4, -1.0], hi: [1.0, 1.0]}
