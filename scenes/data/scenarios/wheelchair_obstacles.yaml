name: wheelchair_obstacles
scene: obstacles
walker:
  type: wheelchair
  start: start
  goal: goal
  speed: 0.5
sensors:
  camera: kinect1
  noise: kinect1
duration: 22
seed: 1
