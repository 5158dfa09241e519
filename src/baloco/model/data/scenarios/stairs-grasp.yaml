name: stairs-grasp
description: >
  The stairs scenario with the right hand grasping the side rail (grasp: true,
  at most 150 N): the hand may pull as well as push along the line through
  the CoM. Otherwise as stairs: Paper Section 4.3, scenario 3 (Fig. 8), the 3-step walk of walk-hand up two
  stairs of 0.15 m, one foot per stair (the left foot steps onto stair 1, the
  right foot onto stair 2, the left foot joins it), with the right hand on a
  side rail during step 2. The reference moves forward in a straight line and
  stays 0.6 m above the stair the robot stands on, rising during the double
  supports in which the feet change stair. Values the paper leaves out are
  documented in docs/fppsca.md.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.14, 0.0, 0.6]
  final_position: [0.85, 0.0, 0.9]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.14, 0.0, 0.6]}
    - {t: 1.3, position: [0.345111, 0.0, 0.6]}
    - {t: 1.9, position: [0.439778, 0.0, 0.75]}
    - {t: 2.6, position: [0.550222, 0.0, 0.75]}
    - {t: 3.2, position: [0.644889, 0.0, 0.9]}
    - {t: 4.5, position: [0.85, 0.0, 0.9]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.14, 0.1, 0.0]}
      - {start: 1.3, end: 3.2, position: [0.495, 0.1, 0.15]}
      - {start: 3.9, position: [0.85, 0.1, 0.30]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 1.9, position: [0.14, -0.1, 0.0]}
      - {start: 2.6, position: [0.85, -0.1, 0.30]}
  - name: right_hand
    shape: {point: true}
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    grasp: true
    max_force: 150.0
    phases:
      - {start: 1.9, end: 2.6, position: [0.55, -0.45, 0.75]}
