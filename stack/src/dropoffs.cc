// Stage: drop-offs. Where the floor one walks on (not a level below it, such as a kerb's
// foot) ends in a lane ahead (its farthest dense point), and whether ground lies lower beyond
// it (not a ramp, and not beyond a ramp going down from that edge; its depth, and whether it
// is level), or nothing within the sensor's reach where more floor would be seen; with the
// floor underfoot out of view and lower ground in view, a drop-off right here (walking down
// a ramp: ground lower by its slope is no drop, and one beyond is told where it ends).
#include <algorithm>
#include <cmath>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {
// Where floor is looked for beyond its end (m past it, and no farther ahead than kVoidReach,
// where the sensor still sees a floor reliably), and how much of that must be in reach.
constexpr double kVoidNear = 0.2, kVoidFar = 1.2, kVoidReach = 3.5, kVoidMinSpan = 0.6;
constexpr double kVoidBefore = 1.0;  // the floor's last metre must return depth
// The floor's edge: its farthest point with this many more within this distance nearer.
constexpr size_t kDenseCount = 10;
constexpr float kDenseGap = 0.05f;
// Ground below whose middle half spans less than this in height is one level surface.
constexpr double kLevelSpread = 0.04;
}  // namespace

void DropoffStage::Run(const DropoffParams& p, const CameraParams& cam, FrameState& s) {
  SceneReport& r = s.report;
  if (!r.floor_found) return;
  const size_t N = s.pts_G.size();
  const double floor_z = s.floor_z;
  // Lower ground: lower by more than min_drop_m, or than three times the sensor's noise there.
  const auto drop_tol = [&](size_t i) {
    return std::max(p.min_drop_m, 3.0 * SensorSigma(double(s.cloud.points_C[i].z())));
  };
  // The floor one can walk on: floor points not of a level below (a kerb's foot is floor at
  // another level, but one steps down to it).
  floor_x_.clear();
  for (size_t i = 0; i < N; ++i) {
    if (r.labels[i] != static_cast<uint8_t>(Label::kFloor)) continue;
    const int reg = s.seg.pixel_region[i];
    if (reg >= 0 && r.planes[static_cast<size_t>(reg)].height_m < -p.min_drop_m) continue;
    const Eigen::Vector3f& q = s.pts_G[i];
    if (std::abs(q.y()) < p.lane_m && q.x() > 0 && q.z() - floor_z > -kNearLevel)
      floor_x_.push_back(q.x());
  }
  // Ground below the floor's level beyond where the floor ends (`edge`).
  below_z_.clear();
  double edge = 0;  // right here when the floor underfoot is out of view
  if (!floor_x_.empty()) {
    // The farthest floor point with kDenseCount more within kDenseGap nearer (a stray point
    // beyond the edge has none), among the farthest 2%. A percentile alone falls short of
    // the edge: floor seen from above thins out with distance, so the farthest 2% of its
    // points span the last 0.2-0.4 m.
    const size_t n = floor_x_.size();
    const size_t k = n * 98 / 100;
    std::nth_element(floor_x_.begin(), floor_x_.begin() + static_cast<std::ptrdiff_t>(k),
                     floor_x_.end());
    std::sort(floor_x_.begin() + static_cast<std::ptrdiff_t>(k), floor_x_.end());
    edge = floor_x_[k];
    for (size_t j = n - 1; j >= k + kDenseCount; --j) {
      if (floor_x_[j] - floor_x_[j - kDenseCount] < kDenseGap) {
        edge = floor_x_[j];
        break;
      }
    }
  }
  // A ramp going down from where the floor ends leads to the lower ground: no drop. With the
  // floor underfoot out of view, one going down in view leads there.
  if (r.ramp.found && !r.ramp.up && (floor_x_.empty() || r.ramp.distance_m < edge + 0.5)) return;
  if (!floor_x_.empty()) {
    for (size_t i = 0; i < N; ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!std::isfinite(q.z()) || std::abs(q.y()) > p.lane_m ||
          r.labels[i] == static_cast<uint8_t>(Label::kRamp))
        continue;
      if (q.x() > edge - 0.05 && q.x() < edge + 2.0 && q.z() < floor_z - drop_tol(i))
        below_z_.push_back(q.z());
    }
  } else if (r.floor_assumed) {
    // The floor one stands on is out of view, yet ground far below it is in view: the edge
    // may be anywhere up to the floor's first visible point, so it is reported right here.
    // Walking down a ramp, ground lower by the ramp's slope is where it leads.
    // Walking down a ramp, ground lower by the ramp's slope is where it leads, and the edge
    // lies where that ground in view ends, before the nearest lower ground (2nd percentile).
    const double slope =
        std::tan((s.ramp_underfoot_deg > 0 ? s.ramp_underfoot_deg + 1 : 0) * M_PI / 180);
    below_x_.clear();
    for (size_t i = 0; i < N; ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!std::isfinite(q.z()) || std::abs(q.y()) > p.lane_m || q.x() <= 0 ||
          q.x() > cam.range_m || q.z() > floor_z - p.min_drop_m - slope * q.x() ||
          r.labels[i] == static_cast<uint8_t>(Label::kRamp))
        continue;
      below_z_.push_back(q.z());
      below_x_.push_back(q.x());
    }
    if (slope > 0 && static_cast<int>(below_x_.size()) > p.min_points) {
      const auto k = below_x_.begin() + static_cast<std::ptrdiff_t>(below_x_.size() / 50);
      std::nth_element(below_x_.begin(), k, below_x_.end());
      const double nearest_below = *k;
      for (size_t i = 0; i < N; ++i) {
        const Eigen::Vector3f& q = s.pts_G[i];
        if (std::isfinite(q.z()) && std::abs(q.y()) < p.lane_m && q.x() > edge &&
            q.x() < nearest_below && q.z() > floor_z - p.min_drop_m - slope * q.x())
          edge = q.x();
      }
    }
  }
  // The floor ends at `edge` although a floor going on would be in view and well in range
  // beyond it, and the rays that would meet it there return nothing or ground farther (lower)
  // down: the ground beyond is out of the sensor's reach, as below a platform edge higher
  // than the camera.
  bool void_beyond = false;
  const double void_far = std::min(edge + kVoidFar, kVoidReach);
  if (!floor_x_.empty() && static_cast<int>(below_z_.size()) <= p.min_points &&
      void_far - (edge + kVoidNear) >= kVoidMinSpan) {
    const sensors::Intrinsics& k = s.cloud.intrinsics;
    const Eigen::Matrix3f R = r.R_GC.cast<float>();
    const float fz = static_cast<float>(floor_z);
    // The floor's last metre before the edge, where rays should meet it too: a sensor that
    // returns little of this floor (stereo on a plain floor) says nothing by its silence.
    int expected = 0, missing = 0, before = 0, returned = 0;
    for (int v = 0; v < s.cloud.height; v += 2) {
      for (int u = 0; u < s.cloud.width; u += 2) {
        const Eigen::Vector3f ray = R * Eigen::Vector3f(static_cast<float>((u - k.cx) / k.fx),
                                                        static_cast<float>((v - k.cy) / k.fy), 1);
        if (ray.z() > -1e-3f) continue;
        const float t = fz / ray.z();  // depth (z in C) where the ray meets the floor's plane
        const Eigen::Vector3f f = t * ray;
        if (std::abs(f.y()) > p.lane_m || f.x() < edge - kVoidBefore || f.x() > void_far) continue;
        const Eigen::Vector3f& q = s.cloud.points_C[static_cast<size_t>(v) * s.cloud.width + u];
        if (f.x() < edge - kVoidNear) {
          ++before;
          returned += std::isfinite(q.z());
        } else if (f.x() >= edge + kVoidNear) {
          ++expected;
          missing += !std::isfinite(q.z()) || q.z() > t + 0.3f;
        }
      }
    }
    void_beyond = expected > p.min_points && missing >= 0.9 * expected && before > p.min_points &&
                  returned >= 0.9 * before;
  }
  if (static_cast<int>(below_z_.size()) > p.min_points || void_beyond) {
    r.dropoff.found = true;
    r.dropoff.distance_m = edge;
    r.dropoff.bearing_rad = 0;
    if (!below_z_.empty()) {
      // The median depth, and the quartiles' spread: within the noise for level ground.
      const size_t n = below_z_.size();
      const auto at = [&](size_t k) { return below_z_.begin() + static_cast<std::ptrdiff_t>(k); };
      std::nth_element(at(0), at(n / 2), at(n));
      std::nth_element(at(0), at(n / 4), at(n / 2));
      std::nth_element(at(n / 2), at(3 * n / 4), at(n));
      r.dropoff.drop_m = floor_z - below_z_[n / 2];
      r.dropoff.level_below = below_z_[3 * n / 4] - below_z_[n / 4] < kLevelSpread;
    }
  }
}

}  // namespace wayfind::stack::internal
