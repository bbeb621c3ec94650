// Stage: levelling. Gravity from the attitude sensor, else from the largest plane facing
// up-ish; then the cloud rotated into G.
#include <Eigen/Geometry>

#include "stages.h"

namespace wayfind::stack::internal {

Eigen::Matrix3d LevelFromImu(const sensors::ImuSample& s) {
  Eigen::Vector3d rpy;
  if (s.rpy_rad) {
    rpy = *s.rpy_rad;
  } else {
    const Eigen::Vector2d t = sensors::TiltFromAccel(s.accel_mps2);
    rpy = {t[0], t[1], 0};
  }
  const Eigen::Matrix3d R_GK = (Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  return R_GK * sensors::OpticalFromBody();
}

Eigen::Matrix3d LevelFromUp(const Eigen::Vector3d& up_C) {
  const Eigen::Vector3d z = up_C.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - z.z() * z;  // optical axis, horizontal
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY().cross(z);
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  return R;
}

void GravityHint(FrameState& s) {
  s.has_up_C = s.imu != nullptr;
  s.up_C = Eigen::Vector3d::Zero();
  if (s.imu) s.up_C = LevelFromImu(*s.imu).transpose() * Eigen::Vector3d::UnitZ();
}

bool Level(FrameState& s) {
  SceneReport& r = s.report;
  if (s.imu) {
    r.R_GC = LevelFromImu(*s.imu);
    r.tilt_from_imu = true;
  } else {
    // The largest plane facing up-ish (within 60 deg of the image's up, -y of C).
    double best = 0;
    int fi = -1;
    for (size_t i = 0; i < s.fits.size(); ++i) {
      const double c = -s.fits[i].normal.y();
      if (c > 0.5 && s.seg.regions[i].n > best) {
        best = s.seg.regions[i].n;
        fi = static_cast<int>(i);
      }
    }
    if (fi < 0) {
      r.status = "tilt unknown: no attitude sample and no floor plane";
      return false;
    }
    r.R_GC = LevelFromUp(s.fits[fi].normal);
  }
  const Eigen::Matrix3f Rf = r.R_GC.cast<float>();
  const size_t N = s.cloud.points_C.size();
  s.pts_G.resize(N);
  for (size_t i = 0; i < N; ++i) s.pts_G[i] = Rf * s.cloud.points_C[i];  // NaN stays NaN
  return true;
}

}  // namespace wayfind::stack::internal
