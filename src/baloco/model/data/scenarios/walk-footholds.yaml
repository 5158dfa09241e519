# walk-footholds (docs/mpc.md, Foothold adaptation), as baloco.model.with_foothold_regions(walk, 1.6) writes it
"name": "walk-footholds"
"description": "The walk (paper Section 3.3, scenario 1) with its next footholds, the foot phases that start after 1.6 s (right foot at 2.6 s, left foot at 3.9 s), in 30 x 20 cm regions centred on their positions (region_margin 0): the foothold-adaptation variant of the push map (docs/mpc.md, Foothold adaptation)."
"robot":
  "mass": 36.66
  "gravity": [0.0, 0.0, -9.81]
"timing":
  "dt": 0.1
  "duration": 4.5
"com":
  "initial_position": [0.14, 0.0, 0.6]
  "initial_velocity": [0.0, 0.0, 0.0]
  "initial_acceleration": [0.0, 0.0, 0.0]
  "final_position": [0.85, 0.0, 0.6]
  "max_acceleration": 5.0
"weights":
  "tracking": 1.0
  "jerk": 0.0001
  "slack": 10000.0
"contacts":
  - "name": "left_foot"
    "shape":
      "rectangle": [0.283, 0.1045]
    "normal": [0.0, 0.0, 1.0]
    "friction": 0.8
    "phases":
      - "start": 0.0
        "end": 0.6
        "position": [0.14, 0.1, 0.0]
        "yaw": 0.0
      - "start": 1.3
        "end": 3.2
        "position": [0.495, 0.1, 0.0]
        "yaw": 0.0
      - "start": 3.9
        "region": [[1.0, 0.2, 0.0], [0.7, 0.2, 0.0], [0.7, 0.0, 0.0], [1.0, 0.0, 0.0]]
        "region_margin": 0.0
        "yaw": 0.0
  - "name": "right_foot"
    "shape":
      "rectangle": [0.283, 0.1045]
    "normal": [0.0, 0.0, 1.0]
    "friction": 0.8
    "phases":
      - "start": 0.0
        "end": 1.9
        "position": [0.14, -0.1, 0.0]
        "yaw": 0.0
      - "start": 2.6
        "region": [[1.0, 0.0, 0.0], [0.7, 0.0, 0.0], [0.7, -0.2, 0.0], [1.0, -0.2, 0.0]]
        "region_margin": 0.0
        "yaw": 0.0
