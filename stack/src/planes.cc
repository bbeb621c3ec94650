// Stage: planes. Plane segmentation in the camera frame C: plane fits, the default cell-based
// region growing, the method factory. RANSAC and normals have files of their own;
// classification into floor, walls, ... happens later in the gravity frame (classify.cc).
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include <stdexcept>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {

// The plane of `s`: the covariance in double (the sums are raw), its eigen problem solved in
// Scalar. Float resolves a cell's few millimetres of noise against its centimetres of spread.
template <typename Scalar>
PlaneFit FitIn(const Sums& s) {
  PlaneFit f;
  if (s.n < 3) return f;
  f.mean = s.s / s.n;
  const Eigen::Matrix3d cov = s.ss / s.n - f.mean * f.mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, 3, 3>> es;
  es.computeDirect(cov.cast<Scalar>());
  f.normal = es.eigenvectors().col(0).template cast<double>().normalized();
  f.mse = std::max(0.0, static_cast<double>(es.eigenvalues()[0]));
  f.second = std::max(0.0, static_cast<double>(es.eigenvalues()[1]));
  if (f.normal.dot(f.mean) > 0) f.normal = -f.normal;
  f.d = -f.normal.dot(f.mean);
  return f;
}

}  // namespace

PlaneFit Fit(const Sums& s) { return FitIn<double>(s); }

