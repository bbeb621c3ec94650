// Plane method: sequential RANSAC (the NAVI paper, Section II-A), in the camera frame C.
// The cloud is first reduced by a voxel filter (every occupied cube of ransac_voxel_m becomes
// the centroid of its points); RANSAC runs on the centroids with the number of hypotheses of
// the paper's formula (1); every pixel then joins the nearest plane within the noise.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "stages.h"

namespace wayfind::stack {

int RansacIterations(const PlaneParams& p) {
  if (p.ransac_iterations > 0) return p.ransac_iterations;
  // NAVI formula (1): m = log(1 - P) / log(1 - (1 - e)^p), p = 3 points per plane.
  const double good = std::pow(1.0 - p.ransac_outlier_ratio, 3.0);
  const double m = std::log(1.0 - p.ransac_probability) / std::log(1.0 - good);
  return std::clamp(static_cast<int>(std::ceil(m - 1e-9)), 1, 100000);
}

namespace internal {
namespace {

class RansacSegmenter final : public PlaneSegmenter {
 public:
  explicit RansacSegmenter(const PlaneParams& p) : p_(p), iterations_(RansacIterations(p)) {}

  void Segment(const OrganizedCloud& cloud, const Eigen::Vector3d*, Segmentation& seg) override {
    VoxelFilter(cloud);
    std::mt19937_64 rng(p_.ransac_seed);
    seg.regions.clear();
    seg.pixel_region.assign(cloud.points_C.size(), -1);
    // The centroids still unassigned, as arrays the inlier count runs over in float.
    const size_t nv = centroids_.size();
    x_.resize(nv);
    y_.resize(nv);
    z_.resize(nv);
    tol_.resize(nv);
    for (size_t k = 0; k < nv; ++k) {
      x_[k] = static_cast<float>(centroids_[k].x());
      y_[k] = static_cast<float>(centroids_[k].y());
      z_[k] = static_cast<float>(centroids_[k].z());
      // A centroid is within this of a plane through its cube: the sensor noise at its
      // depth, and a quarter voxel for cubes a surface crosses off-centre.
      tol_[k] = static_cast<float>(std::max(0.015, 2.5 * SensorSigma(centroids_[k].z())) +
                                   0.25 * p_.ransac_voxel_m);
    }
    // A plane needs this many voxels: about 0.05 m^2, and 0.5% of the cloud's.
    const size_t min_inliers = std::max<size_t>(
        static_cast<size_t>(0.05 / (p_.ransac_voxel_m * p_.ransac_voxel_m)), nv / 200);
    // Fit the plane with the most inliers among the remaining centroids, remove them, repeat
    // while planes of useful size are found.
    size_t n = nv;
    for (int plane = 0; plane < kMaxPlanes && n > min_inliers; ++plane) {
      std::uniform_int_distribution<size_t> pick(0, n - 1);
      Eigen::Vector3f best_n = Eigen::Vector3f::UnitZ();
      float best_d = 0;
      size_t best_count = 0;
      for (int it = 0; it < iterations_; ++it) {
        const size_t ia = pick(rng), ib = pick(rng), ic = pick(rng);
        const Eigen::Vector3f a(x_[ia], y_[ia], z_[ia]), b(x_[ib], y_[ib], z_[ib]),
            c(x_[ic], y_[ic], z_[ic]);
        Eigen::Vector3f nn = (b - a).cross(c - a);
        if (nn.norm() < 1e-6f) continue;
        nn.normalize();
        const float nx = nn.x(), ny = nn.y(), nz = nn.z(), d = -nn.dot(a);
        size_t count = 0;
        for (size_t k = 0; k < n; ++k)
          count += std::abs(nx * x_[k] + ny * y_[k] + nz * z_[k] + d) < tol_[k];
        if (count > best_count) {
          best_count = count;
          best_n = nn;
          best_d = d;
        }
      }
      if (best_count < min_inliers) break;
      // Take the inliers out, keeping the rest in order.
      Sums sums;
      size_t kept = 0;
      for (size_t k = 0; k < n; ++k) {
        if (std::abs(best_n.x() * x_[k] + best_n.y() * y_[k] + best_n.z() * z_[k] + best_d) <
            tol_[k]) {
          sums.Add(Eigen::Vector3d(x_[k], y_[k], z_[k]));
        } else {
          x_[kept] = x_[k];
          y_[kept] = y_[k];
          z_[kept] = z_[k];
          tol_[kept] = tol_[k];
          ++kept;
        }
      }
      n = kept;
      seg.regions.push_back(sums);
    }
    // Every valid pixel to the nearest plane within the noise; twice, the planes refit on
    // their pixels in between (a plane fitted to centroids is a little off at range).
    fits_.clear();
    for (const auto& r : seg.regions) fits_.push_back(Fit(r));
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {
        refit_.assign(fits_.size(), Sums{});
        for (size_t i = 0; i < plane_of_.size(); ++i) {
          if (plane_of_[i] >= 0) refit_[plane_of_[i]].Add(cloud.points_C[i].cast<double>());
        }
        for (size_t r = 0; r < fits_.size(); ++r) {
          if (refit_[r].n >= 3) fits_[r] = Fit(refit_[r]);
        }
      }
      plane_of_.assign(cloud.points_C.size(), -1);
      for (size_t i = 0; i < cloud.points_C.size(); ++i) {
        const Eigen::Vector3f& pf = cloud.points_C[i];
        if (!std::isfinite(pf.z())) continue;
        const Eigen::Vector3d q = pf.cast<double>();
        double best = std::max(0.015, 2.5 * SensorSigma(q.z()));
        for (size_t r = 0; r < fits_.size(); ++r) {
          const double dist = std::abs(fits_[r].normal.dot(q) + fits_[r].d);
          if (dist < best) {
            best = dist;
            plane_of_[i] = static_cast<int>(r);
          }
        }
      }
    }
    // A RANSAC plane is every point near an infinite plane: a riser's plane also takes a strip
    // of each wall it cuts. Its connected pieces in the image are the regions; pieces under
    // kMinPiecePx pixels join none.
    SplitIntoPieces(cloud, seg);
  }

