name: wheelchair_ramps
scene: ramps
walker:
  type: wheelchair
  start: start
  goal: goal
  speed: 0.5
sensors:
  camera: kinect1
  noise: kinect1
duration: 26
seed: 1
