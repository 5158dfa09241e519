name: jump
description: >
  Paper Section 3.3, scenario 3: a jump-step. The left foot lifts at 0.6 s, the
  robot pushes off the right foot at 2.0 s, flies for 0.4 s, lands on the left
  foot at 2.4 s and puts the right foot down at 3.8 s. Values the paper leaves
  out are documented in docs/scenarios.md.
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
    phases:
      - {start: 0.0, end: 0.6, position: [0.14, 0.1, 0.0]}
      - {start: 2.4, position: [0.495, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 2.0, position: [0.14, -0.1, 0.0]}
      - {start: 3.8, position: [0.85, -0.1, 0.0]}
