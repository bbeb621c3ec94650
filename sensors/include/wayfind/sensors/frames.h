// Frame types shared by the simulator, real sensors and the perception stack.
//
// Frames and units follow ROS REP-103:
//   - camera optical frame C: z forward, x right, y down; metres.
//   - world frame W: x forward, y left, z up; metres.
//   - IMU/body frame S (attitude sensor): x forward, y left, z up; angles in radians.
// Depth is the z coordinate in the optical frame (not the range along the ray), stored as
// uint16 millimetres with 0 = no reading, as OpenNI2 delivers it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace wayfind::sensors {

/// Time in nanoseconds since the start of a session (simulated or real clock).
using TimestampNs = int64_t;

/// Intrinsics of a camera, in pixels. Pixel (u, v) has its centre at integer coordinates.
/// A pinhole unless a lens distortion is given.
struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  // Brown-Conrady lens distortion in OpenCV's convention, on normalised coordinates
  // x = X / Z, y = Y / Z in the optical frame: r^2 = x^2 + y^2,
  //   xd = x (1 + k1 r^2 + k2 r^4) + 2 p1 x y + p2 (r^2 + 2 x^2),
  //   yd = y (1 + k1 r^2 + k2 r^4) + p1 (r^2 + 2 y^2) + 2 p2 x y,
  // and pixel u = fx xd + cx, v = fy yd + cy. All zero: a pinhole.
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0;

  bool distorted() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0; }
  bool operator==(const Intrinsics&) const = default;
  /// Normalised pinhole coordinates to distorted ones.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy) const;
  /// The inverse of Distort, by fixed-point iteration (as OpenCV's undistortPoints); within
  /// 1e-9 inside the image for any distortion Validate accepts.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& xy_d) const;
  /// The ray of pixel (u, v) in the optical frame, z = 1 (undistorted).
  Eigen::Vector2d PixelRay(double u, double v) const;

  /// Kinect v1 IR (depth) camera: 640x480, fx = fy = 576 (square pixels, as the real IR
  /// camera calibrates: 575.9 / 576.4 in ../shared/data/real/cape_tunnel; 58 x 45 deg).
  static Intrinsics KinectV1();
  /// Kinect v2 depth: 512x424, 70.6 x 60 deg.
  static Intrinsics KinectV2();
  /// From image size and full horizontal / vertical fields of view in degrees.
  static Intrinsics FromFov(int width, int height, double hfov_deg, double vfov_deg);
  /// Empty string when valid, otherwise the reason.
  std::string Validate() const;
};

/// Depth image: row-major uint16 millimetres, 0 = no reading. Optical frame z.
struct DepthImage {
  int width = 0;
  int height = 0;
  std::vector<uint16_t> mm;
  void Resize(int w, int h) {
    width = w;
    height = h;
    mm.assign(static_cast<size_t>(w) * h, 0);
  }
  uint16_t at(int u, int v) const { return mm[static_cast<size_t>(v) * width + u]; }
  uint16_t& at(int u, int v) { return mm[static_cast<size_t>(v) * width + u]; }
  bool empty() const { return mm.empty(); }
};

/// Colour image: row-major interleaved RGB, 8 bits per channel.
struct ColorImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;
  void Resize(int w, int h) {
    width = w;
    height = h;
    rgb.assign(static_cast<size_t>(w) * h * 3, 0);
  }
  bool empty() const { return rgb.empty(); }
};

/// One RGB-D frame. Colour, when present, is registered to depth (same pixel grid).
/// An RGB888 image of w x h (rows `stride` bytes apart) onto an out_w x out_h grid, nearest
/// pixel: colour on the depth grid when the sizes differ.
void ResampleRgbNearest(const uint8_t* rgb, int w, int h, size_t stride, int out_w, int out_h,
                        ColorImage& out);

struct RgbdFrame {
  TimestampNs stamp_ns = 0;
  uint64_t sequence = 0;
  Intrinsics intrinsics;
  DepthImage depth;
  ColorImage color;  // may be empty
};

/// One sample of an attitude/IMU sensor, in its body frame S (x forward, y left, z up).
struct ImuSample {
  TimestampNs stamp_ns = 0;
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force, gravity included
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();  // angular rate
  /// Attitude as roll, pitch, yaw in radians (Z-Y-X order: R = Rz(yaw) Ry(pitch) Rx(roll)),
  /// when the sensor reports it (the JY-901 does; a bare IMU does not).
  std::optional<Eigen::Vector3d> rpy_rad;
};

/// Roll and pitch of the body from a static accelerometer reading (reference.md):
/// roll = atan2(ay, az), pitch = atan2(-ax, sqrt(ay^2 + az^2)).
Eigen::Vector2d TiltFromAccel(const Eigen::Vector3d& accel_mps2);

/// R_WS from roll, pitch, yaw (Z-Y-X).
Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw);
/// Inverse of RotationFromRpy; pitch in [-pi/2, pi/2].
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R);
/// Camera body frame B (x forward, y left, z up) to optical frame C (z forward, x right,
/// y down): R_BC.
Eigen::Matrix3d OpticalFromBody();

}  // namespace wayfind::sensors
