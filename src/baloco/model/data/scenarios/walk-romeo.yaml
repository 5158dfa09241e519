name: walk-romeo
description: >
  The paper's 3-step walk (Section 3.3, scenario 1) fitted to Romeo
  (example-robot-data's romeo_small.urdf) so that its motors can execute it:
  Romeo's mass, the CoM at 0.67 m (Romeo's upright range is about
  0.63-0.69 m, knees straighter than at 0.645), ankles at y = +-0.1, 0.15 m
  half steps, 1.5 s of single support and 0.8 s of double support. Each sole
  is the 0.08 x 0.05 m rectangle centred under the ankle (l_sole, r_sole)
  where the ankles' 25.8 N m hold the centre of pressure under the whole
  weight (0.04 m x 397 N = 16 N m), not the whole 0.283 x 0.1045 m foot,
  whose edge is 0.2 m ahead of the ankle. Executable by `baloco execute`
  (torques within the URDF's limits, with both methods); see docs/robot.md.
robot:
  model: romeo
  mass: 40.52937
  contact_frames:
    left_foot: {frame: l_sole, offset: [0.0, 0.0, 0.0]}
    right_foot: {frame: r_sole, offset: [0.0, 0.0, 0.0]}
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
    phases:
      - {start: 0.0, end: 3.1, position: [0.0, -0.1, 0.0]}
      - {start: 4.6, position: [0.3, -0.1, 0.0]}
