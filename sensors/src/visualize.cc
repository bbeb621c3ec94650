#include "wayfind/sensors/visualize.h"

#include <algorithm>
#include <cmath>

namespace wayfind::sensors {

ColorImage ColorizeDepth(const DepthImage& depth, double min_m, double max_m) {
  ColorImage out;
  out.Resize(depth.width, depth.height);
  for (size_t i = 0; i < depth.mm.size(); ++i) {
    if (depth.mm[i] == 0) continue;
    const double t = std::clamp((depth.mm[i] * 0.001 - min_m) / (max_m - min_m), 0.0, 1.0);
    // Polynomial fit of Google's Turbo colour map (Mikhailov 2019).
    const double r =
        0.13572138 +
        t * (4.61539260 +
             t * (-42.66032258 + t * (132.13108234 + t * (-152.94239396 + t * 59.28637943))));
    const double g =
        0.09140261 + t * (2.19418839 + t * (4.84296658 + t * (-14.18503333 +
                                                              t * (4.27729857 + t * 2.82956604))));
    const double b =
        0.10667330 +
        t * (12.64194608 +
             t * (-60.58204836 + t * (110.36276771 + t * (-89.90310912 + t * 27.34824973))));
    out.rgb[3 * i] = static_cast<uint8_t>(std::clamp(r, 0.0, 1.0) * 255);
    out.rgb[3 * i + 1] = static_cast<uint8_t>(std::clamp(g, 0.0, 1.0) * 255);
    out.rgb[3 * i + 2] = static_cast<uint8_t>(std::clamp(b, 0.0, 1.0) * 255);
  }
  return out;
}

ColorImage ColorizeLabels(int width, int height, const std::vector<uint8_t>& ids) {
  static const uint8_t kPalette[][3] = {{0, 0, 0},       {120, 200, 80}, {70, 110, 220},
                                        {200, 200, 200}, {240, 160, 40}, {230, 60, 200},
                                        {150, 40, 120},  {220, 40, 40},  {250, 230, 20},
                                        {120, 70, 30},   {40, 140, 60}};
  ColorImage out;
  out.Resize(width, height);
  for (size_t i = 0; i < ids.size() && i < static_cast<size_t>(width) * height; ++i) {
    const size_t c = ids[i];
    for (int k = 0; k < 3; ++k) {
      out.rgb[3 * i + k] = c < std::size(kPalette) ? kPalette[c][k] : 128;
    }
  }
  return out;
}

}  // namespace wayfind::sensors
