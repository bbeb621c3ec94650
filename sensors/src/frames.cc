#include "wayfind/sensors/frames.h"

#include <cmath>
#include <sstream>

namespace wayfind::sensors {

Intrinsics Intrinsics::FromFov(int width, int height, double hfov_deg, double vfov_deg) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  k.fy = 0.5 * height / std::tan(0.5 * vfov_deg * M_PI / 180.0);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Intrinsics Intrinsics::KinectV1() { return Intrinsics{640, 480, 576.0, 576.0, 319.5, 239.5}; }
Intrinsics Intrinsics::KinectV2() { return FromFov(512, 424, 70.6, 60.0); }

std::string Intrinsics::Validate() const {
  std::ostringstream err;
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
    err << "image size " << width << "x" << height << " out of range (1..8192)";
  } else if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    err << "focal lengths must be positive (fx " << fx << ", fy " << fy << ")";
  } else if (!std::isfinite(cx) || !std::isfinite(cy)) {
    err << "principal point must be finite";
  }
  return err.str();
}

Eigen::Vector2d TiltFromAccel(const Eigen::Vector3d& a) {
  return {std::atan2(a.y(), a.z()), std::atan2(-a.x(), std::hypot(a.y(), a.z()))};
}

Eigen::Matrix3d RotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Matrix3d OpticalFromBody() {
  Eigen::Matrix3d R_BC;
  R_BC << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return R_BC;
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

}  // namespace wayfind::sensors
