name: walk-hand-talos
description: >
  walk-talos with the right hand on a wall whose face is at y = -0.5 m (facing
  +y), at (0.3, -0.5, 0.85), during the right foot's swing, pressing at most
  20 N: uncapped, the plans lean on the hand more than the shoulder
  (arm_right_2_joint, 22.3 N m) holds. Executable by `baloco execute` with
  both methods; see docs/robot.md.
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
  - {box: {center: [0.3, -0.55, 0.75], size: [1.2, 0.1, 1.5]}}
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
  - name: right_hand
    shape: {point: true}
    max_force: 20.0
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 1.9, end: 2.6, position: [0.3, -0.5, 0.85]}
