name: jump-reach
description: >
  The jump-step of `jump` with a kinematic limit the paper does not have: the
  CoM stays within 0.75 m (a Romeo leg) of the centre of every foot in
  contact. The planner then crouches before the push-off instead of rising to
  1.3 m on one foot. Optional contact key `reach`, see docs/formats.md.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.14, 0.0, 0.6]
  final_position: [0.6725, 0.0, 0.6]
  max_acceleration: 10.0
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    reach: 0.75
    phases:
      - {start: 0.0, end: 0.6, position: [0.14, 0.1, 0.0]}
      - {start: 2.4, position: [0.495, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    reach: 0.75
    phases:
      - {start: 0.0, end: 2.0, position: [0.14, -0.1, 0.0]}
      - {start: 3.8, position: [0.85, -0.1, 0.0]}
