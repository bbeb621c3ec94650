#include "wayfind/stack/stack.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "color_floor.h"
#include "stack_internal.h"

namespace wayfind::stack {

using internal::Fit;
using internal::PlaneFit;
using internal::Sums;

const char* LabelName(Label l) {
  switch (l) {
    case Label::kUnknown:
      return "unknown";
    case Label::kFloor:
      return "floor";
    case Label::kWall:
      return "wall";
    case Label::kCeiling:
      return "ceiling";
    case Label::kRamp:
      return "ramp";
    case Label::kStairTread:
      return "stair_tread";
    case Label::kStairRiser:
      return "stair_riser";
    case Label::kObstacle:
      return "obstacle";
    case Label::kBump:
      return "bump";
    case Label::kOther:
      return "other";
  }
  return "invalid";
}

PlaneMethod PlaneMethodFromName(const std::string& name) {
  if (name == "cells") return PlaneMethod::kCells;
  if (name == "ransac") return PlaneMethod::kRansac;
  if (name == "normals") return PlaneMethod::kNormals;
  throw std::invalid_argument("unknown plane method '" + name + "' (cells, ransac, normals)");
}

const char* PlaneMethodName(PlaneMethod m) {
  switch (m) {
    case PlaneMethod::kCells:
      return "cells";
    case PlaneMethod::kRansac:
      return "ransac";
    case PlaneMethod::kNormals:
      return "normals";
  }
  return "invalid";
}

std::string StackParams::Validate() const {
  if (const std::string e = preprocess.Validate(); !e.empty()) return "preprocess: " + e;
  if (cell_px < 4 || cell_px > 64) return "cell_px must be in [4, 64]";
  if (refine_passes < 1 || refine_passes > 5) return "refine_passes must be in [1, 5]";
  if (!(normal_radius_m > 0.005 && normal_radius_m < 0.5))
    return "normal_radius_m must be in (0.005, 0.5)";
  if (!(normal_max_curvature > 0 && normal_max_curvature <= 1 / 3.0))
    return "normal_max_curvature must be in (0, 1/3]";
  if (!(riser_min_m > 0 && riser_max_m > riser_min_m)) return "need 0 < riser_min_m < riser_max_m";
  if (!(voxel_m > 0.005 && voxel_m < 0.5)) return "voxel_m must be in (0.005, 0.5)";
  if (!(range_m > 0.5 && range_m <= 10)) return "range_m must be in (0.5, 10]";
  if (!(bump_max_m > bump_min_m && bump_min_m > 0)) return "need 0 < bump_min_m < bump_max_m";
  if (!(grid_cell_m >= 0.01 && grid_range_m / grid_cell_m <= 1000)) return "grid too fine";
  if (mask_cells < 1 || mask_cells > 61) return "mask_cells must be in [1, 61]";
  if (!(safety_distance_m > 0)) return "safety_distance_m must be positive";
  return {};
}

namespace {

// Floor within this height of the floor one stands on is ground one may reach (a landing
// above or below a ramp); other floors are levels seen across an edge.
constexpr double kNearLevel = 0.5;
// A level plane within this height of the floor is the floor one stands on.
constexpr double kFloorLevelTol = 0.04;

double Ms(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
}

Eigen::Matrix3d OpticalFromBody() {
  Eigen::Matrix3d R_KC;
  R_KC << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return R_KC;
}

}  // namespace

struct Stack::Impl {
  OrganizedCloud cloud;
  ColorFloorOutput color_out;
  std::vector<Eigen::Vector3f> pts_G;
  internal::Segmentation seg;
  std::vector<Sums> cell_sums;
  std::vector<int> cell_region;
  internal::NormalsWork normals_work;
  std::vector<uint16_t> voxel_count;
  std::vector<int> voxel_label;
  std::vector<float> grid_sum;
  std::vector<int> grid_n;
  std::vector<float> smooth_h;
  std::vector<uint8_t> stair_pixel;
  SceneReport report;
  std::vector<char> at_edge;                    // per region: reaches the image's top or side
  std::vector<uint8_t> ramp_cell;               // per grid cell: holds ramp points
  std::vector<float> floor_x, below_z;          // drop-offs
  std::vector<uint8_t> grid_hard, grid_ground;  // terrain
  std::vector<float> grid_filled;
  std::vector<int> grid_comp, grid_seen, grid_stack;
  // Stairs going up seen lately: their riser and when (a landing stays floor from on them).
  double recent_up_riser_m = 0;
  int64_t recent_up_stamp_ns = 0;
};

Stack::Stack(const StackParams& params) : params_(params), impl_(std::make_unique<Impl>()) {
  if (const std::string e = params.Validate(); !e.empty()) {
    throw std::invalid_argument("stack parameters: " + e);
  }
}

Stack::~Stack() = default;

const std::vector<Eigen::Vector3f>& Stack::cloud_G() const { return impl_->pts_G; }

namespace stages {

// ---- Stage 2: levelling ----
// With an attitude sample: R_GC = Ry(pitch) Rx(roll) R_KC (the guide paper's Formula 1 with
// the yaw left out, since G keeps the camera's heading). Without: the floor's normal is up.
Eigen::Matrix3d LevelFromImu(const sensors::ImuSample& s) {
  Eigen::Vector3d rpy;
  if (s.rpy_rad) {
    rpy = *s.rpy_rad;
  } else {
    const Eigen::Vector2d t = sensors::TiltFromAccel(s.accel_mps2);
    rpy = {t[0], t[1], 0};
  }
  const Eigen::Matrix3d R_GK = (Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  return R_GK * OpticalFromBody();
}

Eigen::Matrix3d LevelFromUp(const Eigen::Vector3d& up_C) {
  const Eigen::Vector3d z = up_C.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - z.z() * z;  // optical axis, horizontal
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY().cross(z);
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  return R;
}

}  // namespace stages

const SceneReport& Stack::Process(const sensors::RgbdFrame& frame,
                                  const std::optional<sensors::ImuSample>& imu) {
  using Clock = std::chrono::steady_clock;
  const auto t_all = Clock::now();
  Impl& m = *impl_;
  SceneReport& r = m.report;
  const StackParams& P = params_;
  r = SceneReport{};
  r.stamp_ns = frame.stamp_ns;

  // ---- 1. Pre-processing ----
  auto t = Clock::now();
  if (frame.depth.empty() || frame.depth.width <= 0) {
    r.status = "frame empty";
    return r;
  }
  if (const std::string e = frame.intrinsics.Validate(); !e.empty()) {
    r.status = "bad intrinsics: " + e;
    return r;
  }
  if (frame.depth.width != frame.intrinsics.width ||
      frame.depth.height != frame.intrinsics.height ||
      frame.depth.mm.size() != static_cast<size_t>(frame.depth.width) * frame.depth.height) {
    r.status = "depth image does not match the intrinsics";
    return r;
  }
  DepthToCloud(frame.depth, frame.intrinsics, P.preprocess, m.cloud);
  r.times.preprocess_ms = Ms(t);
  const OrganizedCloud& cl = m.cloud;
  const size_t N = cl.points_C.size();
  r.label_width = cl.width;
  r.label_height = cl.height;
  r.labels.assign(N, 0);
  if (cl.valid < static_cast<int>(N / 50)) {
    r.status = cl.valid == 0 ? "no depth readings" : "too few depth readings";
    r.times.total_ms = Ms(t_all);
    return r;
  }

  // ---- 4. Planes (in C; rotation-free) ----
  t = Clock::now();
  Eigen::Vector3d up_C = Eigen::Vector3d::Zero();
  if (imu) up_C = stages::LevelFromImu(*imu).transpose() * Eigen::Vector3d::UnitZ();
  if (P.method == PlaneMethod::kRansac) {
    internal::SegmentRansac(cl, P, m.seg);
  } else if (P.method == PlaneMethod::kNormals) {
    internal::SegmentNormals(cl, P, imu ? &up_C : nullptr, m.normals_work, m.seg);
  } else {
    internal::SegmentCells(cl, P, imu ? &up_C : nullptr, m.seg, m.cell_sums, m.cell_region);
  }
  std::vector<PlaneFit> fits;
  fits.reserve(m.seg.regions.size());
  for (const auto& s : m.seg.regions) fits.push_back(Fit(s));
  r.times.planes_ms = Ms(t);

  // ---- 2. Levelling ----
  t = Clock::now();
  if (imu) {
    r.R_GC = stages::LevelFromImu(*imu);
    r.tilt_from_imu = true;
  } else {
    // The largest plane facing up-ish (within 60 deg of the image's up, -y of C).
    double best = 0;
    int fi = -1;
    for (size_t i = 0; i < fits.size(); ++i) {
      const double c = -fits[i].normal.y();
      if (c > 0.5 && m.seg.regions[i].n > best) {
        best = m.seg.regions[i].n;
        fi = static_cast<int>(i);
      }
    }
    if (fi < 0) {
      r.status = "tilt unknown: no attitude sample and no floor plane";
      r.times.total_ms = Ms(t_all);
      return r;
    }
    r.R_GC = stages::LevelFromUp(fits[fi].normal);
  }
  const Eigen::Matrix3f Rf = r.R_GC.cast<float>();
  m.pts_G.resize(N);
  for (size_t i = 0; i < N; ++i) m.pts_G[i] = Rf * cl.points_C[i];  // NaN stays NaN
  r.times.level_ms = Ms(t);

  // ---- Plane statistics and classes in G ----
  t = Clock::now();
  const size_t R = fits.size();
  r.planes.resize(R);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < R; ++i) {
    Plane& pl = r.planes[i];
    pl.normal_G = r.R_GC * fits[i].normal;
    pl.d = fits[i].d;
    pl.centroid_G = r.R_GC * fits[i].mean;
    pl.rms_m = std::sqrt(fits[i].mse);
    pl.pixels = 0;
    pl.min_G = Eigen::Vector3d::Constant(1e9);
    pl.max_G = Eigen::Vector3d::Constant(-1e9);
  }
  std::vector<char>& at_edge = m.at_edge;  // the region reaches the image's top or side
  at_edge.assign(R, 0);
  for (size_t i = 0; i < N; ++i) {
    const int reg = m.seg.pixel_region[i];
    if (reg < 0) continue;
    Plane& pl = r.planes[reg];
    const Eigen::Vector3d q = m.pts_G[i].cast<double>();
    pl.min_G = pl.min_G.cwiseMin(q);
    pl.max_G = pl.max_G.cwiseMax(q);
    ++pl.pixels;
    const size_t u = i % cl.width;
    if (i < 3 * static_cast<size_t>(cl.width) || u < 3 || u + 3 >= static_cast<size_t>(cl.width))
      at_edge[reg] = 1;
  }
  const double cos_h = std::cos(P.horizontal_deg * M_PI / 180);
  const double sin_v = std::sin(P.vertical_deg * M_PI / 180);
  auto tilt_deg = [](const Plane& pl) {
    return std::acos(std::min(1.0, std::abs(pl.normal_G.z()))) * 180 / M_PI;
  };
  // A region is a plane only if its points lie on it within the sensor's noise (a curved
  // surface such as a person grows into a region of many nearly-planar cells).
  std::vector<char> planar(R, 1);
  for (size_t i = 0; i < R; ++i) {
    const double z = fits[i].mean.z();
    const double allowed =
        std::max(0.008, 2.0 * internal::SensorSigma(z) + 0.3 * P.quant_m_per_m2 * z * z);
    if (r.planes[i].rms_m > allowed) planar[i] = 0;
  }
  // With an expected camera height (a worn or mounted camera), only a plane near it is the
  // floor the user stands on; when none is in view (the floor right ahead is below the image
  // as one nears a stair) the floor is taken at the expected height, so that levels keep
  // their meaning. Without one, the largest plane below the camera is the floor.
  int floor = -1;
  for (size_t i = 0; i < R; ++i) {
    const Plane& pl = r.planes[i];
    if (!planar[i] || std::abs(pl.normal_G.z()) < cos_h || pl.centroid_G.z() > -0.3 ||
        pl.pixels < 50)
      continue;
    if (P.camera_height_m > 0 && std::abs(-pl.centroid_G.z() - P.camera_height_m) > 0.1) continue;
    if (floor < 0 || pl.pixels > r.planes[floor].pixels) floor = static_cast<int>(i);
  }
  double floor_z = nan;
  if (floor >= 0) {
    floor_z = r.planes[floor].centroid_G.z();
    r.floor_found = true;
    r.camera_height_m = -floor_z;
  } else if (P.camera_height_m > 0 && r.tilt_from_imu) {
    floor_z = -P.camera_height_m;
    r.floor_found = true;
    r.floor_assumed = true;
    r.camera_height_m = P.camera_height_m;
  }
  for (size_t i = 0; i < R; ++i) {
    Plane& pl = r.planes[i];
    const double tl = tilt_deg(pl);
    const Eigen::Vector2d ext_xy = (pl.max_G - pl.min_G).head<2>();
    pl.height_m = r.floor_found ? pl.centroid_G.z() - floor_z : nan;
    if (!planar[i]) {
      pl.cls = Label::kUnknown;
    } else if (std::abs(pl.normal_G.z()) >= cos_h) {
      if (r.floor_found && std::abs(pl.height_m) < kFloorLevelTol) {  // at the floor's level
        pl.cls = Label::kFloor;
      } else if (pl.centroid_G.z() > 0.3) {
        pl.cls = Label::kCeiling;
      } else {
        pl.cls = Label::kOther;  // stair treads are decided below
      }
    } else if (std::abs(pl.normal_G.z()) <= sin_v) {
      // Walls are wide; a narrow vertical patch (a person, a post, a box face) is an object,
      // unless it runs along the way, rising from the floor out of the view's top or side: the
      // part of a side wall in sight. (Objects in the way face the camera.)
      const double span = (pl.max_G - pl.min_G).head<2>().norm();
      const bool side_wall = at_edge[i] && r.floor_found && pl.min_G.z() - floor_z < 0.3 &&
                             std::abs(pl.normal_G.y()) > 2 * std::abs(pl.normal_G.x());
      pl.cls = span >= 0.8 || side_wall ? Label::kWall : Label::kOther;  // risers: below
    } else if (tl >= P.ramp_min_deg && tl <= P.ramp_max_deg && r.floor_found &&
               pl.min_G.z() - floor_z < 0.3 && pl.max_G.z() - floor_z > -0.3 &&
               std::max(ext_xy.x(), ext_xy.y()) > 0.5 && std::min(ext_xy.x(), ext_xy.y()) > 0.3) {
      // A ramp is a surface one can use: half a metre across at least (ADA: 36 in wide), and
      // 0.3 m along (a 1:8 ramp of 75 mm runs 0.6 m); tilted strips where the floor meets a
      // wall or an object are not.
      pl.cls = Label::kRamp;
    } else {
      pl.cls = Label::kOther;
    }
  }
  r.times.planes_ms += Ms(t);
  if (!r.floor_found) {
    r.status = "no floor found";
  }