namespace {

// Pixels farther than this from a plane may still be on it (model error, edges).
constexpr double kMinPixelTol = 0.012;

// A nearly level region that a level plane fits about as well as its own fit takes the
// level plane (gravity from the attitude sensor): a floor fitted across a shallow crease
// leans towards the ramp beyond it and would keep the ramp's first pixels. A tilt the
// attitude sensor got wrong fits much worse over a floor's depth and keeps the region's own.
void LevelIfLevel(const Sums& s, const Eigen::Vector3d& up, double cos_level, PlaneFit& f) {
  if (s.n < 3 || std::abs(f.normal.dot(up)) < cos_level) return;
  const Eigen::Matrix3d cov = s.ss / s.n - f.mean * f.mean.transpose();
  const double mse_level = up.dot(cov * up);
  if (mse_level > 3.0 * f.mse + 1e-6) return;
  f.normal = f.normal.dot(up) > 0 ? up : Eigen::Vector3d(-up);
  f.mse = mse_level;
  f.d = -f.normal.dot(f.mean);
}

// Assigns the pixels of each cell to the best plane among its own and its 8 neighbours'
// regions, within the sensor noise; refits the regions from their pixels. Where two planes
// both fit a pixel (near a shallow crease, within the noise of both), the side of the crease
// it lies on decides (the plane through the crease where both are equally far, against each
// region's centroid): depth noise moves a point along its ray, nearly parallel to a floor
// and a ramp, so it changes the point's distance to each far more than its side.
void RefinePixels(const OrganizedCloud& cloud, int cell, int cw, int ch,
                  const std::vector<int>& cell_region, const std::vector<Sums>& cell_sums,
                  const std::vector<char>& planar, const Eigen::Vector3d* up_C, double cos_level,
                  bool first, std::vector<int>& whole, Segmentation& seg) {
  const size_t R = seg.regions.size();
  std::vector<PlaneFit> fits(R);
  // The planes in float for the pixel tests: n . p + d with |d| of metres keeps ~1e-6 m.
  std::vector<Eigen::Vector4f> plane(R);
  for (size_t r = 0; r < R; ++r) {
    fits[r] = Fit(seg.regions[r]);
    if (up_C) LevelIfLevel(seg.regions[r], *up_C, cos_level, fits[r]);
    plane[r] << fits[r].normal.cast<float>(), static_cast<float>(fits[r].d);
  }
  std::vector<Sums> refit(R);
  if (first) {
    seg.pixel_region.assign(cloud.points_C.size(), -1);
    whole.assign(static_cast<size_t>(cw) * ch, -1);
  }
  const float min_tol = static_cast<float>(kMinPixelTol);
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      int cand[9];
      int nc = 0;
      bool unclaimed = false;  // a neighbour (or the cell) in no region
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= cw || y >= ch) continue;
          const int r = cell_region[y * cw + x];
          unclaimed |= r < 0;
          if (r < 0 || std::find(cand, cand + nc, r) != cand + nc) continue;
          cand[nc++] = r;
        }
      }
      const int c = cy * cw + cx;
      if (!first) {
        // Still inside the region whose plane all its pixels fitted last pass: as it was.
        if (nc == 1 && !unclaimed && whole[c] == cand[0]) {
          refit[cand[0]].Add(cell_sums[c]);
          continue;
        }
        for (int v = cy * cell; v < (cy + 1) * cell; ++v) {
          const size_t row = static_cast<size_t>(v) * cloud.width;
          std::fill(&seg.pixel_region[row + cx * cell], &seg.pixel_region[row + (cx + 1) * cell],
                    -1);
        }
      }
      whole[c] = -1;
      if (nc == 0) continue;
      if (nc == 1 && !unclaimed && planar[c]) {
        // Inside a region, a cell that is planar by itself: its pixels are tested against the
        // region's plane, and when all fit the cell's sums go to the region whole (CAPE
        // refines only at region borders).
        // Branch-free: an invalid (NaN) pixel fails the comparison.
        const float nx = plane[cand[0]][0], ny = plane[cand[0]][1], nz = plane[cand[0]][2],
                    d = plane[cand[0]][3];
        const int r = cand[0];
        int fit = 0;
        for (int v = cy * cell; v < (cy + 1) * cell; ++v) {
          const size_t row = static_cast<size_t>(v) * cloud.width + cx * cell;
          const float* q = cloud.points_C[row].data();
          int* out = &seg.pixel_region[row];
          for (int u = 0; u < cell; ++u, q += 3) {
            const float dist = std::abs(nx * q[0] + ny * q[1] + nz * q[2] + d);
            const float thr = std::max(min_tol, 3.0f * SensorSigma(q[2]));
            const bool ok = dist <= thr;
            out[u] = ok ? r : -1;
            fit += ok;
          }
        }
        if (fit == static_cast<int>(cell_sums[c].n)) {
          refit[cand[0]].Add(cell_sums[c]);
          whole[c] = cand[0];
        } else {
          LocalSums local;
          for (int v = cy * cell; v < (cy + 1) * cell; ++v) {
            const size_t row = static_cast<size_t>(v) * cloud.width;
            for (int u = cx * cell; u < (cx + 1) * cell; ++u) {
              if (seg.pixel_region[row + u] == cand[0]) local.Add(cloud.points_C[row + u]);
            }
          }
          local.AddTo(refit[cand[0]]);
        }
        continue;
      }
      LocalSums local[9];
      Eigen::Vector4f pl[9];
      for (int k = 0; k < nc; ++k) pl[k] = plane[cand[k]];
      for (int v = cy * cell; v < (cy + 1) * cell; ++v) {
        for (int u = cx * cell; u < (cx + 1) * cell; ++u) {
          const size_t i = static_cast<size_t>(v) * cloud.width + u;
          const Eigen::Vector3f& q = cloud.points_C[i];
          if (!std::isfinite(q.z())) continue;
          const float thr = std::max(min_tol, 3.0f * SensorSigma(q.z()));
          if (nc == 1) {  // inside a region: one plane to test
            if (std::abs(pl[0].head<3>().dot(q) + pl[0][3]) <= thr) {
              seg.pixel_region[i] = cand[0];
              local[0].Add(q);
            }
            continue;
          }
          float best = 1e9f, second = 1e9f;
          int bk = -1, sk = -1;
          for (int k = 0; k < nc; ++k) {
            const float dist = std::abs(pl[k].head<3>().dot(q) + pl[k][3]);
            if (dist > thr) continue;
            if (dist < best) {
              second = best;
              sk = bk;
              best = dist;
              bk = k;
            } else if (dist < second) {
              second = dist;
              sk = k;
            }
          }
          if (bk < 0) continue;
          int k = bk;
          if (sk >= 0) {
            const PlaneFit& a = fits[cand[bk]];
            const PlaneFit& b = fits[cand[sk]];
            Eigen::Vector3d nb = b.normal;
            double db = b.d;
            if (a.normal.dot(nb) < 0) {
              nb = -nb;
              db = -db;
            }
            auto side = [&](const Eigen::Vector3d& x) { return (a.normal - nb).dot(x) + a.d - db; };
            const double sq = side(q.cast<double>()), sa = side(a.mean), sb = side(b.mean);
            if (sq * sb > 0 && sq * sa < 0) k = sk;
          }
          seg.pixel_region[i] = cand[k];
          local[k].Add(q);
        }
      }
      for (int k = 0; k < nc; ++k) local[k].AddTo(refit[cand[k]]);
    }
  }
  for (size_t r = 0; r < refit.size(); ++r) {
    if (refit[r].n >= 3) seg.regions[r] = refit[r];
  }
}

