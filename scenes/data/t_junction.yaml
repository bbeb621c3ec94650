name: t_junction
description: corridor ending in a T-junction with branches left and right
elements:
  # main corridor along +x, 8 m, ends where the cross corridor begins
  - type: corridor
    position: [0, 0, 0]
    length: 8
    width: 2.0
    height: 2.6
    appearance:
      floor: {texture: speckle}
  # cross corridor along +y, 10 m long, centred on the main one, its far wall closed
  - type: floor
    position: [9, 0, 0]
    size: [2.0, 10.0, 0]
    appearance:
      floor: {texture: speckle}
  - type: wall
    position: [10, -5, 0]
    yaw_deg: 90
    length: 10
    height: 2.6
  - type: wall
    position: [8, 1, 0]
    yaw_deg: 90
    length: 4
    height: 2.6
  - type: wall
    position: [8, -5, 0]
    yaw_deg: 90
    length: 4
    height: 2.6
  # the branches end in walls 5 m either side (a floor ending in nothing reads as a drop)
  - type: wall
    position: [8, 5, 0]
    length: 2
    height: 2.6
  - type: wall
    position: [8, -5, 0]
    length: 2
    height: 2.6
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [9, 4, 0], yaw_deg: 90}
