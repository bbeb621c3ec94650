name: stairs_people
description: 5 steps down (17 cm risers, 29 cm treads) with a person walking down them ahead
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 4
    width: 1.6
    height: 2.6
    ceiling: false
  - type: stairs
    position: [4, 0, 0]
    count: 5
    riser: 0.17
    tread: 0.29
    width: 1.6
    direction: down
    landing: 2.0
  - type: corridor
    position: [4, 0, -0.85]
    length: 3.16
    width: 1.6
    height: 3.45
    floor: false
    ceiling: false
    closed_end: true
  - type: person            # walks down the stairs ahead of the walker, then aside
    path: [[2.4, 0.3, 0], [4.0, 0.3, 0], [5.45, 0.3, -0.85], [6.9, 0.45, -0.85]]
    speed: 0.9
    mode: once
    appearance:
      obstacle: {color: [0.3, 0.5, 0.3], texture: stripes, texture_scale: 0.2}
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [6.5, 0, -0.85], yaw_deg: 0}
