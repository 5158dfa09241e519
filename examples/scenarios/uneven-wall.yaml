# method: fppsca
name: uneven-wall
description: >
  A walk with the left foot on a 0.12 m ledge and the right foot on the floor
  (feet at different heights in every double support), the right hand on a
  wall (normal +y) during the right foot's swing. The reference moves forward
  at 0.66 m, 0.6 m above the mean foot height.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 4.5
com:
  initial_position: [0.14, 0.0, 0.66]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.14, 0.0, 0.66]}
    - {t: 4.5, position: [0.85, 0.0, 0.66]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.14, 0.1, 0.12]}
      - {start: 1.3, end: 3.2, position: [0.495, 0.1, 0.12]}
      - {start: 3.9, position: [0.85, 0.1, 0.12]}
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
      - {start: 1.9, end: 2.6, position: [0.55, -0.45, 0.65]}
