# method: aqp
name: ramp-step
description: >
  A step of the right foot onto a 10 degree ramp (normal tilted about y,
  rising along +x), 0.3 m ahead and 4 cm higher.
robot:
  mass: 36.66
timing:
  dt: 0.1
  duration: 3.0
com:
  initial_position: [0.0, 0.0, 0.6]
  final_position: [0.15, 0.0, 0.62]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.6]}
    - {t: 3.0, position: [0.15, 0.0, 0.62]}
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
      - {start: 0.0, end: 1.0, position: [0.0, -0.1, 0.0]}
      - {start: 1.6, position: [0.3, -0.1, 0.04], normal: [-0.17364817766693033, 0.0, 0.984807753012208]}
