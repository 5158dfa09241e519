name: walk-hand
description: >
  Paper Section 3.3, scenario 2: the 3-step walk with the right hand on a wall
  at 0.6 m height during step 2, while the right foot swings. Values the paper
  leaves out are documented in docs/scenarios.md.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.14, 0.0, 0.6]
  final_position: [0.85, 0.0, 0.6]
  max_acceleration: 5.0
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.14, 0.1, 0.0]}
      - {start: 1.3, end: 3.2, position: [0.495, 0.1, 0.0]}
      - {start: 3.9, position: [0.85, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 1.9, position: [0.14, -0.1, 0.0]}
      - {start: 2.6, position: [0.85, -0.1, 0.0]}
  - name: right_hand
    shape: {point: true}
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 1.9, end: 2.6, position: [0.55, -0.45, 0.6]}
