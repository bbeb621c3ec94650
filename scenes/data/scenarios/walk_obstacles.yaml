# Past a box on the left, a person on the right, over a cable and past a 10 cm box.
name: walk_obstacles
scene: obstacles
walker:
  type: pedestrian
  start: start
  waypoints: [[2.2, -0.1, 0], [3.6, -0.1, 0], [4.4, 0.05, 0], [8.4, 0.05, 0], [9.6, -0.35, 0]]
  goal: goal
  speed: 1.2
  camera_height: 1.3
  camera_pitch_deg: 20
sensors:
  camera: kinect1
  noise: kinect1
duration: 10
seed: 1
