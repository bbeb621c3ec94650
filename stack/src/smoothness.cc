// Stage: smoothness of the ground (the guide paper's UPD, VAR and DNV) as maps, and rough
// ground from them. Normals from the organized cloud in G by cross products of central
// differences, with the radii r1 and r2 turned into pixels at each cell's depth. Frame G.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include "stages.h"

namespace wayfind::stack::internal {
namespace {

constexpr int kCell = 8;                 // pixels of the label grid per map cell side
constexpr double kGroundBelowM = 0.06;   // ground: this far below the floor's height
constexpr double kGroundAboveM = 0.15;   // to this far above (grass, gravel, roots)
constexpr double kMaxRangeM = 4.5;       // and at most the camera's range_m
constexpr double kMinUpCos = 0.82;       // the r2 normal within 35 deg of up
constexpr double kLowObjectM = 0.10;     // objects lower than this in a patch are its own
constexpr double kPathHalfWidthM = 0.3;  // the walker's lane
constexpr double kPathAheadM = 3.0;
constexpr double kStepGapM = 0.05;  // a window's heights this far apart are two surfaces
constexpr double kMinGapM = 0.015;  // and never closer than this (a 1 cm cable is none)

// Labels the ground may carry: rough ground is often cut into small planes, bumps and low
// objects.
bool Ground(Label l) {
  return l != Label::kWall && l != Label::kCeiling && l != Label::kStairTread &&
         l != Label::kStairRiser;
}

// Whether a window's heights fall into two groups, each a tenth or more of them, whose means
// lie kStepGapM or more apart, or four times the larger group's spread, each as smooth as
// ground that is not rough (spread at most `smooth_m`): a step's two sides, such as a low
// box's top and the floor behind it, or a cable on the floor.
bool TwoSurfaces(std::vector<float>& h, double smooth_m) {
  const size_t n = h.size();
  if (n < 10) return false;
  const auto [lo, hi] = std::minmax_element(h.begin(), h.end());
  if (*hi - *lo < kMinGapM) return false;  // no two means can lie that far apart
  std::sort(h.begin(), h.end());
  double s1 = 0, s2 = 0;
  for (float v : h) s1 += v, s2 += double(v) * v;
  double l1 = 0, l2 = 0;
  for (size_t k = 1; k < n; ++k) {
    l1 += h[k - 1], l2 += double(h[k - 1]) * h[k - 1];
    if (k < n / 10 || n - k < n / 10) continue;
    const double nl = static_cast<double>(k), nu = static_cast<double>(n - k);
    const double ml = l1 / nl, mu = (s1 - l1) / nu;
    const double vl = l2 / nl - ml * ml, vu = (s2 - l2) / nu - mu * mu;
    // Apart by the step, or by four times the larger spread: two tight groups, as a
    // cable's top and the floor are (one ground's heights split anywhere give 2.6-3.5).
    const double v = std::max(vl, vu);
    if (v <= smooth_m * smooth_m && mu - ml >= kMinGapM &&
        (mu - ml >= kStepGapM || (mu - ml) * (mu - ml) >= 16 * v))
      return true;
  }
  return false;
}

}  // namespace

void SmoothnessStage::Run(const SmoothnessParams& p, const RampParams& ramps,
                          const CameraParams& cam, FrameState& s) {
  SceneReport& r = s.report;
  if (!r.floor_found) return;
  const OrganizedCloud& cl = s.cloud;
  const std::vector<Eigen::Vector3f>& G = s.pts_G;
  const int W = cl.width, H = cl.height;
  const double fx = cl.intrinsics.fx;
  SmoothnessMap& m = r.smoothness_map;
  m.cell_px = kCell;
  m.width = W / kCell;
  m.height = H / kCell;
  const size_t nc = static_cast<size_t>(m.width) * m.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  m.upd.assign(nc, nan);
  m.var.assign(nc, nan);
  m.dnv.assign(nc, nan);
  m.spread_m.assign(nc, nan);
  m.noise_m.assign(nc, nan);
  m.rough.assign(nc, 0);
  cell_area_.assign(nc, 0.0);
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
  double upd = 0, var = 0, dnv = 0;
  int n = 0;
  for (int cy = 0; cy < m.height; ++cy) {
    for (int cx = 0; cx < m.width; ++cx) {
      const int u = cx * kCell + kCell / 2, v = cy * kCell + kCell / 2;
      const size_t i = static_cast<size_t>(v) * W + u;
      const Eigen::Vector3f& q = G[i];
      if (!std::isfinite(q.z()) || q.x() > std::min(kMaxRangeM, cam.range_m)) continue;
      const auto l = static_cast<Label>(r.labels[i]);
      if (!Ground(l)) continue;
      const double h = q.z() - s.floor_z;
      if (h < -kGroundBelowM || h > kGroundAboveM) continue;
      const double z = cl.points_C[i].z();
      const int k1 = std::clamp(static_cast<int>(std::lround(p.r1_m * fx / z)), 1, 6);
      const int k2 = std::clamp(static_cast<int>(std::lround(p.r2_m * fx / z)), k1 + 1, 12);
      const auto n1 = normal_at(u, v, k1), n2 = normal_at(u, v, k2);
      if (!n1 || !n2 || n2->z() < kMinUpCos) continue;
      // Windows sampled at about 7 x 7 points whatever their size in pixels.
      const int st1 = std::max(1, k1 / 3), st2 = std::max(1, k2 / 3);
      // UPD over the neighbours within r1; VAR of their offsets from the r2 plane through
      // their mean (a ramp's slope is not unevenness).
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), mean = Eigen::Vector3d::Zero();
      int k = 0;
      for (int dv = -k1; dv <= k1; dv += st1) {
        for (int du = -k1; du <= k1; du += st1) {
          const auto nn = normal_at(u + du, v + dv, 1);
          if (!nn) continue;
          sum += *nn;
          mean += G[static_cast<size_t>(v + dv) * W + u + du].cast<double>();
          ++k;
        }
      }
      if (k < 3) continue;
      mean /= k;
      double var_c = 0;
      for (int dv = -k1; dv <= k1; dv += st1) {
        for (int du = -k1; du <= k1; du += st1) {
          const Eigen::Vector3f& g = G[static_cast<size_t>(v + dv) * W + u + du];
          if (!std::isfinite(g.z())) continue;
          const double e = n2->dot(g.cast<double>() - mean);
          var_c += e * e;
        }
      }
      var_c /= k;
      // The spread about the r2 plane over the r2 window of the ground's
      // points, robustly (trimmed at 2.5 sigma): a wall's or a box's foot in the window is
      // not spread.
      resid_.clear();
      heights_.clear();
      int other = 0;  // window points off the ground
      for (int dv = -k2; dv <= k2; dv += st2) {
        for (int du = -k2; du <= k2; du += st2) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const size_t j = static_cast<size_t>(vv) * W + uu;
          const Eigen::Vector3f& g = G[j];
          if (!std::isfinite(g.z())) continue;
          const double hj = g.z() - s.floor_z;
          if (!Ground(static_cast<Label>(r.labels[j])) || hj < -kGroundBelowM ||
              hj > kGroundAboveM) {
            ++other;
            continue;
          }
          resid_.push_back(static_cast<float>(n2->dot(g.cast<double>() - q.cast<double>())));
          heights_.push_back(static_cast<float>(hj));
        }
      }
      double spread = 0;
      if (resid_.size() >= 5) {
        // Standard deviation, then again over the points within 2.5 of it of the mean.
        double s1 = 0, s2 = 0;
        for (float e : resid_) s1 += e, s2 += double(e) * e;
        const double n0 = static_cast<double>(resid_.size()), mean0 = s1 / n0;
        const double cut = 2.5 * std::sqrt(std::max(0.0, s2 / n0 - mean0 * mean0)) + 1e-6;
        double t1 = 0, t2 = 0;
        int nt = 0;
        for (float e : resid_) {
          if (std::abs(e - mean0) > cut) continue;
          t1 += e, t2 += double(e) * e, ++nt;
        }
        if (nt >= 3) spread = std::sqrt(std::max(0.0, t2 / nt - (t1 / nt) * (t1 / nt)));
      }
      const double upd_c = sum.norm() / k, dnv_c = (*n1 - *n2).norm() / 2.0;
      m.upd[cy * m.width + cx] = static_cast<float>(upd_c);
      m.var[cy * m.width + cx] = static_cast<float>(var_c);
      m.dnv[cy * m.width + cx] = static_cast<float>(dnv_c);
      if (l == Label::kFloor) {
        upd += upd_c;
        var += var_c;
        dnv += dnv_c;
        ++n;
      }
      // The sensor's share: its noise along the ray as seen across the surface, and the
      // depth quantisation.
      const double range = q.norm();
      const double along = std::abs(n2->dot(q.cast<double>() / range));
      const double sigma = SensorSigma(range) * along;
      const double step = cam.quant_m_per_m2 * range * range * along;
      m.noise_m[cy * m.width + cx] =
          static_cast<float>(std::sqrt(sigma * sigma + step * step / 12.0));
      // A window reaching a wall, a stair or a box is an edge, not ground to judge; so is one
      // spread beyond smooth ground's that holds two surfaces (a low box's top and the floor
      // behind it, a cable).
      const double smooth =
          std::hypot(p.rough_sigma_m, p.rough_noise_margin * m.noise_m[cy * m.width + cx]);
      if (spread > 0 && other * 10 <= static_cast<int>(resid_.size()) + other &&
          (spread <= smooth || !TwoSurfaces(heights_, smooth)))
        m.spread_m[cy * m.width + cx] = static_cast<float>(spread);
      const double px = z / fx;
      cell_area_[cy * m.width + cx] = kCell * kCell * px * px / std::max(0.3, along);
    }
  }
  // Rough: the median over a cell and its neighbours of the spread beyond the noise (with
  // its margin) exceeds rough_sigma_m (one cell's spread is itself noisy).
  for (int cy = 0; cy < m.height; ++cy) {
    for (int cx = 0; cx < m.width; ++cx) {
      if (!std::isfinite(m.spread_m[cy * m.width + cx])) continue;
      float ex[9];
      int ne = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= m.width || y >= m.height) continue;
          const float sp = m.spread_m[y * m.width + x],
                      no = static_cast<float>(p.rough_noise_margin) * m.noise_m[y * m.width + x];
          if (std::isfinite(sp)) ex[ne++] = std::sqrt(std::max(0.0f, sp * sp - no * no));
        }
      }
      if (ne < 4) continue;
      std::nth_element(ex, ex + ne / 2, ex + ne);
      m.rough[cy * m.width + cx] = ex[ne / 2] > p.rough_sigma_m;
    }
  }
  r.times.normals_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_normals)
          .count();
  if (n > 0) r.smoothness = {upd / n, var / n, dnv / n, n};

  // Patches: 4-connected rough cells; smaller than rough_min_area_m2 they are noise.
  visited_.assign(nc, 0);
  r.rough.clear();
  for (size_t c0 = 0; c0 < nc; ++c0) {
    if (!m.rough[c0] || visited_[c0]) continue;
    queue_.clear();
    queue_.push_back(static_cast<int>(c0));
    visited_[c0] = 1;
    double area = 0;
    for (size_t head = 0; head < queue_.size(); ++head) {
      const int c = queue_[head], x = c % m.width, y = c / m.width;
      area += cell_area_[c];
      const int nb[4] = {x > 0 ? c - 1 : -1, x + 1 < m.width ? c + 1 : -1, y > 0 ? c - m.width : -1,
                         y + 1 < m.height ? c + m.width : -1};
      for (int j : nb) {
        if (j < 0 || !m.rough[j] || visited_[j]) continue;
        visited_[j] = 1;
        queue_.push_back(j);
      }
    }
    if (area < p.rough_min_area_m2) {
      for (int c : queue_) m.rough[c] = 0;
      continue;
    }
    RoughReport rr;
    rr.area_m2 = area;
    rr.distance_m = std::numeric_limits<double>::infinity();
    rr.min_y_m = std::numeric_limits<double>::infinity();
    rr.max_y_m = -std::numeric_limits<double>::infinity();
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (int c : queue_) {
      const int u = (c % m.width) * kCell + kCell / 2, v = (c / m.width) * kCell + kCell / 2;
      const Eigen::Vector3f& q = G[static_cast<size_t>(v) * W + u];
      rr.distance_m = std::min(rr.distance_m, static_cast<double>(q.x()));
      rr.min_y_m = std::min(rr.min_y_m, static_cast<double>(q.y()));
      rr.max_y_m = std::max(rr.max_y_m, static_cast<double>(q.y()));
      centre += q.head<2>().cast<double>();
      rr.in_path = rr.in_path || (std::abs(q.y()) < kPathHalfWidthM && q.x() < kPathAheadM);
    }
    centre /= static_cast<double>(queue_.size());
    rr.bearing_rad = std::atan2(centre.y(), centre.x());
    r.rough.push_back(rr);
  }
  if (r.rough.empty()) return;
  std::sort(r.rough.begin(), r.rough.end(),
            [](const RoughReport& a, const RoughReport& b) { return a.distance_m < b.distance_m; });

  // Inside a patch, bumps, ramps and low objects are its unevenness: the ground there is
  // floor, and rough.
  auto in_patch = [&](size_t pixel) {
    const int u = static_cast<int>(pixel % W) / kCell, v = static_cast<int>(pixel / W) / kCell;
    if (u >= m.width || v >= m.height) return false;
    // The cell or one beside it: a tuft's pixels straddle cells.
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int x = u + du, y = v + dv;
        if (x >= 0 && y >= 0 && x < m.width && y < m.height && m.rough[y * m.width + x])
          return true;
      }
    }
    return false;
  };
  // Bumps and low objects: the report's list, by where they lie. A point of G is in a
  // patch when its pixel's cell (or one beside it) is rough.
  auto point_in_patch = [&](const Eigen::Vector3d& p_G) {
    const Eigen::Vector3d c_C = r.R_GC.transpose() * p_G;
    if (c_C.z() <= 0) return false;
    const double uu = cl.intrinsics.fx * c_C.x() / c_C.z() + cl.intrinsics.cx;
    const double vv = cl.intrinsics.fy * c_C.y() / c_C.z() + cl.intrinsics.cy;
    if (uu < 0 || vv < 0 || uu >= W || vv >= H) return false;
    return in_patch(static_cast<size_t>(vv) * W + static_cast<size_t>(uu));
  };
  // Its centre or a corner of its footprint on the ground.
  auto low_in_patch = [&](const ObstacleReport& o, double max_h) {
    if (o.height_m >= max_h) return false;
    const double zf = s.floor_z;
    return point_in_patch(o.center_G) || point_in_patch({o.min_G.x(), o.min_G.y(), zf}) ||
           point_in_patch({o.min_G.x(), o.max_G.y(), zf}) ||
           point_in_patch({o.max_G.x(), o.min_G.y(), zf}) ||
           point_in_patch({o.max_G.x(), o.max_G.y(), zf});
  };
  plane_rough_.assign(r.planes.size(), 0);
  plane_px_.assign(r.planes.size(), 0);
  for (size_t i = 0; i < s.seg.pixel_region.size(); ++i) {
    const int reg = s.seg.pixel_region[i];
    if (reg < 0 || r.planes[reg].cls != Label::kRamp) continue;
    ++plane_px_[reg];
    plane_rough_[reg] += in_patch(i);
  }
  bool ramp_changed = false;
  for (size_t k = 0; k < r.planes.size(); ++k) {
    // A ramp plane a third of whose pixels, or whose centre, lie in a patch: a facet of it.
    if (r.planes[k].cls == Label::kRamp && plane_px_[k] > 0 &&
        (3 * plane_rough_[k] >= plane_px_[k] || point_in_patch(r.planes[k].centroid_G))) {
      r.planes[k].cls = Label::kFloor;
      ramp_changed = true;
    }
  }
  std::erase_if(r.bumps, [&](const ObstacleReport& o) { return low_in_patch(o, 1e9); });
  std::erase_if(r.obstacles, [&](const ObstacleReport& o) { return low_in_patch(o, kLowObjectM); });
  for (size_t i = 0; i < r.labels.size(); ++i) {
    const auto l = static_cast<Label>(r.labels[i]);
    if ((l == Label::kBump || l == Label::kRamp || l == Label::kObstacle) && in_patch(i)) {
      const Eigen::Vector3f& q = G[i];
      if (std::isfinite(q.z()) && q.z() - s.floor_z < kLowObjectM)
        r.labels[i] = static_cast<uint8_t>(Label::kFloor);
    }
  }
  if (ramp_changed) {
    r.ramp = RampReport{};
    ReportRamp(ramps, s);
  }
}

}  // namespace wayfind::stack::internal
