name: walk-hand-romeo
description: >
  The paper's walk with the right hand on a wall (Section 3.3, scenario 2)
  fitted to Romeo: the walk of walk-romeo (soles under the ankles, 0.15 m
  half steps, 1.5 s single supports, CoM at 0.67 m), and the right hand on a
  wall at y = -0.32 m (facing +y), 0.7 m high, during the right foot's swing,
  a point within the arm's reach of the shoulder (the paper's y = -0.45 is
  0.50-0.52 m from it, beyond the arm's 0.478 m). The hand presses at most
  8 N: Romeo's wrist (RWristYaw 0.86 N m, 0.095 m from the gripper) holds
  about that much. Both plans are executable by `baloco execute`, each
  pressing the hand at its 8 N (aqp's by its released CoM step, docs/aqp.md);
  uncapped, the plans leaned on the wrist beyond its limit (docs/robot.md).
  The right foot's reach (0.69 m) keeps aqp's CoM within what the swing
  leg reaches before its touchdown, and the centre of pressure stays 20 %
  inside the soles (the default 15 % left no room for the legs' angular
  momentum at the touchdown): so the plans' own forces, spread over the
  soles, supply the whole body's base wrench (docs/robot.md).
robot:
  model: romeo
  mass: 40.52937
  contact_frames:
    left_foot: {frame: l_sole, offset: [0.0, 0.0, 0.0]}
    right_foot: {frame: r_sole, offset: [0.0, 0.0, 0.0]}
balance:
  margin: {cop: 0.2, friction_angle: 0.05}
timing:
  dt: 0.1
  duration: 7.7
com:
  initial_position: [0.0, 0.0, 0.67]
  final_position: [0.3, 0.0, 0.67]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.0, 0.0, 0.67]}
    - {t: 7.7, position: [0.3, 0.0, 0.67]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.08, 0.05]}
    friction: 0.8
    phases:
      - {start: 0.0, end: 0.8, position: [0.0, 0.1, 0.0]}
      - {start: 2.3, end: 5.4, position: [0.15, 0.1, 0.0]}
      - {start: 6.9, position: [0.3, 0.1, 0.0]}
  - name: right_foot
    shape: {rectangle: [0.08, 0.05]}
    friction: 0.8
    reach: 0.69
    phases:
      - {start: 0.0, end: 3.1, position: [0.0, -0.1, 0.0]}
      - {start: 4.6, position: [0.3, -0.1, 0.0]}
  - name: right_hand
    shape: {point: true}
    max_force: 8.0
    normal: [0.0, 1.0, 0.0]
    friction: 0.8
    phases:
      - {start: 3.1, end: 4.6, position: [0.3, -0.32, 0.7]}
