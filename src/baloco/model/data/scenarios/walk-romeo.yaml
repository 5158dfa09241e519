name: walk-romeo
description: >
  The paper's 3-step walk (Section 3.3, scenario 1) fitted to Romeo
  (example-robot-data's romeo_small.urdf): Romeo's mass, the CoM at 0.645 m
  (Romeo's upright range is about 0.63-0.69 m), feet at Romeo's hip width
  (y = +-0.1), and 0.2 m between the feet in the double supports, which the
  rear hip's 0.40 rad of extension allows with an upright trunk. Executable
  upright by `baloco execute`; see docs/robot.md.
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
