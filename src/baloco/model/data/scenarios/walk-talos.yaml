name: walk-talos
description: >
  The paper's 3-step walk (Section 3.3, scenario 1) on Talos (example-robot-
  data's talos_reduced.urdf, 90.27 kg): the paper's timing, 0.2 m half steps,
  feet at y = +-0.085 (the sole frames in Talos's half-sitting), each sole the
  0.2 x 0.12 m rectangle centred on left_sole_link / right_sole_link, inside
  Talos's 0.22 x 0.134 m foot, the CoM at 0.86 m (half-sitting: 0.877 m), on a
  floor slab. Executable by `baloco execute` with both methods; see
  docs/robot.md.
robot:
  model: talos
  mass: 90.272192
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.0, 0.0, 0.86]
  final_position: [0.4, 0.0, 0.86]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.86]}
    - {t: 4.5, position: [0.4, 0.0, 0.86]}
terrain:
  - {box: {center: [0.2, 0.0, -0.05], size: [2.0, 1.6, 0.1]}}
contacts:
  - name: left_foot
    shape: {rectangle: [0.2, 0.12]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.0, 0.085, 0.0]}
      - {start: 1.3, end: 3.2, position: [0.2, 0.085, 0.0]}
      - {start: 3.9, position: [0.4, 0.085, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.2, 0.12]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 1.9, position: [0.0, -0.085, 0.0]}
      - {start: 2.6, position: [0.4, -0.085, 0.0]}
