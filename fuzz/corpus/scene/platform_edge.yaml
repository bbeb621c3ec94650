name: platform_edge
description: a platform whose floor ends in a 0.9 m drop, and a hole in the floor beside
elements:
  - type: dropoff
    kind: edge
    position: [5, 0, 0]
    width: 4
    length: 5
    drop: 0.9
    lower_length: 3
  - type: wall
    position: [0, 2.05, 0]
    length: 5
    height: 2.5
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [4.5, 0, 0], yaw_deg: 0}
