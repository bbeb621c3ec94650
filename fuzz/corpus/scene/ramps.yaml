name: ramps
description: corridor with a 1:12 ramp up, a landing, then a 1:8 ramp down
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 4
    width: 1.8
    height: 2.6
    ceiling: false
  # 1:12 up: rise 0.25 m over 3 m, then a 1.5 m landing at the top
  - type: ramp
    position: [4, 0, 0]
    width: 1.8
    rise: 0.25
    run: 3.0
    direction: up
    landing: 1.5
  - type: corridor          # walls beside the up ramp and the landing
    position: [4, 0, 0]
    length: 4.5
    width: 1.8
    height: 2.85
    floor: false
    ceiling: false
  # 1:8 down from the landing: ADA allows 1:8 only for rises up to 75 mm
  - type: ramp
    position: [8.5, 0, 0.25]
    width: 1.8
    rise: 0.075
    run: 0.6
    direction: down
    landing: 0
  - type: corridor
    position: [8.5, 0, 0.175]
    length: 0.6
    width: 1.8
    height: 2.6
    floor: false
    ceiling: false
  - type: corridor
    position: [9.1, 0, 0.175]
    length: 3.5
    width: 1.8
    height: 2.6
    ceiling: false
    closed_end: true
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [12, 0, 0.175], yaw_deg: 0}
