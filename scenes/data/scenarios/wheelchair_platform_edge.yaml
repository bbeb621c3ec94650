# A wheelchair driven straight at a platform edge: without the advisor it falls.
name: wheelchair_platform_edge
scene: platform_edge
walker:
  type: wheelchair
  start: start
  waypoints: [[7.0, 0, -0.9]]
  speed: 0.5
  camera_height: 1.0
  camera_pitch_deg: 50
sensors:
  camera: kinect1
  noise: kinect1
duration: 12
seed: 1
