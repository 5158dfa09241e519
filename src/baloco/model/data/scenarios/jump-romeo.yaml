name: jump-romeo
description: >
  A jump fitted to Romeo: a hop in place on both feet. Romeo stands with the
  CoM at 0.61 m, pushes off both feet at 2.0 s, flies for 0.05 s (one sample
  without contacts) and lands on both feet where it took off at 2.05 s. The
  samples are 0.05 s apart, so that the flight's finite differences ask the
  CoM for 0.25 m/s at take-off and landing (0.49 m/s at 0.1 s); each sole is
  the 0.08 x 0.05 m rectangle under the ankle (as in walk-romeo); both legs
  share the push-off and the landing, which one of Romeo's knees (38.2 N m)
  cannot take alone. fppsca tracks the CoM height with weight 100 and a jerk
  weight of 1e-6: at the default 1e-4 the jerk of the flight sample dominates
  its objective and it decelerates before the take-off, rising faster than the
  legs follow. Executable by `baloco execute` with both methods: in flight the
  whole body moves as one rigid body and keeps its momentum (docs/robot.md).
robot:
  model: romeo
  mass: 40.52937
  contact_frames:
    left_foot: {frame: l_sole, offset: [0.0, 0.0, 0.0]}
    right_foot: {frame: r_sole, offset: [0.0, 0.0, 0.0]}
timing:
  dt: 0.05
  duration: 4.0
com:
  initial_position: [0.0, 0.0, 0.61]
  final_position: [0.0, 0.0, 0.61]
  max_acceleration: 10.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.61]}
    - {t: 4.0, position: [0.0, 0.0, 0.61]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.08, 0.05]}
    friction: 0.8
    reach: 0.70
    phases:
      - {start: 0.0, end: 2.0, position: [0.0, 0.1, 0.0]}
      - {start: 2.05, position: [0.0, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.08, 0.05]}
    friction: 0.8
    reach: 0.70
    phases:
      - {start: 0.0, end: 2.0, position: [0.0, -0.1, 0.0]}
      - {start: 2.05, position: [0.0, -0.1, 0.0]}
weights:
  tracking: 100
  jerk: 1e-6
