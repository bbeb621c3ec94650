name: tour
description: the default tour - corridor, obstacle, ramp up, then stairs down
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 6
    width: 2.0
    height: 2.6
    ceiling: false
    appearance:
      floor: {texture: checker}
  - type: box
    position: [3.0, 0.55, 0]
    size: [0.5, 0.6, 0.8]
  - type: ramp
    position: [6, 0, 0]
    width: 2.0
    rise: 0.2
    run: 2.4
    direction: up
    landing: 2.0
  - type: corridor
    position: [6, 0, 0]
    length: 4.4
    width: 2.0
    height: 2.8
    floor: false
    ceiling: false
  - type: stairs
    position: [10.4, 0, 0.2]
    count: 5
    riser: 0.17
    tread: 0.29
    width: 2.0
    direction: down
    landing: 2.0
  - type: corridor
    position: [10.4, 0, -0.65]
    length: 3.16
    width: 2.0
    height: 3.45
    floor: false
    ceiling: false
    closed_end: true
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [13, 0, -0.65], yaw_deg: 0}
