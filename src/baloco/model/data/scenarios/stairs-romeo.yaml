name: stairs-romeo
description: >
  The paper's stairs (Section 4.3, scenario 3) fitted to what Romeo's motors
  can do: two solid stairs of 0.03 m (the paper: 0.15 m) with 0.21 m treads,
  climbed step-to (the left foot up, the right foot joins it, on each stair),
  the trunk leaning 0.15 rad forward (robot.trunk_lean). Romeo's knee (38.2
  N m) binds when the rear foot leaves the lower stair: no static posture
  holds that lift-off upright from a stair of 0.04 m, nor at a 14 degree lean
  from one of 0.1 m (docs/robot.md, "stairs-romeo"). The feet are 0.14 m
  apart (ankles at y = +-0.07, the rear leg's reach shorter across); each sole
  is the 0.07 x 0.06 m rectangle from 0.01 m behind the ankle to 0.06 m ahead
  of it, so the heel of the foot on the upper stair overhangs its nose, and
  the rear foot's toe (0.197 m ahead of its ankle) stays behind the riser;
  `reach: 0.69` keeps the CoM where the rear leg still bends. The CoM
  reference (fppsca) stays 0.12 m behind the upper foot and 0.015 m higher
  in each double support across stairs until the rear foot lifts off (the
  CoM still moving forward, with the knee straighter), then moves over it
  and rises by the stair. Executable by `baloco execute` with both methods.
  The balance margin is 0.3 (the default 0.15 kept the centre of pressure
  on the margin, 0.85 of the sole's half-length and half-width, through the
  single supports: 0.94 of a sole at 0.9x its size, with no room left for
  the whole body in simulation: docs/robot.md, "Simulation").
robot:
  model: romeo
  mass: 40.52937
  trunk_lean: 0.15
  contact_frames:
    left_foot: {frame: l_sole, offset: [0.025, 0.0, 0.0]}
    right_foot: {frame: r_sole, offset: [0.025, 0.0, 0.0]}
timing:
  dt: 0.1
  duration: 12.4
com:
  initial_position: [0.025, 0.0, 0.67]
  final_position: [0.445, 0.0, 0.73]
  max_acceleration: 5.0
reference:
  waypoints:
    - {t: 0.0, position: [0.025, 0.0, 0.67]}
    - {t: 2.8, position: [0.025, 0.0, 0.67]}
    - {t: 3.4, position: [0.115, 0.0, 0.685]}
    - {t: 3.8, position: [0.115, 0.0, 0.685]}
    - {t: 4.2, position: [0.235, 0.0, 0.685]}
    - {t: 5.2, position: [0.235, 0.0, 0.7]}
    - {t: 8.6, position: [0.235, 0.0, 0.7]}
    - {t: 9.2, position: [0.325, 0.0, 0.715]}
    - {t: 9.6, position: [0.325, 0.0, 0.715]}
    - {t: 10.0, position: [0.445, 0.0, 0.715]}
    - {t: 11.0, position: [0.445, 0.0, 0.73]}
    - {t: 12.4, position: [0.445, 0.0, 0.73]}
contacts:
  - name: left_foot
    shape: {rectangle: [0.07, 0.06]}
    friction: 0.8
    reach: 0.69
    phases:
      - {start: 0.0, end: 0.8, position: [0.025, 0.07, 0.0]}
      - {start: 2.8, end: 6.6, position: [0.235, 0.07, 0.03]}
      - {start: 8.6, position: [0.445, 0.07, 0.06]}
  - name: right_foot
    shape: {rectangle: [0.07, 0.06]}
    friction: 0.8
    reach: 0.69
    phases:
      - {start: 0.0, end: 3.8, position: [0.025, -0.07, 0.0]}
      - {start: 5.8, end: 9.6, position: [0.235, -0.07, 0.03]}
      - {start: 11.6, position: [0.445, -0.07, 0.06]}
terrain:
  - {box: {center: [0.3, 0.0, -0.05], size: [1.6, 1.2, 0.1]}}       # floor, top face z = 0
  - {box: {center: [0.304, 0.0, 0.015], size: [0.21, 1.0, 0.03]}}   # stair 1: x 0.199-0.409, top face z = 0.03
  - {box: {center: [0.709, 0.0, 0.03], size: [0.6, 1.0, 0.06]}}     # stair 2: x 0.409-1.009, top face z = 0.06
balance:
  margin: {cop: 0.3, friction_angle: 0.05}
