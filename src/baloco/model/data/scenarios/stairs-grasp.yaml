name: stairs-grasp
description: >
  The stairs scenario with the right hand grasping the side rail (grasp: true,
  at most 150 N): the hand may pull as well as push along the line through
  the CoM. Otherwise as stairs: Paper Section 4.3, scenario 3 (Fig. 8), the 3-step walk of walk-hand up two
  stairs of 0.15 m, one foot per stair (the left foot steps onto stair 1, the
  right foot onto stair 2, the left foot joins it), with the right hand on a
  side rail during step 2 (terrain: the floor, two solid stairs of treads
  0.4 and 0.5 m that hold every foothold, and the rail). The reference moves forward in a straight line and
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
terrain:
  - {box: {center: [0.5, 0.0, -0.05], size: [2.0, 2.0, 0.1]}}      # floor, top face z = 0
  - {box: {center: [0.5, 0.0, 0.075], size: [0.4, 1.0, 0.15]}}     # stair 1: x 0.3-0.7, top face z = 0.15
  - {box: {center: [0.95, 0.0, 0.15], size: [0.5, 1.0, 0.3]}}      # stair 2: x 0.7-1.2, top face z = 0.3
  - {cylinder: {from: [0.0, -0.47, 0.75], to: [1.2, -0.47, 0.75], radius: 0.02}}   # side rail, the hand on its +y side