 private:
  static constexpr int kMaxPlanes = 24;
  static constexpr size_t kMinPiecePx = 20;

  void SplitIntoPieces(const OrganizedCloud& cloud, Segmentation& seg) {
    const int w = cloud.width, h = cloud.height;
    seg.regions.clear();
    for (size_t i = 0; i < plane_of_.size(); ++i) {
      if (plane_of_[i] < 0 || seg.pixel_region[i] != -1) continue;
      const int plane = plane_of_[i];
      const int id = static_cast<int>(seg.regions.size());
      piece_.clear();
      piece_.push_back(static_cast<int>(i));
      seg.pixel_region[i] = id;
      for (size_t head = 0; head < piece_.size(); ++head) {
        const int at = piece_[head], u = at % w, v = at / w;
        const int nb[4] = {u > 0 ? at - 1 : -1, u + 1 < w ? at + 1 : -1, v > 0 ? at - w : -1,
                           v + 1 < h ? at + w : -1};
        for (int j : nb) {
          if (j < 0 || plane_of_[j] != plane || seg.pixel_region[j] != -1) continue;
          seg.pixel_region[j] = id;
          piece_.push_back(j);
        }
      }
      if (piece_.size() < kMinPiecePx) {
        for (int j : piece_) seg.pixel_region[j] = -2;  // seen, joins none
        continue;
      }
      Sums sums;
      for (int j : piece_) sums.Add(cloud.points_C[j].cast<double>());
      seg.regions.push_back(sums);
    }
    for (int& r : seg.pixel_region) r = std::max(r, -1);
  }

  static constexpr size_t kTableBits = 18;  // open-addressing table of occupied voxels

  // Centroids of the occupied voxels, in C, in the order the pixels first reach them.
  void VoxelFilter(const OrganizedCloud& cloud) {
    const size_t size = size_t{1} << kTableBits, mask = size - 1;
    if (table_key_.size() != size) {
      table_key_.assign(size, kEmpty);
      table_voxel_.assign(size, 0);
    }
    for (size_t slot : used_) table_key_[slot] = kEmpty;
    used_.clear();
    sums_.clear();
    counts_.clear();
    const double inv = 1.0 / p_.ransac_voxel_m;
    auto cell = [&](float v) {
      // 21 bits per axis: +-52 km at 5 cm voxels, far beyond any depth sensor.
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v * inv)) + (1 << 20)) &
             0x1fffff;
    };
    for (const Eigen::Vector3f& q : cloud.points_C) {
      if (!std::isfinite(q.z())) continue;
      const uint64_t key = (cell(q.x()) << 42) | (cell(q.y()) << 21) | cell(q.z());
      size_t slot = (key * 0x9E3779B97F4A7C15ull) >> (64 - kTableBits);
      while (table_key_[slot] != kEmpty && table_key_[slot] != key) slot = (slot + 1) & mask;
      if (table_key_[slot] == kEmpty) {
        if (used_.size() * 2 >= size) continue;  // table half full: the rest of the cubes wait
        table_key_[slot] = key;
        table_voxel_[slot] = static_cast<int>(sums_.size());
        used_.push_back(slot);
        sums_.push_back(Eigen::Vector3d::Zero());
        counts_.push_back(0);
      }
      const int v = table_voxel_[slot];
      sums_[v] += q.cast<double>();
      ++counts_[v];
    }
    centroids_.resize(sums_.size());
    for (size_t v = 0; v < sums_.size(); ++v) centroids_[v] = sums_[v] / counts_[v];
  }

  static constexpr uint64_t kEmpty = ~uint64_t{0};
  PlaneParams p_;
  int iterations_;
  std::vector<uint64_t> table_key_;
  std::vector<int> table_voxel_;
  std::vector<size_t> used_;
  std::vector<Eigen::Vector3d> sums_;
  std::vector<int> counts_;
  std::vector<Eigen::Vector3d> centroids_;
  std::vector<float> x_, y_, z_, tol_;
  std::vector<PlaneFit> fits_;
  std::vector<Sums> refit_;
  std::vector<int> plane_of_, piece_;
};

}  // namespace

std::unique_ptr<PlaneSegmenter> MakeRansacSegmenter(const PlaneParams& p) {
  return std::make_unique<RansacSegmenter>(p);
}

}  // namespace internal
}  // namespace wayfind::stack
