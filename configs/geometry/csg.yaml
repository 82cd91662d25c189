# Geometry scene, 2D, no tank: water in a cup (difference: a box minus a box, walls 5
# spacings thick) with a post (union of a box and a disc) and a hump on the cup's floor
# (intersection of a disc and a half-space), both reaching into the floor.
scene:
  name: geometry
  spacing: 0.005
  domain: {lo: [0.0, 0.0], hi: [0.4, 0.25]}
  tank: {walls: []}
  fluid:
    - box: {lo: [0.07, 0.025], hi: [0.33, 0.15]}
  solids:
    cup:
      difference:
        - box: {lo: [0.045, 0.0], hi: [0.355, 0.2]}
        - box: {lo: [0.07, 0.025], hi: [0.33, 0.25]}
    post:
      union:
        - box: {lo: [0.14, 0.01], hi: [0.165, 0.1]}
        - cylinder: {center: [0.1525, 0.1], radius: 0.02}
    hump:
      intersection:
        - cylinder: {center: [0.26, 0.025], radius: 0.05}
        - half_space: {point: [0.0, 0.01], normal: [0.0, -1.0]}
time: {end: 0.5}
output: {path: geometry_csg.nc, every: 0.01}
