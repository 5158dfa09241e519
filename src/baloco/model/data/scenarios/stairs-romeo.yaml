name: stairs-romeo
description: >
  The paper's stairs (Section 4.3, scenario 3) fitted to Romeo: the walk of
  walk-romeo up two stairs of 0.10 m (one foot per stair, 0.2 m apart), with
  the right hand on a side rail at y = -0.32 m, 0.7 m above the stair, during
  the right foot's swing. The reference moves forward in a straight line and
  stays 0.635 m above the stair the robot stands on; in the double support
  with the feet on different stairs it is 0.0625 m above the lower one, as
  the rear leg cannot reach a CoM raised further, and it rises to the upper
  stair while the rear foot swings up. Planned within Romeo's kinematic
  limits and executable upright by `baloco execute`; taller stairs are not
  (see docs/robot.md).
robot:
  model: romeo
  mass: 40.52937
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.0, 0.0, 0.635]
  final_position: [0.4, 0.0, 0.835]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.635]}
    - {t: 0.6, position: [0.053333, 0.0, 0.635]}
    - {t: 1.3, position: [0.115556, 0.0, 0.6975]}
    - {t: 1.9, position: [0.168889, 0.0, 0.6975]}
    - {t: 2.6, position: [0.231111, 0.0, 0.785]}
    - {t: 3.2, position: [0.284444, 0.0, 0.785]}
    - {t: 3.9, position: [0.346667, 0.0, 0.835]}
    - {t: 4.5, position: [0.4, 0.0, 0.835]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.0, 0.1, 0.0]}
      - {start: 1.3, end: 3.2, position: [0.2, 0.1, 0.1]}
      - {start: 3.9, position: [0.4, 0.1, 0.2]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 1.9, position: [0.0, -0.1, 0.0]}
      - {start: 2.6, position: [0.4, -0.1, 0.2]}
  - name: right_hand
    shape: {point: true}
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 1.9, end: 2.6, position: [0.3, -0.32, 0.8]}
