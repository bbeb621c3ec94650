// Statistics of a depth image that say how real a sensor model is, measured the same way on
// rendered and on real frames (no ground truth needed), so the two compare side by side
// (`wayfind noise-stats`, tests/sim_realism_test.cc).
//
// - Residual noise: the image is cut into patches of `patch_px`; a patch nearly all valid is
//   fitted with a plane in inverse depth (1/z is linear in u, v for a plane) and kept when no
//   residual exceeds 5% of z or 6 times the patch's rms (no edge or mixed pixel inside). Reported:
//   the correlation of neighbouring residuals along x and y, and the standard deviation of 8x8
//   block means as a share of the residuals' (white noise: 1/8 = 0.125).
// - Floor reach: the largest plane facing up (normal within 45 deg of -y of C, below the
//   camera) from a RANSAC over the lower half; for pixels whose ray meets it at depth z, the
//   share with a reading on it, per depth bin (pixels reading nearer are occluded, not counted).
// - Dead bands: columns at the left and right image edges with almost no reading.
// - Depth edges along rows (a jump of more than 10% between two stable stretches): on the
//   side away from the shadow ("right" edges: near on the left, far on the right, for a
//   projector or second imager at +x) the share with no reading between; on the shadow side
//   the share with a gap and the gap's width against the shadow's geometric width
//   f b (1/z_near - 1/z_far); pixels between the two depths per crossing (mixed, "flying");
//   edge positions followed from row to row over at least 20 rows, a line fitted, and the
//   spread of the position about it (wander, px) and its row-to-row correlation.
// Points and depths are in the camera optical frame C (x right, y down, z forward), metres.
#pragma once

#include <array>
#include <string>

#include "wayfind/sensors/frames.h"

namespace wayfind::sensors {

struct DepthStatsOptions {
  int patch_px = 32;          // residual patches (a multiple of 8)
  double baseline_m = 0.075;  // for the shadow's geometric width
  uint64_t seed = 1;          // the floor RANSAC's generator
};

struct DepthStats {
  int patches = 0;  // patches used for the residuals
  double corr_x = 0, corr_y = 0;
  double share_8x8 = 0;
  double valid_share = 0;  // of all pixels
  double beyond_4_5m = 0;  // share of valid readings beyond 4.5 m
  double max_depth_m = 0;
  bool floor_found = false;
  static constexpr std::array<double, 6> kFloorBins = {3.0, 4.0, 4.5, 5.0, 6.0, 7.0};
  std::array<double, 5> floor_valid{};  // share per bin [kFloorBins[i], kFloorBins[i + 1])
  std::array<int, 5> floor_pixels{};    // floor pixels per bin (0: no figure)
  int dead_left_px = 0, dead_right_px = 0;
  int shadow_edges = 0, right_edges = 0;
  double shadow_gap_share = 0, shadow_gap_width = 0;  // width: mean gap / geometric width
  double right_dropout_share = 0;
  double mixed_per_crossing = 0;
  int edge_chains = 0;
  double wander_px = 0, wander_corr = 0;
};

/// Measures `depth` (with intrinsics `k`). Never throws on content; an image with nothing to
/// measure gives zero counts.
DepthStats MeasureDepthStats(const DepthImage& depth, const Intrinsics& k,
                             const DepthStatsOptions& options = {});

/// The statistics as one JSON object (fields as in DepthStats; bins named "3-4" and so on).
std::string DepthStatsJson(const DepthStats& s);
/// The statistics as lines a person reads.
std::string DepthStatsText(const DepthStats& s);

}  // namespace wayfind::sensors
