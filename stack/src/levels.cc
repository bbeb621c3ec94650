// Stage: floor at other levels. Other large level planes near the floor's height (a landing
// above a ramp, the corridor beyond it) or below it (the floor at the foot of stairs, the
// track below a platform) are floor too, at another level; it is ground one can reach only
// within kNearLevel (terrain and drop-offs keep to that).
#include <algorithm>
#include <cmath>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {

// Whether a ramp ends on `level`: one of its ends (in x) lies at the level's extent and the
// ramp's plane is there at the level's height, within 3 cm. A crest's landing or the floor
// at a ramp's top, however little of it is in view, is then ground, not an obstacle.
bool ARampEndsOn(const SceneReport& r, const Plane& level) {
  for (const Plane& q : r.planes) {
    if (q.cls != Label::kRamp || std::abs(q.normal_G.z()) < 0.5) continue;
    for (const double x : {q.min_G.x(), q.max_G.x()}) {
      if (x < level.min_G.x() - 0.15 || x > level.max_G.x() + 0.15) continue;
      const double y = std::clamp(level.centroid_G.y(), q.min_G.y(), q.max_G.y());
      const double z = PlaneZAt(q, x, y);
      if (std::abs(z - level.centroid_G.z()) < 0.03) return true;
    }
  }
  return false;
}

}  // namespace

void FindOtherLevels(const LevelParams& p, FrameState& s, const StackMemory& memory) {
  const SceneReport& r = s.report;
  s.level_floor.assign(r.planes.size(), 0);
  if (!r.floor_found) return;
  const int64_t memory_ns = static_cast<int64_t>(p.landing_memory_s * 1e9);
  for (size_t i = 0; i < r.planes.size(); ++i) {
    const Plane& pl = r.planes[i];
    const Label cls = s.stair_class[i] != Label::kUnknown ? s.stair_class[i] : pl.cls;
    if (cls != Label::kOther || std::abs(pl.normal_G.z()) < s.cos_level) continue;
    const Eigen::Vector3d ext = pl.max_G - pl.min_G;
    if (pl.height_m < kNearLevel && pl.height_m > -p.max_below_m && ext.x() > p.min_extent_m &&
        ext.y() > p.min_extent_m) {
      s.level_floor[i] = 1;
      continue;
    }
    if (std::abs(pl.height_m) < kNearLevel && ARampEndsOn(r, pl)) {
      s.level_floor[i] = 1;
      continue;
    }
    // On stairs going up, seen lately, with the floor underfoot out of view: a wide level
    // plane a whole number of those risers up is a tread (seen in part: 0.15 m deep) or the
    // landing, not an obstacle (a table is not at a multiple of the riser the user just
    // climbed).
    const double riser = memory.recent_up_riser_m;
    if (r.floor_assumed && riser > 0 && s.frame->stamp_ns - memory.recent_up_stamp_ns < memory_ns &&
        ext.y() > 0.8 && ext.x() > 0.15 && pl.height_m > 0.5 * riser) {
      const double k = std::round(pl.height_m / riser);
      if (k >= 1 && k <= 8 && std::abs(pl.height_m - k * riser) < 0.03) s.level_floor[i] = 1;
    }
  }
}

}  // namespace wayfind::stack::internal
