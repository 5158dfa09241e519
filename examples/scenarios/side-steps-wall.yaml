# method: aqp
name: side-steps-wall
description: >
  Three side-steps to the left (+y) facing a wall 0.45 m ahead, with the right
  hand pressed on the wall (normal -x) during each single support. The
  reference slides sideways at 0.6 m height; the CoM starts at rest 0.7 m high.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.0, 0.0, 0.7]
  final_position: [0.0, 0.4, 0.6]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.6]}
    - {t: 4.5, position: [0.0, 0.4, 0.6]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.0, 0.1, 0.0]}
      - {start: 1.2, end: 2.6, position: [0.0, 0.3, 0.0]}
      - {start: 3.2, position: [0.0, 0.5, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 1.9, position: [0.0, -0.1, 0.0]}
      - {start: 2.0, end: 3.8, position: [0.0, 0.1, 0.0]}
      - {start: 4.0, position: [0.0, 0.3, 0.0]}
  - name: right_hand
    shape: {point: true}
    normal: [-1.0, 0.0, 0.0]
    friction: 0.8
    phases:
      - {start: 0.6, end: 1.2, position: [0.45, -0.05, 0.7]}
      - {start: 1.9, end: 2.0, position: [0.45, 0.1, 0.7]}
      - {start: 2.6, end: 3.2, position: [0.45, 0.25, 0.7]}
      - {start: 3.8, end: 4.0, position: [0.45, 0.35, 0.7]}
