name: stairs-romeo
description: >
  The paper's stairs (Section 4.3, scenario 3) fitted to Romeo: the walk of
  walk-romeo up two solid stairs of 0.10 m with treads of 0.30 m (one foot
  per stair: the left foot steps onto stair 1, the right foot from the floor
  onto stair 2, the left foot joins it), with the right hand on a side rail
  at y = -0.32 m, 0.7 m above stair 1 (at x = 0.2 m, behind the CoM: ahead
  of it the wrist's torque limits bind), during the right foot's swing. Each
  tread is longer than the sole (0.283 m), so the terrain holds every
  foothold; the feet are 0.3 m apart in the double supports. The reference
  moves forward in a straight line and stays 0.635 m above the stair the
  robot stands on; in the double support with the feet on different stairs
  it is 0.0625 m above the lower one, as the rear leg cannot reach a CoM
  raised further, and it rises to the upper stair while the rear foot swings
  up. Planned within Romeo's kinematic limits (see docs/robot.md).
robot:
  model: romeo
  mass: 40.52937
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.0, 0.0, 0.635]
  final_position: [0.6, 0.0, 0.835]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.635]}
    - {t: 0.6, position: [0.08, 0.0, 0.635]}
    - {t: 1.3, position: [0.173333, 0.0, 0.6975]}
    - {t: 1.9, position: [0.253333, 0.0, 0.6975]}
    - {t: 2.6, position: [0.346667, 0.0, 0.785]}
    - {t: 3.2, position: [0.426667, 0.0, 0.785]}
    - {t: 3.9, position: [0.52, 0.0, 0.835]}
    - {t: 4.5, position: [0.6, 0.0, 0.835]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.0, 0.1, 0.0]}
      - {start: 1.3, end: 3.2, position: [0.3, 0.1, 0.1]}
      - {start: 3.9, position: [0.6, 0.1, 0.2]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 1.9, position: [0.0, -0.1, 0.0]}
      - {start: 2.6, position: [0.6, -0.1, 0.2]}
  - name: right_hand
    shape: {point: true}
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 1.9, end: 2.6, position: [0.2, -0.32, 0.8]}
terrain:
  - {box: {center: [0.3, 0.0, -0.05], size: [1.6, 1.2, 0.1]}}      # floor, top face z = 0
  - {box: {center: [0.3, 0.0, 0.05], size: [0.3, 1.0, 0.1]}}       # stair 1: x 0.15-0.45, top face z = 0.1
  - {box: {center: [0.75, 0.0, 0.1], size: [0.6, 1.0, 0.2]}}       # stair 2: x 0.45-1.05, top face z = 0.2
  - {cylinder: {from: [-0.3, -0.34, 0.8], to: [1.05, -0.34, 0.8], radius: 0.02}}   # side rail, the hand on its +y side