  // ---- 5. Stairs: height histogram in a lane ahead, checked against the step planes ----
  t = Clock::now();
  std::vector<uint8_t>& stair_pixel_ = m.stair_pixel;
  stair_pixel_.assign(N, 0);
  if (r.floor_found) {
    constexpr double kBin = 0.01;
    constexpr int kHalf = 160;  // +-1.6 m around the floor
    std::vector<double> hist(2 * kHalf + 1, 0.0);
    // The histogram is of heights of level surfaces (the guide paper's): not of vertical
    // planes (walls, risers, the pieces at a wall's foot, object faces), whose points pile up
    // at every height, nor of the ceiling. Unfitted pixels count (far treads are too thin to
    // fit as planes).
    auto on_level_surface = [&](size_t i) {
      const int reg = m.seg.pixel_region[i];
      return reg < 0 ||
             (std::abs(r.planes[reg].normal_G.z()) > sin_v && r.planes[reg].cls != Label::kCeiling);
    };
    for (size_t i = 0; i < N; ++i) {
      const Eigen::Vector3f& q = m.pts_G[i];
      if (!std::isfinite(q.z()) || q.x() < 0.3 || q.x() > P.range_m ||
          std::abs(q.y()) > P.stair_lane_m)
        continue;
      if (!on_level_surface(i)) continue;
      const int b = static_cast<int>(std::lround((q.z() - floor_z) / kBin)) + kHalf;
      if (b >= 0 && b < static_cast<int>(hist.size())) hist[b] += 1;
    }
    // Gaussian smoothing (sigma 1.5 bins), then peaks.
    std::vector<double> sm(hist.size(), 0.0);
    for (int i = 0; i < static_cast<int>(hist.size()); ++i) {
      double acc = 0, w = 0;
      for (int k = -4; k <= 4; ++k) {
        const int j = i + k;
        if (j < 0 || j >= static_cast<int>(hist.size())) continue;
        const double g = std::exp(-0.5 * k * k / 2.25);
        acc += g * hist[j];
        w += g;
      }
      sm[i] = acc / w;
    }
    double total = 0;
    for (double h : hist) total += h;
    std::vector<double> peaks;  // heights above the floor
    for (int i = 1; i + 1 < static_cast<int>(sm.size()); ++i) {
      if (sm[i] >= sm[i - 1] && sm[i] > sm[i + 1] && sm[i] > std::max(8.0, 0.002 * total)) {
        peaks.push_back((i - kHalf) * kBin);
      }
    }
    // Walk the levels up and down from the floor in riser-sized steps.
    // When the floor is assumed (out of view, as one stands right before or on stairs going
    // up), the first levels may be hidden below the image too: the walk may then begin up to
    // kMaxHidden + 1 risers up, and `skipped` counts the hidden levels.
    constexpr int kMaxHidden = 3;
    auto chain = [&](int sign, int& skipped) {
      std::vector<double> levels;
      double last = 0;
      skipped = 0;
      for (int guard = 0; guard < 30; ++guard) {
        double best = 0;
        bool found = false;
        for (double pk : peaks) {
          const double dz = sign * (pk - last);
          // Hidden first levels: the fewest risers of a valid height that make up dz.
          const int hidden = static_cast<int>(std::ceil(dz / P.riser_max_m - 1e-9)) - 1;
          const bool gap = levels.empty() && r.floor_assumed && hidden >= 1 &&
                           hidden <= kMaxHidden && dz / (hidden + 1) >= P.riser_min_m;
          if ((dz >= P.riser_min_m && dz <= P.riser_max_m) || gap) {
            if (!levels.empty()) {
              const double prev = levels.size() >= 2
                                      ? std::abs(levels.back() - levels[levels.size() - 2])
                                      : std::abs(levels.back()) / (1 + skipped);
              if (std::abs(dz - prev) > 0.04) continue;
            }
            if (!found || std::abs(pk - last) < std::abs(best - last)) {
              best = pk;
              found = true;
            }
          }
        }
        if (!found) break;
        if (levels.empty() && sign * best > P.riser_max_m)
          skipped = static_cast<int>(std::ceil(sign * best / P.riser_max_m - 1e-9)) - 1;
        levels.push_back(best);
        last = best;
      }
      return levels;
    };
    int skipped_up = 0, skipped_down = 0;
    const std::vector<double> up = chain(+1, skipped_up), down = chain(-1, skipped_down);
    const bool is_up = up.size() >= down.size();
    const std::vector<double>& lv = is_up ? up : down;
    const int skipped = is_up ? skipped_up : skipped_down;
    // Each level must be a horizontal plane in the lane.
    std::vector<int> level_plane(lv.size(), -1);
    for (size_t k = 0; k < lv.size(); ++k) {
      for (size_t i = 0; i < R; ++i) {
        const Plane& pl = r.planes[i];
        if (std::abs(pl.normal_G.z()) < cos_h || pl.cls == Label::kCeiling) continue;
        if (std::abs(pl.height_m - lv[k]) > 0.03) continue;
        if (level_plane[k] < 0 || pl.pixels > r.planes[level_plane[k]].pixels)
          level_plane[k] = static_cast<int>(i);
      }
    }
    // A level counts when a horizontal plane lies at it or its peak is strong: far treads are
    // too thin in the image to fit as planes, but their points still pile up at one height.
    auto peak_mass = [&](double h) {
      const int b = static_cast<int>(std::lround(h / kBin)) + kHalf;
      double acc = 0;
      for (int k = -2; k <= 2; ++k) {
        if (b + k >= 0 && b + k < static_cast<int>(hist.size())) acc += hist[b + k];
      }
      return acc;
    };
    size_t supported = 0;
    while (supported < lv.size() && (level_plane[supported] >= 0 ||
                                     peak_mass(lv[supported]) >= std::max(60.0, 0.01 * total))) {
      ++supported;
    }
    // Stairs going up always show risers facing the camera: at least one vertical plane
    // spanning about one riser within the stair's heights.
    if (supported >= 2 && is_up) {
      bool riser = false;
      for (const auto& pl : r.planes) {
        if (std::abs(pl.normal_G.z()) > sin_v || pl.cls == Label::kUnknown) continue;
        const double zlo = pl.min_G.z() - floor_z, zhi = pl.max_G.z() - floor_z;
        riser = riser || (zlo > -0.05 && zhi < lv[supported - 1] + 0.05 &&
                          zhi - zlo < P.riser_max_m + 0.06 && zhi - zlo > 0.5 * P.riser_min_m);
      }
      if (!riser) supported = 0;
    }
    if (supported >= 2) {
      StairReport& st = r.stairs;
      st.found = true;
      st.up = is_up;
      st.steps = static_cast<int>(supported) + skipped;
      // Per level, from the lane's points at its height: extent and mean height.
      struct LevelStats {
        double xmin = 1e9, xmax = -1e9, ysum = 0, hsum = 0;
        int n = 0;
      };
      std::vector<LevelStats> ls(supported);
      for (size_t i = 0; i < N; ++i) {
        const Eigen::Vector3f& q = m.pts_G[i];
        if (!std::isfinite(q.z()) || q.x() < 0.3 || q.x() > P.range_m ||
            std::abs(q.y()) > P.stair_lane_m)
          continue;
        if (!on_level_surface(i)) continue;
        const double h = q.z() - floor_z;
        for (size_t k = 0; k < supported; ++k) {
          if (std::abs(h - lv[k]) > 0.025) continue;
          LevelStats& L = ls[k];
          L.xmin = std::min<double>(L.xmin, q.x());
          L.xmax = std::max<double>(L.xmax, q.x());
          L.ysum += q.y();
          L.hsum += h;
          ++L.n;
        }
      }
      // Riser: least squares through the floor of level heights (planes where fitted).
      double num = 0, den = 0;
      for (size_t k = 0; k < supported; ++k) {
        const double h = level_plane[k] >= 0 ? r.planes[level_plane[k]].height_m
                                             : ls[k].hsum / std::max(1, ls[k].n);
        const double idx = static_cast<double>(k + 1 + skipped);
        num += idx * std::abs(h);
        den += idx * idx;
      }
      st.riser_m = num / den;
      for (size_t k = 0; k < supported; ++k) {
        if (level_plane[k] >= 0) r.planes[level_plane[k]].cls = Label::kStairTread;
      }
      // Risers: vertical planes spanning about one riser within the stair's height range.
      const double lo = std::min(0.0, lv[supported - 1]) - 0.05,
                   hi = std::max(0.0, lv[supported - 1]) + 0.05;
      for (auto& pl : r.planes) {
        if (std::abs(pl.normal_G.z()) > sin_v || pl.cls == Label::kUnknown) continue;
        const double zlo = pl.min_G.z() - floor_z, zhi = pl.max_G.z() - floor_z;
        if (zlo >= lo && zhi <= hi && zhi - zlo < P.riser_max_m + 0.06) pl.cls = Label::kStairRiser;
      }
      // Edges: up - where each level begins (its nearest x); down - where each ends (its
      // farthest x), the first being where the floor ends.
      std::vector<double> edges;
      if (is_up) {
        for (size_t k = 0; k < supported; ++k) edges.push_back(ls[k].xmin);
        st.distance_m = edges.front();
      } else {
        double fmax = -1e9;
        for (size_t i = 0; i < N; ++i) {
          const Eigen::Vector3f& q = m.pts_G[i];
          if (!std::isfinite(q.z()) || std::abs(q.y()) > 0.5 || q.x() > P.range_m) continue;
          if (std::abs(q.z() - floor_z) < 0.025) fmax = std::max<double>(fmax, q.x());
        }
        edges.push_back(fmax);
        for (size_t k = 0; k + 1 < supported; ++k) edges.push_back(ls[k].xmax);
        st.distance_m = fmax > 0 ? fmax : ls[0].xmin;
      }
      std::vector<double> diffs;
      for (size_t k = 1; k < edges.size(); ++k) {
        const double dd = edges[k] - edges[k - 1];
        if (dd > 0.2 && dd < 0.5) diffs.push_back(dd);
      }
      if (!diffs.empty()) {
        std::nth_element(diffs.begin(), diffs.begin() + diffs.size() / 2, diffs.end());
        st.tread_m = diffs[diffs.size() / 2];
      }
      // Hidden first levels: their edges lie a tread each nearer than the first one seen.
      if (skipped && is_up)
        st.distance_m =
            std::max(0.0, st.distance_m - skipped * (st.tread_m > 0 ? st.tread_m : 0.29));
      st.bearing_rad = std::atan2(ls[0].ysum / std::max(1, ls[0].n), std::max(0.1, st.distance_m));
      // Pixels of the stair by height: at a level - tread; between levels - riser.
      const double xs0 = is_up ? ls[0].xmin - 0.05 : st.distance_m - 0.05;
      double xs1 = 0;
      for (const auto& L : ls) xs1 = std::max(xs1, L.xmax);
      for (size_t i = 0; i < N; ++i) {
        const Eigen::Vector3f& q = m.pts_G[i];
        if (!std::isfinite(q.z()) || q.x() < xs0 || q.x() > xs1 + 0.05 ||
            std::abs(q.y()) > P.stair_lane_m)
          continue;
        const int reg = m.seg.pixel_region[i];
        if (reg >= 0 && (r.planes[reg].cls == Label::kWall || r.planes[reg].cls == Label::kCeiling))
          continue;
        const double h = q.z() - floor_z;
        if (is_up ? (h < 0.03 || h > lo + hi + 0.05) : (h > -0.03 || h < lo - 0.05)) continue;
        bool at_level = false;
        for (size_t k = 0; k < supported; ++k) at_level = at_level || std::abs(h - lv[k]) < 0.025;
        stair_pixel_[i] = at_level ? static_cast<uint8_t>(Label::kStairTread)
                                   : static_cast<uint8_t>(Label::kStairRiser);
      }
      // A level much deeper than a tread is a landing: floor at another level.
      for (size_t k = 0; k < supported; ++k) {
        if (ls[k].xmax - ls[k].xmin < 0.6 || (is_up && k + 1 < supported)) continue;
        for (size_t i = 0; i < N; ++i) {
          if (stair_pixel_[i] != static_cast<uint8_t>(Label::kStairTread)) continue;
          if (std::abs(m.pts_G[i].z() - floor_z - lv[k]) < 0.025)
            stair_pixel_[i] = static_cast<uint8_t>(Label::kFloor);
        }
      }
    }
  }
  if (r.stairs.found && r.stairs.up && r.stairs.riser_m > 0) {
    m.recent_up_riser_m = r.stairs.riser_m;
    m.recent_up_stamp_ns = frame.stamp_ns;
  }
  // Horizontal planes that are neither floor nor treads nor ceiling stay "other".
  r.times.stairs_ms = Ms(t);

