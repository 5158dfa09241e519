name: jump-romeo
description: >
  The paper's jump-step (Section 3.3, scenario 3) fitted to Romeo: the left
  foot lifts at 0.6 s, the robot pushes off the right foot at 2.0 s, flies for
  0.1 s, lands on the left foot 0.2 m ahead at 2.1 s and puts the right foot
  down at 3.6 s. The CoM stands at Romeo's half-sitting height (0.665 m) and
  stays within 0.70 m (Romeo's upright leg reach) of the centre of every foot
  in contact. A longer flight needs a deeper crouch before the push-off than
  the ankles' 30 degrees of dorsiflexion allow with an upright trunk (0.4 s,
  as in the paper, asks for a 2 m/s push-off). fppsca tracks the straight
  reference with weight 100, so that it does not crouch either. Executable
  upright by `baloco execute`; see docs/robot.md.
robot:
  model: romeo
  mass: 40.52937
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.0, 0.0, 0.665]
  final_position: [0.3, 0.0, 0.665]
  max_acceleration: 10.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.665]}
    - {t: 4.5, position: [0.3, 0.0, 0.665]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    reach: 0.70
    phases:
      - {start: 0.0, end: 0.6, position: [0.0, 0.1, 0.0]}
      - {start: 2.1, position: [0.2, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    reach: 0.70
    phases:
      - {start: 0.0, end: 2.0, position: [0.0, -0.1, 0.0]}
      - {start: 3.6, position: [0.4, -0.1, 0.0]}
weights:
  tracking: 100
