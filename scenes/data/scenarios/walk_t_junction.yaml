name: walk_t_junction
scene: t_junction
walker:
  type: pedestrian
  start: start
  waypoints: [[8.8, 0, 0]]
  goal: goal
  speed: 1.2
  camera_height: 1.3
  camera_pitch_deg: 20
sensors:
  camera: kinect1
  noise: kinect1
  camera_rate_hz: 30
  imu_rate_hz: 100
duration: 14
seed: 1