  // ---- Ramps ----
  {
    int best = -1;
    for (size_t i = 0; i < R; ++i) {
      if (r.planes[i].cls == Label::kRamp &&
          (best < 0 || r.planes[i].pixels > r.planes[best].pixels)) {
        best = static_cast<int>(i);
      }
    }
    if (best >= 0 && r.planes[best].pixels > 200) {
      const Plane& pl = r.planes[best];
      Eigen::Vector3d n = pl.normal_G;
      if (n.z() < 0) n = -n;
      RampReport& rp = r.ramp;
      rp.found = true;
      rp.slope_deg = std::acos(std::min(1.0, n.z())) * 180 / M_PI;
      // Height rises along -n's horizontal part; up when that points away from the camera.
      const Eigen::Vector2d rise(-n.x(), -n.y());
      rp.up = rise.dot(pl.centroid_G.head<2>()) > 0;
      rp.distance_m = std::max(0.0, pl.min_G.x());
      rp.bearing_rad = std::atan2(pl.centroid_G.y(), pl.centroid_G.x());
    }
  }

  // Other large level planes near the floor's height (a landing above a ramp, the corridor
  // beyond it) or below it (the floor at the foot of stairs, the track below a platform) are
  // floor too, at another level; it is ground one can reach only within kNearLevel.
  if (r.floor_found) {
    for (auto& pl : r.planes) {
      if (pl.cls != Label::kOther || std::abs(pl.normal_G.z()) < cos_h) continue;
      const Eigen::Vector3d ext = pl.max_G - pl.min_G;
      if (pl.height_m < kNearLevel && pl.height_m > -3.0 && ext.x() > 0.6 && ext.y() > 0.6)
        pl.cls = Label::kFloor;
      // On stairs going up, seen within the last 3 s, with the floor underfoot out of view: a
      // wide level plane a whole number of those risers up is the landing, not an obstacle
      // (a table is not at a multiple of the riser the user just climbed).
      const double riser = m.recent_up_riser_m;
      if (pl.cls == Label::kOther && r.floor_assumed && riser > 0 &&
          frame.stamp_ns - m.recent_up_stamp_ns < 3'000'000'000LL && ext.y() > 0.8 &&
          ext.x() > 0.3 && pl.height_m > 0.5 * riser) {
        const double k = std::round(pl.height_m / riser);
        if (k >= 1 && k <= 8 && std::abs(pl.height_m - k * riser) < 0.03) pl.cls = Label::kFloor;
      }
    }
  }
  // Pixel labels from the planes, and the stair's pixels by height.
  for (size_t i = 0; i < N; ++i) {
    const int reg = m.seg.pixel_region[i];
    if (reg >= 0) r.labels[i] = static_cast<uint8_t>(r.planes[reg].cls);
    if (m.stair_pixel[i]) r.labels[i] = m.stair_pixel[i];
  }

