# depth/ and rgb/ intrinsics (pixels); depth PNG value / 5000 = z in metres
model: /tmp/lens.yaml
noise: kinect1
width: 640
height: 480
fx: 576
fy: 576
cx: 319.5
cy: 239.5
k1: -0.28
k2: 0.09
p1: 0.0012
p2: -0.0008
depth_scale: 5000
rate_hz: 30
