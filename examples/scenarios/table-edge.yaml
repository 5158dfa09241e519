# method: aqp
name: table-edge
description: >
  Both feet on the floor, both hands pressing on the vertical face of a table
  0.35 m ahead (normal -x, 0.7 m high, 0.1 m either side of the CoM's path:
  wider apart, at the final CoM they would leave their friction cones); the CoM
  moves 15 cm forward, past the toe edge at x = 0.1415 m, so the hands must
  carry part of the weight and the plan must end where it can be brought to rest.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 2.0
com:
  initial_position: [0.0, 0.0, 0.6]
  final_position: [0.15, 0.0, 0.6]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.6]}
    - {t: 2.0, position: [0.15, 0.0, 0.6]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, position: [0.0, 0.1, 0.0]}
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
      - {start: 0.0, position: [0.35, 0.1, 0.7]}
  - name: right_hand
    shape: {point: true}
    normal: [-1.0, 0.0, 0.0]
    friction: 0.8
    phases:
      - {start: 0.0, position: [0.35, -0.1, 0.7]}
