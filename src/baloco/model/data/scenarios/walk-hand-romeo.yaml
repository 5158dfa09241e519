name: walk-hand-romeo
description: >
  The paper's walk with the right hand on a wall (Section 3.3, scenario 2)
  fitted to Romeo: the walk of walk-romeo, and the right hand on a wall at
  y = -0.32 m (facing +y), 0.7 m high, during the right foot's swing, a point
  within the arm's reach of the shoulder (the paper's y = -0.45 is 0.50-0.52 m
  from it, beyond the arm's 0.478 m). Executable upright by `baloco execute`;
  see docs/robot.md.
robot:
  model: romeo
  mass: 40.52937
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.0, 0.0, 0.645]
  final_position: [0.4, 0.0, 0.645]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.645]}
    - {t: 4.5, position: [0.4, 0.0, 0.645]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.0, 0.1, 0.0]}
      - {start: 1.3, end: 3.2, position: [0.2, 0.1, 0.0]}
      - {start: 3.9, position: [0.4, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 1.9, position: [0.0, -0.1, 0.0]}
      - {start: 2.6, position: [0.4, -0.1, 0.0]}
  - name: right_hand
    shape: {point: true}
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 1.9, end: 2.6, position: [0.3, -0.32, 0.7]}
