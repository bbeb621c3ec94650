name: corridor_lino
description: >-
  14 m corridor with a speckled linoleum floor and walls of nearly the floor's colour, the hard
  case for colour floor expansion (NAVI II-B)
seed: 3
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 14
    width: 2.2
    height: 2.7
    closed_end: true
    appearance:
      floor: {color: [0.62, 0.6, 0.56], texture: speckle, texture_scale: 0.05}
      wall: {color: [0.68, 0.66, 0.62]}
      ceiling: {color: [0.9, 0.9, 0.9]}
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [13, 0, 0], yaw_deg: 0}
