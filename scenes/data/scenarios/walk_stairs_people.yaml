# Down 5 steps behind a person walking down them.
name: walk_stairs_people
scene: stairs_people
walker:
  type: pedestrian
  start: start
  goal: goal
  speed: 1.2
  camera_height: 1.3
  camera_pitch_deg: 20
sensors:
  camera: kinect1
  noise: kinect1
  camera_rate_hz: 30
  imu_rate_hz: 100
duration: 10
seed: 1
