// Plane method: sequential RANSAC (the NAVI paper, Section II-A), in the camera frame C.
#include <cmath>
#include <random>

#include "stages.h"

namespace wayfind::stack::internal {

void SegmentRansac(const OrganizedCloud& cloud, const PlaneParams& p, Segmentation& seg) {
  // Sequential RANSAC (NAVI, Section II-A): fit the plane with the most inliers among the
  // remaining points, remove them, repeat while planes of useful size are found.
  std::mt19937_64 rng(p.ransac_seed);
  std::vector<int> idx;
  for (size_t i = 0; i < cloud.points_C.size(); i += 3) {
    if (std::isfinite(cloud.points_C[i].z())) idx.push_back(static_cast<int>(i));
  }
  seg.regions.clear();
  seg.pixel_region.assign(cloud.points_C.size(), -1);
  const size_t min_inliers = std::max<size_t>(200, idx.size() / 100);
  for (int plane = 0; plane < 12 && idx.size() > min_inliers; ++plane) {
    std::uniform_int_distribution<size_t> pick(0, idx.size() - 1);
    Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
    double best_d = 0;
    size_t best_count = 0;
    for (int it = 0; it < p.ransac_iterations; ++it) {
      const Eigen::Vector3d a = cloud.points_C[idx[pick(rng)]].cast<double>();
      const Eigen::Vector3d b = cloud.points_C[idx[pick(rng)]].cast<double>();
      const Eigen::Vector3d c = cloud.points_C[idx[pick(rng)]].cast<double>();
      Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() < 1e-9) continue;
      n.normalize();
      const double d = -n.dot(a);
      size_t count = 0;
      for (size_t k = 0; k < idx.size(); k += 4) {
        const Eigen::Vector3d q = cloud.points_C[idx[k]].cast<double>();
        if (std::abs(n.dot(q) + d) < std::max(0.015, 2.5 * SensorSigma(q.z()))) ++count;
      }
      if (count > best_count) {
        best_count = count;
        best_n = n;
        best_d = d;
      }
    }
    Sums sums;
    std::vector<int> rest;
    for (int i : idx) {
      const Eigen::Vector3d q = cloud.points_C[i].cast<double>();
      if (std::abs(best_n.dot(q) + best_d) < std::max(0.015, 2.5 * SensorSigma(q.z()))) {
        sums.Add(q);
      } else {
        rest.push_back(i);
      }
    }
    if (sums.n < static_cast<double>(min_inliers)) break;
    seg.regions.push_back(sums);
    idx.swap(rest);
  }
  // Every valid pixel to the nearest plane within the noise.
  std::vector<PlaneFit> fits;
  for (const auto& r : seg.regions) fits.push_back(Fit(r));
  std::vector<Sums> refit(fits.size());
  for (size_t i = 0; i < cloud.points_C.size(); ++i) {
    const Eigen::Vector3f& pf = cloud.points_C[i];
    if (!std::isfinite(pf.z())) continue;
    const Eigen::Vector3d q = pf.cast<double>();
    double best = std::max(0.015, 2.5 * SensorSigma(q.z()));
    int br = -1;
    for (size_t r = 0; r < fits.size(); ++r) {
      const double dist = std::abs(fits[r].normal.dot(q) + fits[r].d);
      if (dist < best) {
        best = dist;
        br = static_cast<int>(r);
      }
    }
    seg.pixel_region[i] = br;
    if (br >= 0) refit[br].Add(q);
  }
  for (size_t r = 0; r < refit.size(); ++r) {
    if (refit[r].n >= 3) seg.regions[r] = refit[r];
  }
}

namespace {

class RansacSegmenter final : public PlaneSegmenter {
 public:
  explicit RansacSegmenter(const PlaneParams& p) : p_(p) {}
  void Segment(const OrganizedCloud& cloud, const Eigen::Vector3d*, Segmentation& seg) override {
    SegmentRansac(cloud, p_, seg);
  }

 private:
  PlaneParams p_;
};

}  // namespace

std::unique_ptr<PlaneSegmenter> MakeRansacSegmenter(const PlaneParams& p) {
  return std::make_unique<RansacSegmenter>(p);
}

}  // namespace wayfind::stack::internal
