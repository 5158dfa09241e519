name: step-up-talos
description: >
  Talos steps up onto a 0.2 m platform (from x = 0.2 m), left foot first, with
  the right hand on the side of a rail (radius 0.02 m, axis at y = -0.45 m,
  0.95 m high; at most 40 N, within the friction cone) from 0.4 s until the
  right foot is up. The CoM stands at 0.80 m and rises by the step while the
  rear foot swings up. Executable by `baloco execute` with both methods; a
  grasp of the rail (grasp: true, pulling allowed) plans with aqp (executable)
  but fppsca's first subproblem is infeasible (docs/robot.md). The balance
  margin is 0.3 (the default 0.15 left the centre of pressure 9 mm from the
  stance sole's inner edge through the 1.4 s single supports, too little for
  the whole body in simulation: docs/robot.md, "Simulation").
robot:
  model: talos
  mass: 90.272192
timing:
  dt: 0.1
  duration: 5.6
com:
  initial_position: [0.0, 0.0, 0.8]
  final_position: [0.35, 0.0, 1.0]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0, position: [0, 0.0, 0.8]}
    - {t: 0.8, position: [0.0, 0.0, 0.8]}
    - {t: 2.2, position: [0.175, 0.0, 0.82]}
    - {t: 3.2, position: [0.175, 0.0, 0.82]}
    - {t: 4.6, position: [0.35, 0.0, 1.0]}
    - {t: 5.6, position: [0.35, 0.0, 1.0]}
terrain:
  - {box: {center: [-0.4, 0.0, -0.05], size: [1.2, 1.6, 0.1]}}
  - {box: {center: [0.5, 0.0, 0.1], size: [0.6, 1.6, 0.2]}}
  - {cylinder: {from: [-0.5, -0.45, 0.95], to: [1.0, -0.45, 0.95], radius: 0.02}}
contacts:
  - name: left_foot
    shape: {rectangle: [0.2, 0.12]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.8, position: [0.0, 0.085, 0.0]}
      - {start: 2.2, position: [0.35, 0.085, 0.2]}
  - name: right_foot
    shape: {rectangle: [0.2, 0.12]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 3.2, position: [0.0, -0.085, 0.0]}
      - {start: 4.6, position: [0.35, -0.085, 0.2]}
  - name: right_hand
    shape: {point: true}
    max_force: 40.0
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 0.4, end: 4.6, position: [0.2, -0.43, 0.95]}
balance:
  margin: {cop: 0.3, friction_angle: 0.05}