// Each cell takes the region most of its pixels went to (none when none did), so that a
// region whose cells were claimed by a neighbour across a shallow crease gets them back.
void CellsFromPixels(const OrganizedCloud& cloud, int cell, int cw, int ch, const Segmentation& seg,
                     const std::vector<Sums>& cell_sums, const std::vector<int>& whole,
                     std::vector<int>& cell_region) {
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      const int c = cy * cw + cx;
      if (whole[c] >= 0) {  // every valid pixel went to one region
        cell_region[c] = cell_sums[c].n > cell * cell / 4 ? whole[c] : -1;
        continue;
      }
      int ids[10], counts[10];
      int nc = 0;
      for (int v = cy * cell; v < (cy + 1) * cell; ++v) {
        for (int u = cx * cell; u < (cx + 1) * cell; ++u) {
          const int r = seg.pixel_region[static_cast<size_t>(v) * cloud.width + u];
          if (r < 0) continue;
          int k = 0;
          while (k < nc && ids[k] != r) ++k;
          if (k == nc) {
            if (nc == 10) continue;
            ids[nc] = r;
            counts[nc++] = 0;
          }
          ++counts[k];
        }
      }
      int best = -1, best_n = cell * cell / 4;  // a quarter of the cell at least
      for (int k = 0; k < nc; ++k) {
        if (counts[k] > best_n) {
          best_n = counts[k];
          best = ids[k];
        }
      }
      cell_region[c] = best;
    }
  }
}

}  // namespace

void SegmentCells(const OrganizedCloud& cloud, const PlaneParams& p, double quant_m_per_m2,
                  const Eigen::Vector3d* up_C, Segmentation& seg, CellScratch& cells) {
  std::vector<Sums>& cell_sums = cells.sums;
  std::vector<int>& cell_region = cells.region;
  std::vector<int>& whole = cells.whole;
  // Level candidates up to twice the horizontal tolerance: a floor fitted across a crease leans
  // more; the fit test, not the angle, tells a true slope.
  const double cos_level = std::cos(2 * p.level_fit_deg * M_PI / 180);
  const int cell = p.cell_px;
  const int cw = cloud.width / cell, ch = cloud.height / cell;
  cell_sums.assign(static_cast<size_t>(cw) * ch, Sums{});
  cell_region.assign(static_cast<size_t>(cw) * ch, -1);
  seg.regions.clear();
  // 1. Per-cell sums, in float about each cell's first point.
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      LocalSums local;
      for (int v = cy * cell; v < (cy + 1) * cell; ++v) {
        const Eigen::Vector3f* row = &cloud.points_C[static_cast<size_t>(v) * cloud.width];
        for (int u = cx * cell; u < (cx + 1) * cell; ++u) {
          if (std::isfinite(row[u].z())) local.Add(row[u]);
        }
      }
      local.AddTo(cell_sums[cy * cw + cx]);
    }
  }
  // 2. Per-cell plane fits; a cell is planar when its fit error is within the sensor noise.
  std::vector<PlaneFit>& fits = cells.fits;
  std::vector<char>& planar = cells.planar;
  std::vector<int>& order = cells.order;
  fits.assign(cell_sums.size(), PlaneFit{});
  planar.assign(cell_sums.size(), 0);
  order.clear();
  const double min_points = 0.6 * cell * cell;
  for (size_t c = 0; c < cell_sums.size(); ++c) {
    if (cell_sums[c].n < min_points) continue;
    fits[c] = FitIn<float>(cell_sums[c]);  // cells in float
    const double sig = std::max(0.002, 1.5 * SensorSigma(fits[c].mean.z()));
    if (fits[c].mse < sig * sig) {
      planar[c] = 1;
      order.push_back(static_cast<int>(c));
    }
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) { return fits[a].mse < fits[b].mse; });
  // 3. Region growing over 4-neighbour cells.
  const double cos_merge = std::cos(p.merge_angle_deg * M_PI / 180.0);
  std::deque<int> queue;
  for (int seed : order) {
    if (cell_region[seed] >= 0) continue;
    const int id = static_cast<int>(seg.regions.size());
    Sums sums = cell_sums[seed];
    PlaneFit rf = fits[seed];
    std::vector<int> members = {seed};
    cell_region[seed] = id;
    queue.assign(1, seed);
    while (!queue.empty()) {
      const int c = queue.front();
      queue.pop_front();
      const int cx = c % cw, cy = c / cw;
      const int nb[4] = {cx > 0 ? c - 1 : -1, cx + 1 < cw ? c + 1 : -1, cy > 0 ? c - cw : -1,
                         cy + 1 < ch ? c + cw : -1};
      for (int n : nb) {
        if (n < 0 || !planar[n] || cell_region[n] >= 0) continue;
        if (std::abs(rf.normal.dot(fits[n].normal)) < cos_merge) continue;
        const double off = std::abs(rf.normal.dot(fits[n].mean) + rf.d);
        if (off > CentroidTolerance(fits[n].mean.z(), cell_sums[n].n, quant_m_per_m2,
                                    Incidence(rf.normal, fits[n].mean)))
          continue;
        cell_region[n] = id;
        members.push_back(n);
        sums.Add(cell_sums[n]);
        // The plane is refined while the region is small, then held: a region that kept
        // refitting would creep across a shallow crease (floor into a 1:12 ramp).
        if (members.size() <= 24) rf = Fit(sums);
        queue.push_back(n);
      }
    }
    if (static_cast<int>(members.size()) < p.min_region_cells) {
      for (int m : members) cell_region[m] = -2;  // tried; too small to be a plane
      continue;
    }
    seg.regions.push_back(sums);
  }
  for (auto& r : cell_region) r = std::max(r, -1);
  // 4. Merge coplanar regions (a floor cut in two by an obstacle).
  std::vector<int> remap(seg.regions.size());
  for (size_t i = 0; i < remap.size(); ++i) remap[i] = static_cast<int>(i);
  for (size_t i = 0; i < seg.regions.size(); ++i) {
    if (remap[i] != static_cast<int>(i)) continue;
    for (size_t j = i + 1; j < seg.regions.size(); ++j) {
      if (remap[j] != static_cast<int>(j)) continue;
      const PlaneFit a = Fit(seg.regions[i]), b = Fit(seg.regions[j]);
      if (std::abs(a.normal.dot(b.normal)) < std::cos(5 * M_PI / 180)) continue;
      const double tol = CentroidTolerance(std::max(a.mean.z(), b.mean.z()), 16, quant_m_per_m2);
      if (std::abs(a.normal.dot(b.mean) + a.d) > tol || std::abs(b.normal.dot(a.mean) + b.d) > tol)
        continue;
      seg.regions[i].Add(seg.regions[j]);
      remap[j] = static_cast<int>(i);
    }
  }
  std::vector<int> compact(seg.regions.size(), -1);
  std::vector<Sums> kept;
  for (size_t i = 0; i < seg.regions.size(); ++i) {
    if (remap[i] == static_cast<int>(i)) {
      compact[i] = static_cast<int>(kept.size());
      kept.push_back(seg.regions[i]);
    }
  }
  for (size_t i = 0; i < seg.regions.size(); ++i) compact[i] = compact[remap[i]];
  seg.regions = std::move(kept);
  for (auto& r : cell_region) {
    if (r >= 0) r = compact[r];
  }
  // 5. Pixel-level refinement at the boundaries, repeated with the cells relabelled from
  // their pixels so that a boundary can move by more than one cell.
  // A cell inside one region whose pixels all fitted it is not tested again.
  RefinePixels(cloud, cell, cw, ch, cell_region, cell_sums, planar, up_C, cos_level, true, whole,
               seg);
  for (int pass = 1; pass < p.refine_passes; ++pass) {
    CellsFromPixels(cloud, cell, cw, ch, seg, cell_sums, whole, cell_region);
    RefinePixels(cloud, cell, cw, ch, cell_region, cell_sums, planar, up_C, cos_level, false, whole,
                 seg);
  }
}

