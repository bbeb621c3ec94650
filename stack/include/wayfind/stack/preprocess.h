// Stage 1 of the perception stack: validity, optional downsampling, depth to an organized
// point cloud. Points are in the camera optical frame C (z forward, x right, y down), metres;
// invalid pixels are NaN so the cloud stays organized (width x height), as PCL expects.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "wayfind/sensors/frames.h"

namespace wayfind::stack {

struct PreprocessParams {
  double min_depth_m = 0.4;  // readings nearer than this are dropped
  double max_depth_m = 8.0;  // and beyond this
  int downsample = 1;        // keep every n-th pixel in u and v (the guide paper uses ~5)
  /// Empty when valid, else the reason.
  std::string Validate() const;
};

struct OrganizedCloud {
  int width = 0;
  int height = 0;
  sensors::Intrinsics intrinsics;         // of the (downsampled) grid
  std::vector<Eigen::Vector3f> points_C;  // row-major; NaN where invalid
  int valid = 0;
};

/// Fills `cloud` from `depth`, reusing its buffers. Throws std::invalid_argument when
/// the depth image does not match the intrinsics.
void DepthToCloud(const sensors::DepthImage& depth, const sensors::Intrinsics& k,
                  const PreprocessParams& params, OrganizedCloud& cloud);

}  // namespace wayfind::stack
