# method: aqp
name: side-step-wall
description: >
  One side-step to the left (+y) with the left hand pressed on a wall at
  x = 0.6 m (normal -x) while the left foot swings.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 3.0
com:
  initial_position: [0.0, 0.0, 0.6]
  final_position: [0.0, 0.15, 0.6]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.6]}
    - {t: 3.0, position: [0.0, 0.15, 0.6]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 1.0, position: [0.0, 0.1, 0.0]}
      - {start: 1.8, position: [0.0, 0.35, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, position: [0.0, -0.1, 0.0]}
  - name: left_hand
    shape: {point: true}
    normal: [-1.0, 0.0, 0.0]
    friction: 0.8
    phases:
      - {start: 0.8, end: 2.0, position: [0.6, 0.25, 0.9]}
