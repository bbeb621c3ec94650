# A wheelchair past a box, a person and a 10 cm box, over a 2 cm cable.
name: wheelchair_obstacles
scene: obstacles
walker:
  type: wheelchair
  start: start
  waypoints: [[2.2, -0.3, 0], [3.6, -0.3, 0], [4.4, 0.05, 0], [8.2, 0.05, 0], [9.6, -0.45, 0]]
  goal: goal
  speed: 0.5
sensors:
  camera: kinect1
  noise: kinect1
duration: 30
seed: 1
