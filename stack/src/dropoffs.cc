// Stage: drop-offs. Where the floor one can reach ends in a lane ahead (the 98th percentile
// of its distance), and whether ground lies lower beyond it (not a ramp, and not beyond a
// ramp going down from that edge), or nothing within the sensor's reach where more floor
// would be seen; with the floor underfoot out of view and lower ground in view, a drop-off
// right here.
#include <algorithm>
#include <cmath>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {
// Where floor is looked for beyond its end (m past it), and how far ahead that may lie.
constexpr double kVoidNear = 0.2, kVoidFar = 1.2, kVoidReach = 3.0;
}  // namespace

void DropoffStage::Run(const DropoffParams& p, const CameraParams& cam, FrameState& s) {
  SceneReport& r = s.report;
  if (!r.floor_found) return;
  const size_t N = s.pts_G.size();
  const double floor_z = s.floor_z;
  floor_x_.clear();
  for (size_t i = 0; i < N; ++i) {
    if (r.labels[i] != static_cast<uint8_t>(Label::kFloor)) continue;
    const Eigen::Vector3f& q = s.pts_G[i];
    if (std::abs(q.y()) < p.lane_m && q.x() > 0 && q.z() - floor_z > -kNearLevel)
      floor_x_.push_back(q.x());
  }
  // Ground below the floor's level beyond where the floor ends (`edge`).
  below_z_.clear();
  double edge = 0;  // right here when the floor underfoot is out of view
  if (!floor_x_.empty()) {
    const size_t k = floor_x_.size() * 98 / 100;
    std::nth_element(floor_x_.begin(), floor_x_.begin() + k, floor_x_.end());
    edge = floor_x_[k];
  }
  // A ramp going down from where the floor ends leads to the lower ground: no drop.
  if (r.ramp.found && !r.ramp.up && r.ramp.distance_m < edge + 0.5) return;
  if (!floor_x_.empty()) {
    for (size_t i = 0; i < N; ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!std::isfinite(q.z()) || std::abs(q.y()) > p.lane_m ||
          r.labels[i] == static_cast<uint8_t>(Label::kRamp))
        continue;
      if (q.x() > edge - 0.05 && q.x() < edge + 2.0 && q.z() < floor_z - p.min_drop_m)
        below_z_.push_back(q.z());
    }
  } else if (r.floor_assumed) {
    // The floor one stands on is out of view, yet ground far below it is in view: the edge
    // may be anywhere up to the floor's first visible point, so it is reported right here.
    for (size_t i = 0; i < N; ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!std::isfinite(q.z()) || std::abs(q.y()) > p.lane_m || q.x() <= 0 ||
          q.x() > cam.range_m || q.z() > floor_z - p.min_drop_m ||
          r.labels[i] == static_cast<uint8_t>(Label::kRamp))
        continue;
      below_z_.push_back(q.z());
    }
  }
  // The floor ends at `edge` although a floor going on would be in view and well in range
  // beyond it, and the rays that would meet it there return nothing or ground farther (lower)
  // down: the ground beyond is out of the sensor's reach, as below a platform edge higher
  // than the camera. Within 3 m only, where the sensor sees a floor reliably.
  bool void_beyond = false;
  if (!floor_x_.empty() && static_cast<int>(below_z_.size()) <= p.min_points &&
      edge + kVoidFar < kVoidReach) {
    const sensors::Intrinsics& k = s.cloud.intrinsics;
    const Eigen::Matrix3f R = r.R_GC.cast<float>();
    const float fz = static_cast<float>(floor_z);
    int expected = 0, missing = 0;
    for (int v = 0; v < s.cloud.height; v += 2) {
      for (int u = 0; u < s.cloud.width; u += 2) {
        const Eigen::Vector3f ray = R * Eigen::Vector3f(static_cast<float>((u - k.cx) / k.fx),
                                                        static_cast<float>((v - k.cy) / k.fy), 1);
        if (ray.z() > -1e-3f) continue;
        const float t = fz / ray.z();  // depth (z in C) where the ray meets the floor's plane
        const Eigen::Vector3f f = t * ray;
        if (std::abs(f.y()) > p.lane_m || f.x() < edge + kVoidNear || f.x() > edge + kVoidFar)
          continue;
        ++expected;
        const Eigen::Vector3f& q = s.cloud.points_C[static_cast<size_t>(v) * s.cloud.width + u];
        missing += !std::isfinite(q.z()) || q.z() > t + 0.3f;
      }
    }
    void_beyond = expected > p.min_points && missing >= 0.9 * expected;
  }
  if (static_cast<int>(below_z_.size()) > p.min_points || void_beyond) {
    std::nth_element(below_z_.begin(), below_z_.begin() + below_z_.size() / 2, below_z_.end());
    r.dropoff.found = true;
    r.dropoff.distance_m = edge;
    r.dropoff.drop_m = below_z_.empty() ? 0.0 : floor_z - below_z_[below_z_.size() / 2];
    r.dropoff.bearing_rad = 0;
  }
}

}  // namespace wayfind::stack::internal
