# method: fppsca
name: step-up-rail
description: >
  A step up onto a 0.2 m platform whose edge is at x = 0.3 m: the left foot
  steps up, then the right foot joins it, each swing with the right hand on a
  side rail (normal +y) 0.45 m to the right. The reference moves forward and
  rises from 0.6 m above the floor to 0.6 m above the platform. The terrain
  is the floor, the platform (x from 0.3 m) and the rail, rising 0.1 m per
  0.25 m, with the hand on its +y side.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 3.6
com:
  initial_position: [0.1, 0.0, 0.6]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.1, 0.0, 0.6]}
    - {t: 0.6, position: [0.1, 0.0, 0.6]}
    - {t: 1.8, position: [0.3, 0.0, 0.8]}
    - {t: 3.0, position: [0.5, 0.0, 0.8]}
    - {t: 3.6, position: [0.5, 0.0, 0.8]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.1, 0.1, 0.0]}
      - {start: 1.3, position: [0.5, 0.1, 0.2]}
  - name: right_foot
    shape: {rectangle: [0.283, 0.1045]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 2.1, position: [0.1, -0.1, 0.0]}
      - {start: 2.9, position: [0.5, -0.1, 0.2]}
  - name: right_hand
    shape: {point: true}
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 0.6, end: 1.3, position: [0.2, -0.45, 0.75]}
      - {start: 2.1, end: 2.9, position: [0.45, -0.45, 0.85]}
terrain:
  - {box: {center: [0.5, 0.0, -0.05], size: [2.0, 2.0, 0.1]}}      # floor, top face z = 0
  - {box: {center: [0.8, 0.0, 0.1], size: [1.0, 1.0, 0.2]}}        # platform: x 0.3-1.3, top face z = 0.2
  - {cylinder: {from: [-0.05, -0.47, 0.65], to: [0.95, -0.47, 1.05], radius: 0.02}}   # side rail
