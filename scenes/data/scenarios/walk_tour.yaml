# The default tour: corridor, obstacle, ramp up, stairs down, walked at 1.2 m/s.
name: walk_tour
scene: tour
walker:
  type: pedestrian
  start: start
  waypoints: [[2.2, -0.3, 0], [4.0, -0.3, 0], [6.0, 0, 0]]
  goal: goal
  speed: 1.2
  camera_height: 1.3
  camera_pitch_deg: 20
sensors:
  camera: kinect1
  noise: kinect1
duration: 14
seed: 1
