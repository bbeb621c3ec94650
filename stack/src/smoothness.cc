// Stage: smoothness over the floor (the guide paper's UPD, VAR and DNV). Normals from the
// organized cloud in G by cross products of central differences; every 8th floor pixel is a
// sample, with the radii r1 and r2 turned into pixels at its depth.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "stages.h"

namespace wayfind::stack::internal {

void MeasureSmoothness(const SmoothnessParams& p, FrameState& s) {
  SceneReport& r = s.report;
  if (!r.floor_found) return;
  const OrganizedCloud& cl = s.cloud;
  const std::vector<Eigen::Vector3f>& G = s.pts_G;
  const int W = cl.width, H = cl.height;
  const double fx = cl.intrinsics.fx;
  double upd = 0, var = 0, dnv = 0;
  int n = 0;
  auto normal_at = [&](int u, int v, int k) -> std::optional<Eigen::Vector3d> {
    if (u - k < 0 || v - k < 0 || u + k >= W || v + k >= H) return std::nullopt;
    const auto& a = G[static_cast<size_t>(v) * W + u - k];
    const auto& b = G[static_cast<size_t>(v) * W + u + k];
    const auto& c = G[static_cast<size_t>(v - k) * W + u];
    const auto& d = G[static_cast<size_t>(v + k) * W + u];
    if (!std::isfinite(a.z()) || !std::isfinite(b.z()) || !std::isfinite(c.z()) ||
        !std::isfinite(d.z()))
      return std::nullopt;
    Eigen::Vector3d nn = (b - a).cast<double>().cross((d - c).cast<double>());
    if (nn.norm() < 1e-12) return std::nullopt;
    nn.normalize();
    if (nn.z() < 0) nn = -nn;
    return nn;
  };
  const auto t_normals = std::chrono::steady_clock::now();
  for (int v = 8; v < H - 8; v += 8) {
    for (int u = 8; u < W - 8; u += 8) {
      const size_t i = static_cast<size_t>(v) * W + u;
      if (r.labels[i] != static_cast<uint8_t>(Label::kFloor)) continue;
      const double z = cl.points_C[i].z();
      const int k1 = std::clamp(static_cast<int>(std::lround(p.r1_m * fx / z)), 1, 6);
      const int k2 = std::clamp(static_cast<int>(std::lround(p.r2_m * fx / z)), k1 + 1, 12);
      const auto n1 = normal_at(u, v, k1), n2 = normal_at(u, v, k2);
      if (!n1 || !n2) continue;
      // UPD and VAR over the neighbours within r1.
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double hs = 0, hs2 = 0;
      int k = 0;
      for (int dv = -k1; dv <= k1; ++dv) {
        for (int du = -k1; du <= k1; ++du) {
          const auto nn = normal_at(u + du, v + dv, 1);
          if (!nn) continue;
          sum += *nn;
          const double h = G[static_cast<size_t>(v + dv) * W + u + du].z();
          hs += h;
          hs2 += h * h;
          ++k;
        }
      }
      if (k < 3) continue;
      upd += sum.norm() / k;
      var += std::max(0.0, hs2 / k - (hs / k) * (hs / k));
      dnv += (*n1 - *n2).norm() / 2.0;
      ++n;
    }
  }
  r.times.normals_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_normals)
          .count();
  if (n > 0) r.smoothness = {upd / n, var / n, dnv / n, n};
}

}  // namespace wayfind::stack::internal
