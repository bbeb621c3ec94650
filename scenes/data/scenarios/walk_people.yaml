# Down a corridor while one person crosses 4 m ahead and another comes the other way.
name: walk_people
scene: people
walker:
  type: pedestrian
  start: start
  goal: goal
  speed: 1.0
  camera_height: 1.3
  camera_pitch_deg: 20
sensors:
  camera: kinect1
  noise: kinect1
duration: 14
seed: 1
