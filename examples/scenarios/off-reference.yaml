# method: fppsca
name: off-reference
description: >
  The fpp-walk contacts with the CoM starting away from the reference: 0.1 m
  to the left, 0.08 m behind, 0.7 m high and already moving sideways and down.
  The reference is the straight line at 0.6 m of fpp-walk.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.06, 0.1, 0.7]
  initial_velocity: [0.1, -0.2, -0.1]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.14, 0.0, 0.6]}
    - {t: 4.5, position: [0.85, 0.0, 0.6]}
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
