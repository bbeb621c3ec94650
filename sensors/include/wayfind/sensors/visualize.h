// Pseudo-colour images for people: depth previews and label maps.
#pragma once

#include <cstdint>
#include <vector>

#include "wayfind/sensors/frames.h"

namespace wayfind::sensors {

/// Depth to a turbo-like colour ramp over [min_m, max_m]; no reading is black.
ColorImage ColorizeDepth(const DepthImage& depth, double min_m = 0.4, double max_m = 5.0);
/// Class ids to a fixed palette (id 0 black); ids beyond the palette are grey.
ColorImage ColorizeLabels(int width, int height, const std::vector<uint8_t>& ids);

}  // namespace wayfind::sensors
