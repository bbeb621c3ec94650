# A wheelchair past a box, a person and a 10 cm box, over a 2 cm cable.
name: wheelchair_obstacles
scene: obstacles
walker:
  type: wheelchair
  start: start
  # Clear of each obstacle by the advisor's lane (0.45 m either side of the chair's axis),
  # changing lanes at about 20 deg so the straight lane ahead never meets a wall.
  waypoints: [[2.0, -0.35, 0], [3.4, -0.35, 0], [5.0, 0.2, 0], [6.3, 0.2, 0], [7.8, -0.4, 0],
              [10.2, -0.4, 0]]
  # Short of the corridor's end wall (x = 11.9) by more than the chair stops from it: its
  # front 0.45 m ahead of the camera, the camera 0.3 m ahead of the body, 0.35 m margin.
  goal: {position: [10.6, -0.4, 0]}
  speed: 0.5
sensors:
  camera: kinect1
  noise: kinect1
duration: 30
seed: 1
