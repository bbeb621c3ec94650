#include "wayfind/sensors/frames.h"

#include <algorithm>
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
  } else if (!std::isfinite(k1) || !std::isfinite(k2) || !std::isfinite(p1) || !std::isfinite(p2)) {
    err << "distortion coefficients must be finite";
  } else if (std::abs(k1) > 2 || std::abs(k2) > 2 || std::abs(p1) > 0.1 || std::abs(p2) > 0.1) {
    err << "distortion out of range (|k1|, |k2| <= 2, |p1|, |p2| <= 0.1): k1 " << k1 << " k2 " << k2
        << " p1 " << p1 << " p2 " << p2;
  } else if (distorted()) {
    // The radial map r -> r (1 + k1 r^2 + k2 r^4) must rise out to beyond the image corners,
    // or two rays would land on one pixel and Undistort could not be unique.
    const double ru = std::max(std::abs(-0.5 - cx), std::abs(width - 0.5 - cx)) / fx;
    const double rv = std::max(std::abs(-0.5 - cy), std::abs(height - 0.5 - cy)) / fy;
    const double r_max = 1.5 * std::hypot(ru, rv);
    for (int i = 0; i <= 200; ++i) {
      const double r = r_max * i / 200, r2 = r * r;
      if (1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 < 0.2) {
        err << "distortion folds the image: the radial map stops rising at r = " << r
            << " (normalised), inside 1.5x the corner radius";
        break;
      }
    }
  }
  return err.str();
}

Eigen::Vector2d Intrinsics::Distort(const Eigen::Vector2d& p) const {
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * k2);
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d Intrinsics::Undistort(const Eigen::Vector2d& d) const {
  if (!distorted()) return d;
  Eigen::Vector2d p = d;
  for (int it = 0; it < 100; ++it) {
    const double x = p.x(), y = p.y(), r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * k2);
    const Eigen::Vector2d next((d.x() - 2 * p1 * x * y - p2 * (r2 + 2 * x * x)) / radial,
                               (d.y() - p1 * (r2 + 2 * y * y) - 2 * p2 * x * y) / radial);
    const double step = (next - p).squaredNorm();
    p = next;
    if (step < 1e-24) break;
  }
  return p;
}

Eigen::Vector2d Intrinsics::PixelRay(double u, double v) const {
  return Undistort({(u - cx) / fx, (v - cy) / fy});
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

void ResampleRgbNearest(const uint8_t* rgb, int w, int h, size_t stride, int out_w, int out_h,
                        ColorImage& out) {
  out.Resize(out_w, out_h);
  for (int v = 0; v < out_h; ++v) {
    const int sv = std::min(h - 1, v * h / out_h);
    for (int u = 0; u < out_w; ++u) {
      const int su = std::min(w - 1, u * w / out_w);
      const uint8_t* p = rgb + static_cast<size_t>(sv) * stride + 3 * static_cast<size_t>(su);
      uint8_t* q = out.rgb.data() + 3 * (static_cast<size_t>(v) * out_w + u);
      q[0] = p[0];
      q[1] = p[1];
      q[2] = p[2];
    }
  }
}

}  // namespace wayfind::sensors
