// Internal state and stage functions of the stack (one file per stage).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "wayfind/stack/params.h"

namespace wayfind::stack::internal {

/// Running sums of points, for plane fits.
struct Sums {
  double n = 0;
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
  void Add(const Eigen::Vector3d& p) {
    n += 1;
    s += p;
    ss += p * p.transpose();
  }
  void Add(const Sums& o) {
    n += o.n;
    s += o.s;
    ss += o.ss;
  }
};

/// Sums of points taken relative to the first point added, in float: the points of one cell
/// lie within centimetres of each other, so float keeps their spread to well under the
/// sensor noise, at half the cost of double. Add to a Sums with AddTo.
struct LocalSums {
  Eigen::Vector3f o = Eigen::Vector3f::Zero();
  int n = 0;
  float x = 0, y = 0, z = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  void Add(const Eigen::Vector3f& p) {
    if (n == 0) o = p;
    const float a = p.x() - o.x(), b = p.y() - o.y(), c = p.z() - o.z();
    ++n;
    x += a;
    y += b;
    z += c;
    xx += a * a;
    xy += a * b;
    xz += a * c;
    yy += b * b;
    yz += b * c;
    zz += c * c;
  }
  /// out += these points: s = S + n o, ss = SS + S o^T + o S^T + n o o^T.
  void AddTo(Sums& out) const {
    if (n == 0) return;
    const Eigen::Vector3d O = o.cast<double>(), S(x, y, z);
    Eigen::Matrix3d SS;
    SS << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    out.n += n;
    out.s += S + n * O;
    out.ss += SS + S * O.transpose() + O * S.transpose() + n * O * O.transpose();
  }
};

struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // faces the origin (the camera)
  double d = 0;                                       // normal . p + d = 0
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double mse = 0;     // smallest eigenvalue: mean squared distance to the plane
  double second = 0;  // middle eigenvalue (spread)
};
PlaneFit Fit(const Sums& s);
/// Fit without trigonometry, for cells: exact when the smallest eigenvalue is below
/// `mse_max`; above it, mse is only known to be >= mse_max and the normal is approximate.
PlaneFit FitCell(const Sums& s, double mse_max);

/// Floor within this height of the floor one stands on is ground one may reach (a landing
/// above or below a ramp); other floors are levels seen across an edge.
constexpr double kNearLevel = 0.5;
/// A level plane within this height of the floor is the floor one stands on.
constexpr double kFloorLevelTol = 0.04;

/// Nguyen's axial noise at depth z (metres), the stack's model of the sensor:
/// kSigma0 + kSigma2 (z - kSigmaZ0)^2 (planes.cc evaluates it in SSE2 too, from these).
constexpr double kSigma0 = 0.0012, kSigma2 = 0.0019, kSigmaZ0 = 0.4;
template <typename T>
inline T SensorSigma(T z) {
  return T(kSigma0) + T(kSigma2) * (z - T(kSigmaZ0)) * (z - T(kSigmaZ0));
}
/// A height noise measured in one frame, per 0.5 m of range from the camera: heights are
/// added by range, then each bin's robust sigma (1.4826 times the median absolute deviation
/// from its median; 0 with fewer than 50 heights). Any sensor's noise, not only the one the
/// model was fitted to. Reused frame to frame.
class NoiseByRange {
 public:
  static constexpr int kBins = 10;
  static constexpr double kBinM = 0.5;
  void Clear() {
    for (auto& v : heights_) v.clear();
    sigma_.fill(0);
  }
  void Add(double range, float h) {
    const int b = static_cast<int>(range / kBinM);
    if (b >= 0 && b < kBins) heights_[b].push_back(h);
  }
  void Measure() {
    for (int b = 0; b < kBins; ++b) {
      std::vector<float>& v = heights_[b];
      sigma_[b] = 0;
      if (v.size() < 50) continue;
      const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
      std::nth_element(v.begin(), mid, v.end());
      const float m = *mid;
      for (float& h : v) h = std::abs(h - m);
      std::nth_element(v.begin(), mid, v.end());
      sigma_[b] = 1.4826f * *mid;
    }
  }
  /// At `range`: its bin's, else the nearest measured bin's scaled to this range by the noise
  /// model; 0 when no bin was measured.
  double At(double range) const {
    const int b = std::clamp(static_cast<int>(range / kBinM), 0, kBins - 1);
    for (int d = 0; d < kBins; ++d) {
      for (const int k : {b - d, b + d}) {
        if (k >= 0 && k < kBins && sigma_[k] > 0)
          return sigma_[k] * SensorSigma(range) / SensorSigma((k + 0.5) * kBinM);
      }
    }
    return 0.0;
  }

 private:
  std::array<std::vector<float>, kBins> heights_;
  std::array<float, kBins> sigma_{};
};

