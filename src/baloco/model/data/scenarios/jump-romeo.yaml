name: jump-romeo
description: >
  The paper's jump-step (Section 3.3, scenario 3) fitted to Romeo: the left
  foot lifts at 0.8 s, the robot pushes off the right foot at 2.5 s, flies for
  0.1 s, lands on the left foot 0.15 m ahead at 2.6 s and puts the right foot
  down at 4.2 s. The CoM stands at 0.67 m, within 0.70 m (Romeo's upright leg
  reach) of the centre of every foot in contact; each sole is the 0.08 x 0.05 m
  rectangle under the ankle that the ankles' 25.8 N m hold under the whole
  weight (as in walk-romeo). A longer flight needs a deeper crouch before the
  push-off than the ankles' 30 degrees of dorsiflexion allow with an upright
  trunk. fppsca tracks the straight reference with weight 100. Not executable
  by `baloco execute`: the push-off and landing ask the knees for more than
  their 38.2 N m, the legs for more than their speed limits, and the flight
  for an angular momentum change no contact supplies (docs/robot.md).
robot:
  model: romeo
  mass: 40.52937
  contact_frames:
    left_foot: {frame: l_sole, offset: [0.0, 0.0, 0.0]}
    right_foot: {frame: r_sole, offset: [0.0, 0.0, 0.0]}
timing:
  dt: 0.1
  duration: 5.5
com:
  initial_position: [0.0, 0.0, 0.67]
  final_position: [0.225, 0.0, 0.67]
  max_acceleration: 10.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.67]}
    - {t: 5.5, position: [0.225, 0.0, 0.67]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.08, 0.05]}
    friction: 0.8
    reach: 0.70
    phases:
      - {start: 0.0, end: 0.8, position: [0.0, 0.1, 0.0]}
      - {start: 2.6, position: [0.15, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.08, 0.05]}
    friction: 0.8
    reach: 0.70
    phases:
      - {start: 0.0, end: 2.5, position: [0.0, -0.1, 0.0]}
      - {start: 4.2, position: [0.3, -0.1, 0.0]}
weights:
  tracking: 100
