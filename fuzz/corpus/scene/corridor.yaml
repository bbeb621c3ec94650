name: corridor
description: straight corridor, 12 m long, 2 m wide, tiled floor
seed: 1
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 12
    width: 2.0
    height: 2.6
    closed_end: true
    appearance:
      floor: {color: [0.6, 0.56, 0.5], texture: checker, texture_scale: 0.3}
      wall: {color: [0.82, 0.86, 0.9]}
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [11, 0, 0], yaw_deg: 0}
