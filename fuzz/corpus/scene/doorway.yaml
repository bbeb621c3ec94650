name: doorway
description: corridor closed by a wall with an 815 mm doorway
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 8
    width: 2.0
    height: 2.6
    closed_end: true
  - type: doorway
    position: [4, 0, 0]
    span: 2.0
    clear_width: 0.815
    door_height: 2.03
    height: 2.6
    appearance:
      door: {color: [0.45, 0.3, 0.2]}
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [7, 0, 0], yaw_deg: 0}
