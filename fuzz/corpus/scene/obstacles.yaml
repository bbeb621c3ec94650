name: obstacles
description: corridor with a box, a standing person, a 2 cm cable and a 10 cm box
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 12
    width: 2.4
    height: 2.6
    closed_end: true
  - type: box
    position: [3.0, 0.5, 0]
    size: [0.5, 0.6, 0.8]
  - type: cylinder          # a person (2.3 m past the box: room for a wheelchair's lane change)
    position: [5.6, -0.6, 0]
    radius: 0.25
    height: 1.75
    appearance:
      obstacle: {color: [0.2, 0.3, 0.6], texture: stripes, texture_scale: 0.2}
  - type: bump              # a cable across the corridor
    shape: cable
    position: [7.0, 0, 0]
    length: 2.4
    height: 0.02
  - type: box               # 10 cm box: an obstacle, not a bump
    position: [9.0, 0.3, 0]
    size: [0.3, 0.3, 0.1]
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [11, 0, 0], yaw_deg: 0}
