name: jump-romeo
description: >
  The paper's jump-step (Section 3.3, scenario 3) fitted to Romeo: the left
  foot lifts at 0.6 s, the robot pushes off the right foot at 2.0 s, flies for
  0.2 s (the paper's 0.4 s flight needs a push-off of 2 m/s, which Romeo's
  legs cannot give with an upright trunk), lands on the left foot 0.2 m ahead
  at 2.2 s and puts the right foot down at 3.6 s. The CoM stays within 0.70 m
  (Romeo's upright leg reach) of the centre of every foot in contact. Executable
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
    - {t: 1.8, position: [0.12, 0.0, 0.665]}
    - {t: 2.0, position: [0.133, 0.0, 0.72]}
    - {t: 2.2, position: [0.147, 0.0, 0.69]}
    - {t: 2.4, position: [0.16, 0.0, 0.665]}
    - {t: 4.5, position: [0.3, 0.0, 0.665]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    reach: 0.70
    phases:
      - {start: 0.0, end: 0.6, position: [0.0, 0.1, 0.0]}
      - {start: 2.2, position: [0.2, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    reach: 0.70
    phases:
      - {start: 0.0, end: 2.0, position: [0.0, -0.1, 0.0]}
      - {start: 3.6, position: [0.4, -0.1, 0.0]}
