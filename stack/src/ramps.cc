// Stage: ramps. The largest plane classed as ramp gives the ramp report: its slope, whether
// it rises away from the camera, how far its near edge is (0 when one stands on it) and its
// bearing (G). A ramp going down reported underfoot is kept for dropoffs a while.
#include <algorithm>
#include <cmath>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {
constexpr double kUnderfootTolM = 0.08;  // the camera's height above a ramp one stands on
// A ramp going down reported underfoot is still walked on for this long after (its part in
// view shrinks below the plane size as one walks down it).
constexpr int64_t kRampUnderfootNs = 3'000'000'000;
}  // namespace

void RecallRampUnderfoot(FrameState& s, StackMemory& memory) {
  const RampReport& rp = s.report.ramp;
  const int64_t t = s.frame->stamp_ns;
  if (rp.found && !rp.up && rp.distance_m < 0.5) {
    memory.down_ramp_deg = rp.slope_deg;
    memory.down_ramp_stamp_ns = t;
  }
  const bool recent = memory.down_ramp_stamp_ns >= 0 && t >= memory.down_ramp_stamp_ns &&
                      t - memory.down_ramp_stamp_ns <= kRampUnderfootNs;
  s.ramp_underfoot_deg = recent ? memory.down_ramp_deg : 0.0;
}

void ReportRamp(const RampParams& p, FrameState& s) {
  SceneReport& r = s.report;
  int best = -1;
  for (size_t i = 0; i < r.planes.size(); ++i) {
    if (r.planes[i].cls == Label::kRamp &&
        (best < 0 || r.planes[i].pixels > r.planes[best].pixels)) {
      best = static_cast<int>(i);
    }
  }
  if (best < 0 || r.planes[best].pixels <= p.min_pixels) return;
  const Plane& pl = r.planes[best];
  Eigen::Vector3d n = pl.normal_G;
  if (n.z() < 0) n = -n;
  RampReport& rp = r.ramp;
  rp.found = true;
  rp.slope_deg = std::acos(std::min(1.0, n.z())) * 180 / M_PI;
  // Height rises along -n's horizontal part; up when that points away from the camera.
  const Eigen::Vector2d rise(-n.x(), -n.y());
  rp.up = rise.dot(pl.centroid_G.head<2>()) > 0;
  // Running out of the view's bottom with the camera at its height above the plane (G
  // shares C's origin): one stands on it.
  const bool underfoot = CutAlongItsSlope(s, static_cast<size_t>(best)) && r.camera_height_m > 0 &&
                         std::abs(std::abs(pl.d) / std::max(0.5, std::abs(pl.normal_G.z())) -
                                  r.camera_height_m) < kUnderfootTolM;
  rp.distance_m = underfoot ? 0.0 : std::max(0.0, pl.min_G.x());
  rp.bearing_rad = std::atan2(pl.centroid_G.y(), pl.centroid_G.x());
}

}  // namespace wayfind::stack::internal
