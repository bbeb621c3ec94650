name: people
description: corridor with two people walking, one crossing it and one coming the other way
elements:
  - type: corridor
    position: [0, 0, 0]
    length: 14
    width: 3.0
    height: 2.6
    closed_end: true
  - type: person            # crosses the corridor 4 m ahead, to and fro
    path: [[4.0, 1.2, 0], [4.0, -1.2, 0]]
    speed: 0.9
    appearance:
      obstacle: {color: [0.6, 0.25, 0.2], texture: stripes, texture_scale: 0.2}
  - type: person            # comes down the corridor on the walker's right and passes
    path: [[13.0, -0.9, 0], [1.0, -0.9, 0]]
    speed: 1.1
    start_s: 1.0
    mode: once
    height: 1.8
    radius: 0.24
    appearance:
      obstacle: {color: [0.2, 0.3, 0.6], texture: checker, texture_scale: 0.15}
poses:
  start: {position: [0.5, 0.3, 0], yaw_deg: 0}
  goal: {position: [12.5, 0.3, 0], yaw_deg: 0}