  // ---- 6. Obstacles: voxel grid, pass-through, floor removal, Euclidean clusters, boxes ----
  t = Clock::now();
  if (r.floor_found) {
    const double vs = P.voxel_m;
    const int nx = static_cast<int>(std::ceil(P.range_m / vs)),
              ny = static_cast<int>(std::ceil(5.0 / vs)),
              nz = static_cast<int>(std::ceil(2.0 / vs));
    const size_t nv = static_cast<size_t>(nx) * ny * nz;
    m.voxel_count.assign(nv, 0);
    m.voxel_label.assign(nv, -1);
    // Points near a classified plane (within its extent) are that surface, not an obstacle.
    std::vector<const Plane*> surfaces;
    for (const auto& pl : r.planes) {
      if (pl.cls != Label::kUnknown && pl.cls != Label::kOther && pl.cls != Label::kCeiling)
        surfaces.push_back(&pl);
    }
    auto voxel_of = [&](const Eigen::Vector3f& q) -> long {
      const int ix = static_cast<int>(q.x() / vs), iy = static_cast<int>((q.y() + 2.5) / vs),
                iz = static_cast<int>((q.z() - floor_z) / vs);
      if (q.x() < 0 || ix >= nx || iy < 0 || iy >= ny || iz < 0 || iz >= nz) return -1;
      return (static_cast<long>(iz) * ny + iy) * nx + ix;
    };
    auto candidate = [&](size_t i) {
      const Eigen::Vector3f& q = m.pts_G[i];
      if (!std::isfinite(q.z()) || q.x() < 0.2 || q.x() > P.range_m) return false;  // pass-through
      const double h = q.z() - floor_z;
      if (h < P.bump_min_m || h > 2.0) return false;
      const uint8_t l = r.labels[i];
      // Floor removal; floor points clearly above the floor plane (beyond its noise) stay, so
      // that a cable or a threshold shows up as a bump.
      if (l == static_cast<uint8_t>(Label::kFloor)) {
        // The depth noise runs along the ray: its share in height is |z| / range.
        const double range = q.norm();
        if (h <
            std::max(P.bump_min_m, 2.5 * internal::SensorSigma(range) * std::abs(q.z()) / range))
          return false;
      } else if (l != 0 && l != static_cast<uint8_t>(Label::kOther)) {
        return false;
      }
      const Eigen::Vector3d qd = q.cast<double>();
      for (const Plane* w : surfaces) {
        // A floor point was weighed against the floor one stands on above, with the noise
        // in height; other levels still take their own points.
        if (w->cls == Label::kFloor && std::abs(w->height_m) < kFloorLevelTol &&
            l == static_cast<uint8_t>(Label::kFloor))
          continue;
        if ((qd.array() < w->min_G.array() - 0.1).any() ||
            (qd.array() > w->max_G.array() + 0.1).any())
          continue;
        const double tol = std::max(0.03, 3 * internal::SensorSigma(qd.x()));
        if (std::abs(w->normal_G.dot(qd) + w->d) < tol) return false;  // G shares C's origin
      }
      return true;
    };
    for (size_t i = 0; i < N; ++i) {
      if (!candidate(i)) continue;
      const long v = voxel_of(m.pts_G[i]);
      if (v >= 0 && m.voxel_count[v] < 65535) ++m.voxel_count[v];
    }
    // Connected voxels (26-neighbourhood) form clusters.
    std::vector<ObstacleReport> clusters;
    std::vector<int> cluster_voxels;
    std::deque<long> q;
    for (size_t v0 = 0; v0 < nv; ++v0) {
      if (m.voxel_count[v0] < 2 || m.voxel_label[v0] >= 0) continue;
      const int id = static_cast<int>(clusters.size());
      ObstacleReport ob;
      ob.min_G = Eigen::Vector3d::Constant(1e9);
      ob.max_G = Eigen::Vector3d::Constant(-1e9);
      int voxels = 0;
      m.voxel_label[v0] = id;
      q.assign(1, static_cast<long>(v0));
      while (!q.empty()) {
        const long v = q.front();
        q.pop_front();
        ++voxels;
        ob.points += m.voxel_count[v];
        const int ix = static_cast<int>(v % nx), iy = static_cast<int>((v / nx) % ny),
                  iz = static_cast<int>(v / (static_cast<long>(nx) * ny));
        const Eigen::Vector3d lo(ix * vs, iy * vs - 2.5, iz * vs + floor_z);
        ob.min_G = ob.min_G.cwiseMin(lo);
        ob.max_G = ob.max_G.cwiseMax(lo + Eigen::Vector3d::Constant(vs));
        for (int dz = -1; dz <= 1; ++dz) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const int x = ix + dx, y = iy + dy, z = iz + dz;
              if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) continue;
              const long w = (static_cast<long>(z) * ny + y) * nx + x;
              if (m.voxel_count[w] < 2 || m.voxel_label[w] >= 0) continue;
              m.voxel_label[w] = id;
              q.push_back(w);
            }
          }
        }
      }
      clusters.push_back(ob);
      cluster_voxels.push_back(voxels);
    }
    // Boxes from the cluster's points (tighter than voxel bounds), then labels.
    std::vector<Eigen::Vector3d> lo(clusters.size(), Eigen::Vector3d::Constant(1e9)),
        hi(clusters.size(), Eigen::Vector3d::Constant(-1e9));
    for (size_t i = 0; i < N; ++i) {
      if (!candidate(i)) continue;
      const long v = voxel_of(m.pts_G[i]);
      if (v < 0 || m.voxel_label[v] < 0) continue;
      const int c = m.voxel_label[v];
      lo[c] = lo[c].cwiseMin(m.pts_G[i].cast<double>());
      hi[c] = hi[c].cwiseMax(m.pts_G[i].cast<double>());
    }
    // The stairs' own footprint: what lies there is part of the stair.
    Eigen::Vector3d stair_lo = Eigen::Vector3d::Constant(1e9),
                    stair_hi = Eigen::Vector3d::Constant(-1e9);
    for (const auto& pl : r.planes) {
      if (pl.cls == Label::kStairTread || pl.cls == Label::kStairRiser) {
        stair_lo = stair_lo.cwiseMin(pl.min_G);
        stair_hi = stair_hi.cwiseMax(pl.max_G);
      }
    }
    std::vector<int> kind(clusters.size(), 0);  // 0 drop, 1 bump, 2 obstacle
    for (size_t c = 0; c < clusters.size(); ++c) {
      if (cluster_voxels[c] < P.min_cluster_voxels) continue;
      const Eigen::Vector3d mid = (lo[c] + hi[c]) / 2;
      if (r.stairs.found && (mid.array() > stair_lo.array() - 0.1).all() &&
          (mid.array() < stair_hi.array() + 0.1).all())
        continue;
      // Beyond the first edge of stairs going up, across their width, lies more stair.
      if (r.stairs.found && r.stairs.up && lo[c].x() > r.stairs.distance_m - 0.1 &&
          lo[c].y() > stair_lo.y() - 0.1 && hi[c].y() < stair_hi.y() + 0.1)
        continue;
      ObstacleReport ob = clusters[c];
      ob.min_G = lo[c];
      ob.max_G = hi[c];
      ob.center_G = (lo[c] + hi[c]) / 2;
      ob.height_m = hi[c].z() - floor_z;
      ob.width_m = hi[c].y() - lo[c].y();
      ob.distance_m = std::max(0.0, lo[c].x());
      ob.bearing_rad = std::atan2(ob.center_G.y(), ob.center_G.x());
      if (ob.height_m < P.bump_max_m) {
        kind[c] = 1;
        r.bumps.push_back(ob);
      } else {
        kind[c] = 2;
        r.obstacles.push_back(ob);
      }
    }
    for (size_t i = 0; i < N; ++i) {
      if (!candidate(i)) continue;
      const long v = voxel_of(m.pts_G[i]);
      if (v < 0 || m.voxel_label[v] < 0) continue;
      const int k = kind[m.voxel_label[v]];
      if (k == 1) r.labels[i] = static_cast<uint8_t>(Label::kBump);
      if (k == 2) r.labels[i] = static_cast<uint8_t>(Label::kObstacle);
    }
    auto by_distance = [](const ObstacleReport& a, const ObstacleReport& b) {
      return a.distance_m < b.distance_m;
    };
    std::sort(r.obstacles.begin(), r.obstacles.end(), by_distance);
    std::sort(r.bumps.begin(), r.bumps.end(), by_distance);
  }
  r.times.obstacles_ms = Ms(t);

  // ---- Drop-offs: the floor ends ahead and the ground beyond lies lower ----
  if (r.floor_found) {
    std::vector<float>& fx = m.floor_x;
    fx.clear();
    for (size_t i = 0; i < N; ++i) {
      if (r.labels[i] != static_cast<uint8_t>(Label::kFloor)) continue;
      const Eigen::Vector3f& q = m.pts_G[i];
      if (std::abs(q.y()) < 0.4 && q.x() > 0 && q.z() - floor_z > -kNearLevel) fx.push_back(q.x());
    }
    // Ground below the floor's level beyond where the floor ends (`edge`).
    std::vector<float>& below = m.below_z;
    below.clear();
    double edge = 0;
    if (!fx.empty()) {
      const size_t k = fx.size() * 98 / 100;
      std::nth_element(fx.begin(), fx.begin() + k, fx.end());
      edge = fx[k];
      for (size_t i = 0; i < N; ++i) {
        const Eigen::Vector3f& q = m.pts_G[i];
        if (!std::isfinite(q.z()) || std::abs(q.y()) > 0.4) continue;
        if (q.x() > edge - 0.05 && q.x() < edge + 2.0 && q.z() < floor_z - 0.08)
          below.push_back(q.z());
      }
    } else if (r.floor_assumed) {
      // The floor one stands on is out of view, yet ground far below it is in view: the edge
      // may be anywhere up to the floor's first visible point, so it is reported right here.
      for (size_t i = 0; i < N; ++i) {
        const Eigen::Vector3f& q = m.pts_G[i];
        if (!std::isfinite(q.z()) || std::abs(q.y()) > 0.4 || q.x() <= 0 || q.x() > P.range_m ||
            q.z() > floor_z - 0.08 || r.labels[i] == static_cast<uint8_t>(Label::kRamp))
          continue;
        below.push_back(q.z());
      }
    }
    if (below.size() > 30) {
      std::nth_element(below.begin(), below.begin() + below.size() / 2, below.end());
      r.dropoff.found = true;
      r.dropoff.distance_m = edge;
      r.dropoff.drop_m = floor_z - below[below.size() / 2];
      r.dropoff.bearing_rad = 0;
    }
  }

  // ---- 7. Terrain: height map, gradients, connected averaging mask, five classes ----
  t = Clock::now();
  std::vector<uint8_t>& ramp_cell = m.ramp_cell;  // grid cells holding ramp points
  ramp_cell.clear();
  if (r.floor_found) {
    DrivabilityGrid& g = r.grid;
    g.cell_m = P.grid_cell_m;
    g.nx = static_cast<int>(std::ceil(P.grid_range_m / g.cell_m));
    g.ny = static_cast<int>(std::ceil(4.0 / g.cell_m));
    g.x0 = 0.0;
    g.y0 = -2.0;
    const size_t nc = static_cast<size_t>(g.nx) * g.ny;
    m.grid_sum.assign(nc, 0.0f);
    m.grid_n.assign(nc, 0);
    std::vector<uint8_t>& hard = m.grid_hard;  // cells holding obstacle, wall, stair or bump points
    std::vector<uint8_t>& ground = m.grid_ground;  // cells holding floor or ramp points
    hard.assign(nc, 0);
    ground.assign(nc, 0);
    ramp_cell.assign(nc, 0);
    for (size_t i = 0; i < N; ++i) {
      const Eigen::Vector3f& q = m.pts_G[i];
      if (!std::isfinite(q.z())) continue;
      const int ix = static_cast<int>((q.x() - g.x0) / g.cell_m),
                iy = static_cast<int>((q.y() - g.y0) / g.cell_m);
      if (q.x() < g.x0 || ix >= g.nx || iy < 0 || iy >= g.ny) continue;
      const Label l = static_cast<Label>(r.labels[i]);
      if (l == Label::kCeiling) continue;
      const size_t c = static_cast<size_t>(iy) * g.nx + ix;
      m.grid_sum[c] += static_cast<float>(q.z() - floor_z);
      ++m.grid_n[c];
      if (l == Label::kObstacle || l == Label::kWall || l == Label::kStairRiser ||
          l == Label::kStairTread)
        hard[c] = 2;
      if ((l == Label::kFloor && q.z() - floor_z > -kNearLevel) || l == Label::kRamp) ground[c] = 1;
      if (l == Label::kBump && hard[c] == 0) hard[c] = 1;
      if (l == Label::kRamp) ramp_cell[c] = 1;
    }
    g.height_m.assign(nc, std::numeric_limits<float>::quiet_NaN());
    for (size_t c = 0; c < nc; ++c) {
      if (m.grid_n[c]) g.height_m[c] = m.grid_sum[c] / static_cast<float>(m.grid_n[c]);
    }
    // Fill small gaps with the mean of the neighbours that have data.
    std::vector<float>& filled = m.grid_filled;
    filled = g.height_m;
    for (int j = 1; j + 1 < g.ny; ++j) {
      for (int i = 1; i + 1 < g.nx; ++i) {
        const size_t c = static_cast<size_t>(j) * g.nx + i;
        if (std::isfinite(g.height_m[c])) continue;
        float s = 0;
        int n = 0;
        for (int dj = -1; dj <= 1; ++dj) {
          for (int di = -1; di <= 1; ++di) {
            const float h = g.height_m[c + dj * g.nx + di];
            if (std::isfinite(h)) {
              s += h;
              ++n;
            }
          }
        }
        if (n >= 4) filled[c] = s / static_cast<float>(n);
      }
    }
    g.height_m.swap(filled);
    // First gradient map (Cockrell et al., formula 1) with bump and obstacle thresholds.
    auto gradient = [&](const std::vector<float>& h, size_t c, int i, int j) {
      auto d = [&](int di, int dj) {
        const int x = i + di, y = j + dj;
        if (x < 0 || y < 0 || x >= g.nx || y >= g.ny) return 0.0f;
        const float o = h[static_cast<size_t>(y) * g.nx + x];
        return std::isfinite(o) ? std::abs(h[c] - o) : 0.0f;
      };
      const float gx = d(-1, 0) + d(1, 0), gy = d(0, -1) + d(0, 1);
      return std::sqrt(gx * gx + gy * gy);
    };
    g.cells.assign(nc, Drivability::kUnknown);
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const size_t c = static_cast<size_t>(j) * g.nx + i;
        if (!std::isfinite(g.height_m[c])) continue;
        const float gr = gradient(g.height_m, c, i, j);
        Drivability dv = Drivability::kFloor;
        if (gr >= P.obstacle_gradient_m || hard[c] == 2 ||
            (g.height_m[c] < -P.bump_max_m && !ground[c])) {
          dv = Drivability::kObstacle;
        } else if (gr >= P.bump_gradient_m || hard[c] == 1) {
          dv = Drivability::kBump;
        }
        g.cells[c] = dv;
      }
    }
    // Connected averaging mask: each floor cell's height is averaged over the floor cells of a
    // mask_cells window that belong to its own connected stretch of floor, so no average
    // crosses an obstacle's or a bump's edge into floor beyond it. (Connection is taken over
    // the whole grid, not only inside the window: floor on both sides of a post, joined
    // around it, is the same floor.)
    m.smooth_h.assign(nc, std::numeric_limits<float>::quiet_NaN());
    const int half = P.mask_cells / 2;
    std::vector<int>& comp = m.grid_comp;  // connected floor stretch of each cell, -1 none
    std::vector<int>& stack = m.grid_stack;
    comp.assign(nc, -1);
    int comps = 0;
    for (size_t c0 = 0; c0 < nc; ++c0) {
      if (g.cells[c0] != Drivability::kFloor || comp[c0] >= 0) continue;
      comp[c0] = comps;
      stack.assign(1, static_cast<int>(c0));
      while (!stack.empty()) {
        const int e = stack.back();
        stack.pop_back();
        const int ei = e % g.nx, ej = e / g.nx;
        const int nb[4][2] = {{ei - 1, ej}, {ei + 1, ej}, {ei, ej - 1}, {ei, ej + 1}};
        for (const auto& b : nb) {
          if (b[0] < 0 || b[1] < 0 || b[0] >= g.nx || b[1] >= g.ny) continue;
          const int f = b[1] * g.nx + b[0];
          if (comp[f] >= 0 || g.cells[f] != Drivability::kFloor) continue;
          comp[f] = comps;
          stack.push_back(f);
        }
      }
      ++comps;
    }
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const size_t c = static_cast<size_t>(j) * g.nx + i;
        if (comp[c] < 0) continue;
        double s = 0;
        int n = 0;
        for (int y = std::max(0, j - half); y <= std::min(g.ny - 1, j + half); ++y) {
          const size_t row = static_cast<size_t>(y) * g.nx;
          for (int x = std::max(0, i - half); x <= std::min(g.nx - 1, i + half); ++x) {
            if (comp[row + x] != comp[c]) continue;
            s += g.height_m[row + x];
            ++n;
          }
        }
        m.smooth_h[c] = static_cast<float>(s / n);
      }
    }
    // Second gradient map on the smoothed heights: floor against ramp.
    const float ramp_grad =
        static_cast<float>(2 * g.cell_m * std::tan(P.ramp_min_deg * M_PI / 180));
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const size_t c = static_cast<size_t>(j) * g.nx + i;
        if (g.cells[c] != Drivability::kFloor) continue;
        if (gradient(m.smooth_h, c, i, j) > ramp_grad * 1.2f) g.cells[c] = Drivability::kRamp;
      }
    }
  }
  // Bumps the voxel stage cannot see (a 2 cm cable is within the noise of single points)
  // show in the grid's averaged heights: connected bump cells away from obstacles.
  if (r.floor_found && !r.grid.cells.empty()) {
    const DrivabilityGrid& g = r.grid;
    std::vector<int>& seen = m.grid_seen;
    seen.assign(g.cells.size(), 0);
    for (int j0 = 0; j0 < g.ny; ++j0) {
      for (int i0 = 0; i0 < g.nx; ++i0) {
        const size_t c0 = static_cast<size_t>(j0) * g.nx + i0;
        // A ramp's own slope makes bump-sized gradients; it is no bump.
        if (g.cells[c0] != Drivability::kBump || seen[c0] || ramp_cell[c0]) continue;
        std::vector<int> comp = {static_cast<int>(c0)};
        seen[c0] = 1;
        int touching = 0;  // cells next to an obstacle cell
        for (size_t k = 0; k < comp.size(); ++k) {
          const int ci = comp[k] % g.nx, cj = comp[k] / g.nx;
          for (int dj = -1; dj <= 1; ++dj) {
            for (int di = -1; di <= 1; ++di) {
              const int x = ci + di, y = cj + dj;
              if (x < 0 || y < 0 || x >= g.nx || y >= g.ny) continue;
              const size_t f = static_cast<size_t>(y) * g.nx + x;
              if (g.cells[f] == Drivability::kBump && !seen[f] && !ramp_cell[f]) {
                seen[f] = 1;
                comp.push_back(static_cast<int>(f));
              }
            }
          }
        }
        for (int e : comp) {
          const int ci = e % g.nx, cj = e / g.nx;
          bool near = false;
          for (int dj = -1; dj <= 1 && !near; ++dj) {
            for (int di = -1; di <= 1 && !near; ++di) {
              const int x = ci + di, y = cj + dj;
              near = x >= 0 && y >= 0 && x < g.nx && y < g.ny &&
                     g.cells[static_cast<size_t>(y) * g.nx + x] == Drivability::kObstacle;
            }
          }
          touching += near;
        }
        // The skirt of an obstacle touches it all round; a cable meets a wall at its ends only.
        if (comp.size() < 4 || touching * 2 > static_cast<int>(comp.size())) continue;
        ObstacleReport b;
        b.min_G = Eigen::Vector3d::Constant(1e9);
        b.max_G = Eigen::Vector3d::Constant(-1e9);
        double top = 0;
        for (int e : comp) {
          const double x = g.x0 + (e % g.nx + 0.5) * g.cell_m,
                       y = g.y0 + (e / g.nx + 0.5) * g.cell_m;
          b.min_G = b.min_G.cwiseMin(Eigen::Vector3d(x, y, floor_z));
          b.max_G = b.max_G.cwiseMax(Eigen::Vector3d(x, y, floor_z));
          top = std::max<double>(top, g.height_m[e]);
        }
        // Averaged heights at a few centimetres' quantisation steps make low gradients of
        // their own: a bump stands at least bump_min_m above the floor.
        if (top < P.bump_min_m) continue;
        b.height_m = std::min(top, P.bump_max_m);
        b.max_G.z() = floor_z + b.height_m;
        b.center_G = (b.min_G + b.max_G) / 2;
        b.width_m = b.max_G.y() - b.min_G.y() + g.cell_m;
        b.distance_m = std::max(0.0, b.min_G.x() - g.cell_m / 2);
        b.bearing_rad = std::atan2(b.center_G.y(), b.center_G.x());
        b.points = static_cast<int>(comp.size());
        // Not already reported by the voxel stage.
        bool dup = false;
        for (const auto& o : r.bumps) dup = dup || (o.center_G - b.center_G).head<2>().norm() < 0.3;
        if (!dup && b.distance_m < 3.0) r.bumps.push_back(b);
      }
    }
  }
  r.times.terrain_ms = Ms(t);

  // ---- Free directions within the safety distance (NAVI) ----
  if (r.floor_found) {
    const DrivabilityGrid& g = r.grid;
    // A heading is free as far as a path 0.5 m wide along it meets no obstacle cell; a
    // direction (left, ahead, right) is free when one of its headings is free to the safety
    // distance.
    auto heading_free = [&](double a) {
      const double c = std::cos(a), sn = std::sin(a);
      for (double s = 0.3; s <= P.safety_distance_m; s += g.cell_m / 2) {
        for (double off : {-0.25, 0.0, 0.25}) {
          const double x = s * c - off * sn, y = s * sn + off * c;
          const int i = static_cast<int>((x - g.x0) / g.cell_m),
                    j = static_cast<int>((y - g.y0) / g.cell_m);
          if (x < g.x0 || i >= g.nx || j < 0 || j >= g.ny) continue;
          if (g.at(i, j) == Drivability::kObstacle) return s;
        }
      }
      return P.safety_distance_m;
    };
    auto free_dist = [&](double a0, double a1) {
      double best = 0;
      for (double a = a0; a <= a1 + 1e-9; a += 5 * M_PI / 180)
        best = std::max(best, heading_free(a));
      if (r.dropoff.found && a0 <= 0 && a1 >= 0) best = std::min(best, r.dropoff.distance_m);
      return best;
    };
    const double d10 = 10 * M_PI / 180, d20 = 20 * M_PI / 180, d60 = 60 * M_PI / 180;
    r.free.left_m = free_dist(d20, d60);
    r.free.ahead_m = free_dist(-d10, d10);
    r.free.right_m = free_dist(-d60, -d20);
    r.free.left = r.free.left_m >= P.safety_distance_m;
    r.free.ahead = r.free.ahead_m >= P.safety_distance_m;
    r.free.right = r.free.right_m >= P.safety_distance_m;
  }

  // ---- 3 + 8. Normals and smoothness over the floor (UPD, VAR, DNV) ----
  t = Clock::now();
  if (r.floor_found) {
    const int W = cl.width, H = cl.height;
    const double fx = cl.intrinsics.fx;
    double upd = 0, var = 0, dnv = 0;
    int n = 0;
    auto normal_at = [&](int u, int v, int k) -> std::optional<Eigen::Vector3d> {
      // Fast path for organized clouds: cross product of central differences at +-k px.
      if (u - k < 0 || v - k < 0 || u + k >= W || v + k >= H) return std::nullopt;
      const auto& a = m.pts_G[static_cast<size_t>(v) * W + u - k];
      const auto& b = m.pts_G[static_cast<size_t>(v) * W + u + k];
      const auto& c = m.pts_G[static_cast<size_t>(v - k) * W + u];
      const auto& d = m.pts_G[static_cast<size_t>(v + k) * W + u];
      if (!std::isfinite(a.z()) || !std::isfinite(b.z()) || !std::isfinite(c.z()) ||
          !std::isfinite(d.z()))
        return std::nullopt;
      Eigen::Vector3d nn = (b - a).cast<double>().cross((d - c).cast<double>());
      if (nn.norm() < 1e-12) return std::nullopt;
      nn.normalize();
      if (nn.z() < 0) nn = -nn;
      return nn;
    };
    const auto t_normals = Clock::now();
    for (int v = 8; v < H - 8; v += 8) {
      for (int u = 8; u < W - 8; u += 8) {
        const size_t i = static_cast<size_t>(v) * W + u;
        if (r.labels[i] != static_cast<uint8_t>(Label::kFloor)) continue;
        const double z = cl.points_C[i].z();
        const int k1 = std::clamp(static_cast<int>(std::lround(P.smooth_r1_m * fx / z)), 1, 6);
        const int k2 =
            std::clamp(static_cast<int>(std::lround(P.smooth_r2_m * fx / z)), k1 + 1, 12);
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
            const double h = m.pts_G[static_cast<size_t>(v + dv) * W + u + du].z();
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
    r.times.normals_ms = Ms(t_normals);
    if (n > 0) r.smoothness = {upd / n, var / n, dnv / n, n};
  }
  r.times.smoothness_ms = Ms(t);

  // ---- Colour floor expansion (NAVI II-B) ----
  r.color_floor = false;
  r.floor_far_m = r.range_floor_far_m = 0.0;
  if (P.color_floor.enabled && r.floor_found && !r.floor_assumed && !frame.color.empty() &&
      frame.color.width == frame.depth.width && frame.color.height == frame.depth.height) {
    t = Clock::now();
    ExpandFloorByColor(frame.color, r.labels, cl.width, cl.height, P.preprocess.downsample,
                       frame.intrinsics, r.R_GC, r.camera_height_m, P.color_floor, m.color_out);
    r.color_floor = true;
    r.color_method = m.color_out.method;
    r.floor_expanded = m.color_out.mask;
    r.floor_far_m = m.color_out.far_m;
    r.range_floor_far_m = m.color_out.range_far_m;
    r.times.color_ms = Ms(t);
  }

  r.valid = r.floor_found;
  if (r.floor_found) r.status = "ok";
  r.times.total_ms = Ms(t_all);
  return r;
}

}  // namespace wayfind::stack