namespace {

// The default method: cell-based region growing (the idea of CAPE), owning its cell buffers.
class CellSegmenter final : public PlaneSegmenter {
 public:
  CellSegmenter(const PlaneParams& p, const CameraParams& cam)
      : p_(p), quant_(cam.quant_m_per_m2) {}
  void Segment(const OrganizedCloud& cloud, const Eigen::Vector3d* up_C,
               Segmentation& seg) override {
    SegmentCells(cloud, p_, quant_, up_C, seg, cells_);
  }

 private:
  PlaneParams p_;
  double quant_;
  CellScratch cells_;
};

}  // namespace

std::unique_ptr<PlaneSegmenter> MakePlaneSegmenter(const PlaneParams& p, const CameraParams& cam) {
  switch (p.method) {
    case PlaneMethod::kCells:
      return std::make_unique<CellSegmenter>(p, cam);
    case PlaneMethod::kRansac:
      return MakeRansacSegmenter(p);
    case PlaneMethod::kNormals:
      return MakeNormalsSegmenter(p);
  }
  throw std::invalid_argument("unknown plane method");
}

void SegmentPlanes(PlaneSegmenter& method, FrameState& s) {
  method.Segment(s.cloud, s.has_up_C ? &s.up_C : nullptr, s.seg);
  s.fits.clear();
  s.fits.reserve(s.seg.regions.size());
  for (const auto& r : s.seg.regions) s.fits.push_back(Fit(r));
}

}  // namespace wayfind::stack::internal
