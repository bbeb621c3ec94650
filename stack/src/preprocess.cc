#include "wayfind/stack/preprocess.h"

#include <limits>
#include <stdexcept>

namespace wayfind::stack {

std::string PreprocessParams::Validate() const {
  if (!(min_depth_m >= 0) || !(max_depth_m > min_depth_m)) return "need 0 <= min_depth < max_depth";
  if (downsample < 1 || downsample > 32) return "downsample must be in [1, 32]";
  return {};
}

void DepthToCloud(const sensors::DepthImage& depth, const sensors::Intrinsics& k,
                  const PreprocessParams& params, OrganizedCloud& cloud) {
  if (depth.width != k.width || depth.height != k.height ||
      depth.mm.size() != static_cast<size_t>(depth.width) * depth.height) {
    throw std::invalid_argument("depth image size does not match the intrinsics");
  }
  if (const std::string err = params.Validate(); !err.empty()) throw std::invalid_argument(err);
  const int s = params.downsample;
  cloud.width = k.width / s;
  cloud.height = k.height / s;
  cloud.intrinsics = k;
  cloud.intrinsics.width = cloud.width;
  cloud.intrinsics.height = cloud.height;
  cloud.intrinsics.fx = k.fx / s;
  cloud.intrinsics.fy = k.fy / s;
  // Pixel centre of the downsampled cell (u' = (u - (s-1)/2) / s).
  cloud.intrinsics.cx = (k.cx - 0.5 * (s - 1)) / s;
  cloud.intrinsics.cy = (k.cy - 0.5 * (s - 1)) / s;
  cloud.points_C.resize(static_cast<size_t>(cloud.width) * cloud.height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto lo = static_cast<uint16_t>(params.min_depth_m * 1000.0);
  const double hi_d = params.max_depth_m * 1000.0;
  const auto hi = static_cast<uint16_t>(hi_d > 65535 ? 65535 : hi_d);
  const float ifx = static_cast<float>(1.0 / k.fx), ify = static_cast<float>(1.0 / k.fy);
  // With a lens distortion each pixel has its own ray, computed once for these intrinsics.
  thread_local std::vector<Eigen::Vector2f> rays;
  thread_local sensors::Intrinsics rays_k;
  thread_local int rays_s = 0;
  const bool distorted = k.distorted();
  if (distorted && (rays.empty() || rays_s != s || rays_k != k)) {
    rays.resize(static_cast<size_t>(cloud.width) * cloud.height);
    for (int v = 0; v < cloud.height; ++v) {
      for (int u = 0; u < cloud.width; ++u) {
        rays[static_cast<size_t>(v) * cloud.width + u] = k.PixelRay(u * s, v * s).cast<float>();
      }
    }
    rays_k = k;
    rays_s = s;
  }
  int valid = 0;
  for (int v = 0; v < cloud.height; ++v) {
    const int vs = v * s;
    for (int u = 0; u < cloud.width; ++u) {
      const int us = u * s;
      const uint16_t d = depth.mm[static_cast<size_t>(vs) * depth.width + us];
      Eigen::Vector3f& p = cloud.points_C[static_cast<size_t>(v) * cloud.width + u];
      if (d == 0 || d < lo || d > hi) {
        p.setConstant(nan);
        continue;
      }
      const float z = d * 0.001f;
      if (distorted) {
        const Eigen::Vector2f& r = rays[static_cast<size_t>(v) * cloud.width + u];
        p = {r.x() * z, r.y() * z, z};
      } else {
        p = {(static_cast<float>(us) - static_cast<float>(k.cx)) * z * ifx,
             (static_cast<float>(vs) - static_cast<float>(k.cy)) * z * ify, z};
      }
      ++valid;
    }
  }
  cloud.valid = valid;
}

}  // namespace wayfind::stack
