name: kiosk
description: a hall built from an OBJ mesh (floor, walls, a kiosk and a bench) with classes by material
elements:
  - type: mesh
    file: meshes/kiosk_hall.obj
    class: obstacle
    materials:
      hall_floor: floor
      hall_wall: wall
      kiosk: obstacle
      bench: obstacle
poses:
  start: {position: [0.5, 0, 0], yaw_deg: 0}
  goal: {position: [7, 0, 0], yaw_deg: 0}
