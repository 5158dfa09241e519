# method: aqp
name: table-top
description: >
  Both hands on a table top 0.72 m high (normal +z), above the CoM at 0.6 m:
  a hand there can never push the CoM (its friction cone opens upwards, away
  from the CoM), so only the feet balance the 10 cm forward shift, and the
  hands are named in a warning.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 2.0
com:
  initial_position: [0.0, 0.0, 0.6]
  final_position: [0.05, 0.0, 0.6]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.6]}
    - {t: 2.0, position: [0.05, 0.0, 0.6]}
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
    normal: [0.0, 0.0, 1.0]
    friction: 0.8
    phases:
      - {start: 0.0, position: [0.3, 0.2, 0.72]}
  - name: right_hand
    shape: {point: true}
    normal: [0.0, 0.0, 1.0]
    friction: 0.8
    phases:
      - {start: 0.0, position: [0.3, -0.2, 0.72]}
