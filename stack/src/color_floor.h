// Colour floor expansion, the NAVI paper's Section II-B (internal to the stack; OpenCV stays in
// color_floor.cc). Works on the processed label grid: pixel (u, v) of the grid is pixel
// (u s, v s) of the frame. Directions are in the gravity-aligned frame G of report.h.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wayfind/sensors/frames.h"
#include "wayfind/stack/report.h"
#include "wayfind/stack/stack.h"

namespace wayfind::stack {

struct ColorFloorOutput {
  std::string method;         // "polygonal" or "watershed"
  std::vector<uint8_t> mask;  // per grid pixel: 1 = floor (range or colour)
  int lines = 0;              // Hough lines found
  double spread = 0;          // share of the 4x4 image blocks the lines touch
  // How far the floor reaches ahead on the floor plane (horizontal distance in G within 15 deg
  // of straight ahead, capped at max_reach_m): with colour, and from the range seeds alone.
  double far_m = 0, range_far_m = 0;
  // Where the floor first widens on a side beyond where it ran between walls (a junction or
  // an opening), by the expanded floor and by the range floor alone: distance ahead in G
  // (-1 = none seen) and the sides that widen (+1 left, +2 right).
  double junction_m = -1, range_junction_m = -1;
  int junction_sides = 0, range_junction_sides = 0;
  // How far the floor runs unbroken down a lane 0.8 m wide ahead (12 m at most).
  double lane_m = 0, range_lane_m = 0;
  std::vector<double> reach;  // scratch: per grid pixel, that distance (-1 = not ahead/below)
  std::vector<float> gx, gy;  // scratch: per grid pixel, its floor point in G (NaN above)
  // The OpenCV images and lists of the pass, kept from frame to frame so they are allocated
  // once (defined in color_floor.cc; OpenCV stays out of this header).
  struct Work;
  std::shared_ptr<Work> work;
};

/// `labels` are the range labels of the grid (lw x lh); `k` the frame's intrinsics; `s` the
/// grid's downsampling; `camera_height_m` above the floor. Pixels whose ray does not point
/// below the horizon never become floor. `planes` (the range's) give the walls' lines for
/// the junctions.
void ExpandFloorByColor(const sensors::ColorImage& color, const std::vector<uint8_t>& labels,
                        int lw, int lh, int s, const sensors::Intrinsics& k,
                        const Eigen::Matrix3d& R_GC, double camera_height_m,
                        const std::vector<Plane>& planes, const ColorFloorParams& p,
                        ColorFloorOutput& out);

}  // namespace wayfind::stack
