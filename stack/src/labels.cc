// Stage: labels. Each plane's final class - floor at another level (levels), else the
// stair's tread or riser (stairs), else classify's - and a label per pixel from its plane,
// with the stair's pixels by height over it.
#include "stages.h"

namespace wayfind::stack::internal {

void AssignLabels(FrameState& s) {
  SceneReport& r = s.report;
  for (size_t i = 0; i < r.planes.size(); ++i) {
    if (s.stair_class[i] != Label::kUnknown) r.planes[i].cls = s.stair_class[i];
    if (s.level_floor[i]) r.planes[i].cls = Label::kFloor;
  }
  const size_t N = s.seg.pixel_region.size();
  for (size_t i = 0; i < N; ++i) {
    const int reg = s.seg.pixel_region[i];
    if (reg >= 0) r.labels[i] = static_cast<uint8_t>(r.planes[reg].cls);
    if (s.stair_pixel[i]) r.labels[i] = s.stair_pixel[i];
  }
}

}  // namespace wayfind::stack::internal
