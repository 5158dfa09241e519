# stepping stones (docs/scenarios.md), as baloco.model.stepping_stones_data() writes it
"name": "stepping-stones"
"description": "A walk over 20 x 20 cm stepping stones 0.8 m apart (regions): four steps with small 0.12 x 0.08 m feet and legs of 0.75 m reach. With the feet at the stones' centres the steps are too long to balance; inside the regions aqp finds footholds that work (docs/aqp.md, Optimised contact positions)."
"robot":
  "mass": 36.66
"timing":
  "dt": 0.1
  "duration": 5.8
"com":
  "initial_position": [0.0, 0.0, 0.6]
  "final_position": [2.4, 0.0, 0.6]
  "max_acceleration": 5.0
"contacts":
  - "name": "left_foot"
    "shape":
      "rectangle": [0.12, 0.08]
    "friction": 0.8
    "reach": 0.75
    "phases":
      - "start": 0.0
        "end": 1.9
        "position": [0.0, 0.1, 0.0]
      - "start": 2.6
        "end": 4.5
        "region": [[1.7000000000000002, 0.2, 0.0], [1.5, 0.2, 0.0], [1.5, 0.0, 0.0], [1.7000000000000002, 0.0, 0.0]]
      - "start": 5.2
        "region": [[2.5, 0.2, 0.0], [2.3, 0.2, 0.0], [2.3, 0.0, 0.0], [2.5, 0.0, 0.0]]
  - "name": "right_foot"
    "shape":
      "rectangle": [0.12, 0.08]
    "friction": 0.8
    "reach": 0.75
    "phases":
      - "start": 0.0
        "end": 0.6
        "position": [0.0, -0.1, 0.0]
      - "start": 1.3
        "end": 3.2
        "region": [[0.9, 0.0, 0.0], [0.7000000000000001, 0.0, 0.0], [0.7000000000000001, -0.2, 0.0], [0.9, -0.2, 0.0]]
      - "start": 3.9
        "region": [[2.5, 0.0, 0.0], [2.3, 0.0, 0.0], [2.3, -0.2, 0.0], [2.5, -0.2, 0.0]]
