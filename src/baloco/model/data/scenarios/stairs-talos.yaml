name: stairs-talos
description: >
  Talos up two stairs of 0.10 m (stair 1 from x = 0.15 to 0.45 m, stair 2 from
  0.45 to 0.9 m), one foot per stair, the right hand on the side of a rail
  (radius 0.02 m, axis at y = -0.45 m, 0.9 m high) from the right foot's
  lift-off until 0.2 s after its touchdown (a release in the touchdown's
  sample swings the arms), pressing at most 20 N. The reference rises 0.02 m in the double support with the feet on
  different levels (where the rear leg limits it) and by the stair while the
  rear foot swings up; the last step takes 1.2 s. Executable by `baloco
  execute` with both methods; the paper's 0.15 m stairs are not (aqp's plan,
  which starts from the straight line, is too high for the rear leg in the
  first double support: the IK raises the arms and arm_left_2_joint needs
  1.42x its 22.3 N m; docs/robot.md). The balance margin is 0.3 (with the
  default 0.15 Talos fell in simulation on soles at 0.9x, in the 1.2 s single
  support on the upper stair: docs/robot.md, "Simulation").
robot:
  model: talos
  mass: 90.272192
timing:
  dt: 0.1
  duration: 6.0
com:
  initial_position: [0.0, 0.0, 0.82]
  final_position: [0.6, 0.0, 1.02]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0, position: [0.0, 0.0, 0.82]}
    - {t: 0.6, position: [0.06, 0.0, 0.82]}
    - {t: 1.5, position: [0.15, 0.0, 0.84]}
    - {t: 2.3, position: [0.23, 0.0, 0.84]}
    - {t: 3.2, position: [0.32, 0.0, 0.94]}
    - {t: 4.0, position: [0.4, 0.0, 0.94]}
    - {t: 5.2, position: [0.52, 0.0, 1.02]}
    - {t: 6.0, position: [0.6, 0.0, 1.02]}
terrain:
  - {box: {center: [-0.5, 0.0, -0.05], size: [1.3, 1.6, 0.1]}}
  - {box: {center: [0.3, 0.0, 0.05], size: [0.3, 1.6, 0.1]}}
  - {box: {center: [0.675, 0.0, 0.1], size: [0.45, 1.6, 0.2]}}
  - {cylinder: {from: [-0.5, -0.45, 0.9], to: [1.0, -0.45, 0.9], radius: 0.02}}
contacts:
  - name: left_foot
    shape: {rectangle: [0.2, 0.12]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.6, position: [0.0, 0.085, 0.0]}
      - {start: 1.5, end: 4.0, position: [0.3, 0.085, 0.1]}
      - {start: 5.2, position: [0.6, 0.085, 0.2]}
  - name: right_foot
    shape: {rectangle: [0.2, 0.12]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 2.3, position: [0.0, -0.085, 0.0]}
      - {start: 3.2, position: [0.6, -0.085, 0.2]}
  - name: right_hand
    shape: {point: true}
    max_force: 20.0
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 2.3, end: 3.4, position: [0.45, -0.43, 0.9]}
balance:
  margin: {cop: 0.3, friction_angle: 0.05}
