name: rough_patch
description: smooth path with a rough grass-like patch on its right
seed: 7
elements:
  - type: floor
    position: [5, 0.5, 0]
    size: [10, 1.4, 0]
    appearance:
      floor: {color: [0.55, 0.55, 0.55], texture: speckle}
  - type: rough
    position: [5, -1.0, 0]
    size: [10, 1.6, 0]
    roughness: 0.02
    cell: 0.1
  - type: wall               # the end of the path
    position: [10.05, -2.0, 0]
    yaw_deg: 90
    length: 4
    height: 2.0
poses:
  start: {position: [0.5, 0.5, 0], yaw_deg: 0}
  goal: {position: [9.5, 0.5, 0], yaw_deg: 0}