/// Sloped ground's rise (deg) and its plane's rms in height (m) where the noise is low.
constexpr double kSlopedMinDeg = 1.5, kSlopedMaxDeg = 12.0, kSlopedRmsM = 0.005;
/// Whether a patch of ground points (G) is sloped ground that no ramp plane took (a ramp's
/// foot, a ramp beyond a landing), rather than a bump or an obstacle: 0.1 m deep and 0.5 m wide or
/// more, its plane (Fit) rising 1.5-12 deg along the way (more than across it) within 5 mm rms in
/// height. A cable or a threshold is level, or fits no plane. (rms_m: the bound, for ground seen
/// where the noise is larger.)
inline bool SlopedGround(const Sums& pts, double depth_m, double width_m,
                         double rms_m = kSlopedRmsM) {
  if (depth_m < 0.1 || width_m < 0.5 || pts.n < 20) return false;
  const PlaneFit f = Fit(pts);
  const double up = std::abs(f.normal.z());
  if (up < 1e-6) return false;
  const double rise = std::abs(f.normal.x()) / up, across = std::abs(f.normal.y()) / up;
  return rise > std::tan(kSlopedMinDeg * M_PI / 180) &&
         rise < std::tan(kSlopedMaxDeg * M_PI / 180) && across < rise &&
         std::sqrt(f.mse) / up < rms_m;
}

/// The depth noise (one sigma) and quantisation step at `range` (m from the camera) as
/// heights, for a point `drop` below or above the camera: both run along the ray, and their
/// share in height is |drop| / range.
struct HeightNoise {
  double sigma_m, step_m;
};
inline HeightNoise HeightNoiseAt(double range, double drop, double quant_m_per_m2) {
  const double share = std::abs(drop) / range;
  return {SensorSigma(range) * share, quant_m_per_m2 * range * range * share};
}
/// The share of a depth error along the ray that moves a point off a plane: |n . ray| for
/// the unit ray to `p` (C; the camera at the origin), at least 0.2 (edges, model error).
inline double Incidence(const Eigen::Vector3d& normal, const Eigen::Vector3d& p) {
  return std::max(0.2, std::abs(normal.dot(p)) / std::max(1e-9, p.norm()));
}
/// Tolerance on a cell centroid's distance to a plane: averaged noise plus quantisation,
/// both along the ray, so scaled by the incidence.
inline double CentroidTolerance(double z, double n, double quant_m_per_m2, double incidence = 1) {
  return std::max(0.006, 3.0 * incidence * SensorSigma(z) / std::sqrt(std::max(1.0, n))) +
         0.5 * incidence * quant_m_per_m2 * z * z;
}

/// Segmentation output shared by the methods: a region id per pixel (-1 none) and the sums
/// of each region's points, in the camera frame C.
struct Segmentation {
  std::vector<int> pixel_region;
  std::vector<Sums> regions;
};

/// The default method (planes.cc). `up_C` (gravity up in C, from the attitude sensor) may be
/// null; with it, nearly level regions that a level plane fits as well take the level plane.
/// `cells` is its scratch, reused frame to frame.
struct CellScratch {
  std::vector<Sums> sums;                     // each cell's points
  std::vector<PlaneFit> fits;                 // each cell's plane
  std::vector<char> planar;                   // fit within the sensor noise
  std::vector<std::pair<double, int>> order;  // (mse, cell) of the planar cells, best first
  std::vector<int> region;                    // each cell's region, -1 none
  std::vector<int> whole;  // the region that took all the cell's pixels last pass, or -1
  std::vector<int> most;   // the region that took most of them, over a quarter, or -1
};
void SegmentCells(const OrganizedCloud& cloud, const PlaneParams& p, double quant_m_per_m2,
                  const Eigen::Vector3d* up_C, Segmentation& seg, CellScratch& cells);

/// Buffers of the normal-component method, reused frame to frame.
struct NormalsWork {
  std::vector<std::array<double, 10>> integral;  // (W + 1) x (H + 1) sums of the points
  std::vector<Eigen::Vector3f> normal_C;         // per pixel, facing the camera (0 = none)
  std::vector<uint8_t> kind;                     // 0 none, 1 level, 2 vertical, 3 tilted
  std::vector<int> stack, members;
  Eigen::Vector3d up_C = Eigen::Vector3d::Zero();  // the up used (0 when none was found)
  double threshold = 0;                            // the adaptive level threshold on |n . up|
};
/// The guide paper's method (planes_normals.cc). `up_hint_C` (gravity up in C, from the
/// attitude sensor) may be null: up is then taken from the normals facing the image's up.
void SegmentNormals(const OrganizedCloud& cloud, const PlaneParams& p,
                    const Eigen::Vector3d* up_hint_C, NormalsWork& w, Segmentation& seg);

class PlaneSegmenter;
std::unique_ptr<PlaneSegmenter> MakeRansacSegmenter(const PlaneParams& p);
std::unique_ptr<PlaneSegmenter> MakeNormalsSegmenter(const PlaneParams& p);

}  // namespace wayfind::stack::internal
