// Stage: drop-offs. Where the floor one can reach ends in a lane ahead (the 98th percentile
// of its distance), and whether ground lies lower beyond it (not a ramp, and not beyond a
// ramp going down from that edge); with the floor underfoot out of view and lower ground in
// view, a drop-off right here.
#include <algorithm>
#include <cmath>

#include "stages.h"

namespace wayfind::stack::internal {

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
  double edge = 0;
  if (!floor_x_.empty()) {
    const size_t k = floor_x_.size() * 98 / 100;
    std::nth_element(floor_x_.begin(), floor_x_.begin() + k, floor_x_.end());
    edge = floor_x_[k];
    // A ramp going down from where the floor ends leads to the lower ground: no drop.
    if (r.ramp.found && !r.ramp.up && r.ramp.distance_m < edge + 0.5) return;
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
  if (static_cast<int>(below_z_.size()) > p.min_points) {
    std::nth_element(below_z_.begin(), below_z_.begin() + below_z_.size() / 2, below_z_.end());
    r.dropoff.found = true;
    r.dropoff.distance_m = edge;
    r.dropoff.drop_m = floor_z - below_z_[below_z_.size() / 2];
    r.dropoff.bearing_rad = 0;
  }
}

}  // namespace wayfind::stack::internal
