// Stage: planes. Plane segmentation in the camera frame C: plane fits, the default cell-based
// region growing, the method factory. RANSAC and normals have files of their own;
// classification into floor, walls, ... happens later in the gravity frame (classify.cc).
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include <stdexcept>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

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

PlaneFit FitCell(const Sums& s, double mse_max) {
  PlaneFit f;
  if (s.n < 3) return f;
  f.mean = s.s / s.n;
  const Eigen::Matrix3d C = s.ss / s.n - f.mean * f.mean.transpose();
  // det(C - l I) = -l^3 + t l^2 - m l + D; Newton from l = 0 rises monotonically to the
  // smallest root (all roots are real and >= 0).
  const double t = C.trace();
  const double m = C(0, 0) * C(1, 1) - C(0, 1) * C(0, 1) + C(0, 0) * C(2, 2) - C(0, 2) * C(0, 2) +
                   C(1, 1) * C(2, 2) - C(1, 2) * C(1, 2);
  const double D = C.determinant();
  if (!(m > 1e-30) || !(t > 0)) return FitIn<float>(s);
  double l = 0;
  for (int it = 0; it < 30; ++it) {
    const double p = ((-l + t) * l - m) * l + D, dp = (-3 * l + 2 * t) * l - m;
    if (!(dp < 0)) break;
    const double step = -p / dp;
    l += step;
    if (l >= mse_max || step <= 1e-7 * l) break;
  }
  // The normal: the largest cross product of two rows of C - l I.
  Eigen::Matrix3d A = C;
  A.diagonal().array() -= l;
  const Eigen::Vector3d c01 = A.row(0).cross(A.row(1)), c02 = A.row(0).cross(A.row(2)),
                        c12 = A.row(1).cross(A.row(2));
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const Eigen::Vector3d& c = n01 >= n02 ? (n01 >= n12 ? c01 : c12) : (n02 >= n12 ? c02 : c12);
  const double nc = std::max({n01, n02, n12});
  // Two eigenvalues alike (points along a line): the rows are nearly parallel.
  if (!(nc > 1e-12 * t * t * t * t)) return FitIn<float>(s);
  f.normal = c / std::sqrt(nc);
  f.mse = std::max(0.0, l);
  // The middle eigenvalue: the smaller root of l^2 - (t - l0) l + (m - l0 (t - l0)).
  const double sum = t - l, prod = m - l * sum;
  f.second = std::max(0.0, 0.5 * (sum - std::sqrt(std::max(0.0, sum * sum - 4 * prod))));
  if (f.normal.dot(f.mean) > 0) f.normal = -f.normal;
  f.d = -f.normal.dot(f.mean);
  return f;
}

namespace {

// Pixels farther than this from a plane may still be on it (model error, edges).
constexpr double kMinPixelTol = 0.012;

// A pixel's distance tolerance to a plane at depth z: 3 sigma of the sensor noise, at least
// kMinPixelTol.
inline float PixelTolerance(float z) {
  const float t = 3.0f * SensorSigma(z), min_tol = static_cast<float>(kMinPixelTol);
  return t > min_tol ? t : min_tol;
}

#ifdef __SSE2__
// Four points (xyz interleaved) as columns x, y, z.
struct Xyz4 {
  __m128 x, y, z;
};
inline Xyz4 Load4(const Eigen::Vector3f* q) {
  const float* f = q->data();
  const __m128 a = _mm_loadu_ps(f), b = _mm_loadu_ps(f + 4), c = _mm_loadu_ps(f + 8);
  return {_mm_shuffle_ps(a, _mm_shuffle_ps(b, c, _MM_SHUFFLE(0, 1, 0, 2)), _MM_SHUFFLE(2, 0, 3, 0)),
          _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 0, 1)),
                         _mm_shuffle_ps(b, c, _MM_SHUFFLE(0, 2, 0, 3)), _MM_SHUFFLE(2, 0, 2, 0)),
          _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 1, 0, 2)),
                         _mm_shuffle_ps(c, c, _MM_SHUFFLE(0, 3, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0))};
}
inline float HorizontalSum(__m128 v) {
  alignas(16) float f[4];
  _mm_store_ps(f, v);
  return (f[0] + f[1]) + (f[2] + f[3]);
}
#endif

// The sums of the valid pixels of cell (cx, cy), only those `labels` gives to region `r`
// when `labels` is given, about the cell's first valid pixel.
LocalSums SumCell(const OrganizedCloud& cloud, int cell, int cx, int cy, const int* labels, int r) {
  LocalSums l;
  const size_t first_row = static_cast<size_t>(cy) * cell * cloud.width + cx * cell;
#ifdef __SSE2__
  if (cell % 4 == 0) {
    const Eigen::Vector3f* o = nullptr;
    for (int v = 0; v < cell && !o; ++v) {
      const Eigen::Vector3f* row =
          &cloud.points_C[first_row + static_cast<size_t>(v) * cloud.width];
      for (int u = 0; u < cell; ++u) {
        if (!std::isnan(row[u].z())) {
          o = &row[u];
          break;
        }
      }
    }
    if (!o) return l;
    const __m128 ox = _mm_set1_ps(o->x()), oy = _mm_set1_ps(o->y()), oz = _mm_set1_ps(o->z()),
                 one = _mm_set1_ps(1.0f);
    const __m128i rv = _mm_set1_epi32(r);
    __m128 n = _mm_setzero_ps(), x = n, y = n, z = n, xx = n, xy = n, xz = n, yy = n, yz = n,
           zz = n;
    for (int v = 0; v < cell; ++v) {
      const size_t row = first_row + static_cast<size_t>(v) * cloud.width;
      for (int u = 0; u < cell; u += 4) {
        const Xyz4 p = Load4(&cloud.points_C[row + u]);
        __m128 m = _mm_cmpord_ps(p.z, p.z);
        if (labels) {
          const __m128i lab = _mm_loadu_si128(reinterpret_cast<const __m128i*>(&labels[row + u]));
          m = _mm_and_ps(m, _mm_castsi128_ps(_mm_cmpeq_epi32(lab, rv)));
        }
        const __m128 a = _mm_and_ps(m, _mm_sub_ps(p.x, ox)), b = _mm_and_ps(m, _mm_sub_ps(p.y, oy)),
                     c = _mm_and_ps(m, _mm_sub_ps(p.z, oz));
        n = _mm_add_ps(n, _mm_and_ps(m, one));
        x = _mm_add_ps(x, a);
        y = _mm_add_ps(y, b);
        z = _mm_add_ps(z, c);
        xx = _mm_add_ps(xx, _mm_mul_ps(a, a));
        xy = _mm_add_ps(xy, _mm_mul_ps(a, b));
        xz = _mm_add_ps(xz, _mm_mul_ps(a, c));
        yy = _mm_add_ps(yy, _mm_mul_ps(b, b));
        yz = _mm_add_ps(yz, _mm_mul_ps(b, c));
        zz = _mm_add_ps(zz, _mm_mul_ps(c, c));
      }
    }
    l.n = static_cast<int>(HorizontalSum(n));
    if (l.n == 0) return l;
    l.o = *o;
    l.x = HorizontalSum(x);
    l.y = HorizontalSum(y);
    l.z = HorizontalSum(z);
    l.xx = HorizontalSum(xx);
    l.xy = HorizontalSum(xy);
    l.xz = HorizontalSum(xz);
    l.yy = HorizontalSum(yy);
    l.yz = HorizontalSum(yz);
    l.zz = HorizontalSum(zz);
    return l;
  }
#endif
  for (int v = 0; v < cell; ++v) {
    const size_t row = first_row + static_cast<size_t>(v) * cloud.width;
    for (int u = 0; u < cell; ++u) {
      const Eigen::Vector3f& q = cloud.points_C[row + u];
      if (std::isfinite(q.z()) && (!labels || labels[row + u] == r)) l.Add(q);
    }
  }
  return l;
}

// Labels the pixels of cell (cx, cy) that `plane` (n . p + d) fits within their tolerance as
// `r`, the others -1 (an invalid pixel fails); returns how many fit.
int TestCell(const OrganizedCloud& cloud, int cell, int cx, int cy, const Eigen::Vector4f& plane,
             int r, int* labels) {
  const size_t first_row = static_cast<size_t>(cy) * cell * cloud.width + cx * cell;
  const float nx = plane[0], ny = plane[1], nz = plane[2], d = plane[3];
  int fit = 0;
#ifdef __SSE2__
  if (cell % 4 == 0) {
    const __m128 vnx = _mm_set1_ps(nx), vny = _mm_set1_ps(ny), vnz = _mm_set1_ps(nz),
                 vd = _mm_set1_ps(d), sign = _mm_set1_ps(-0.0f),
                 z0 = _mm_set1_ps(static_cast<float>(kSigmaZ0)),
                 s0 = _mm_set1_ps(static_cast<float>(kSigma0)),
                 s2 = _mm_set1_ps(static_cast<float>(kSigma2)), c3 = _mm_set1_ps(3.0f),
                 cmin = _mm_set1_ps(static_cast<float>(kMinPixelTol));
    const __m128i rv = _mm_set1_epi32(r), none = _mm_set1_epi32(-1);
    for (int v = 0; v < cell; ++v) {
      const size_t row = first_row + static_cast<size_t>(v) * cloud.width;
      for (int u = 0; u < cell; u += 4) {
        const Xyz4 p = Load4(&cloud.points_C[row + u]);
        // The same operations, in the same order, as the scalar code below.
        const __m128 s =
            _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(vnx, p.x), _mm_mul_ps(vny, p.y)),
                                  _mm_mul_ps(vnz, p.z)),
                       vd);
        const __m128 dist = _mm_andnot_ps(sign, s);
        const __m128 dz = _mm_sub_ps(p.z, z0);  // PixelTolerance
        const __m128 tol =
            _mm_max_ps(_mm_mul_ps(c3, _mm_add_ps(s0, _mm_mul_ps(_mm_mul_ps(s2, dz), dz))), cmin);
        const __m128 ok = _mm_cmple_ps(dist, tol);  // false for NaN
        const __m128i oki = _mm_castps_si128(ok);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(&labels[row + u]),
                         _mm_or_si128(_mm_and_si128(oki, rv), _mm_andnot_si128(oki, none)));
        fit += __builtin_popcount(_mm_movemask_ps(ok));
      }
    }
    return fit;
  }
#endif
  for (int v = 0; v < cell; ++v) {
    const size_t row = first_row + static_cast<size_t>(v) * cloud.width;
    for (int u = 0; u < cell; ++u) {
      const float* q = cloud.points_C[row + u].data();
      const float dist = std::abs(nx * q[0] + ny * q[1] + nz * q[2] + d);
      const bool ok = dist <= PixelTolerance(q[2]);
      labels[row + u] = ok ? r : -1;
      fit += ok;
    }
  }
  return fit;
}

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
                  bool first, CellScratch& cells, Segmentation& seg) {
  std::vector<int>& whole = cells.whole;
  const int cc = cell * cell;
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
    cells.most.assign(whole.size(), -1);
  }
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
      cells.most[c] = -1;
      if (nc == 0) continue;
      if (nc == 1 && !unclaimed && planar[c]) {
        // Inside a region, a cell that is planar by itself: its pixels are tested against the
        // region's plane, and when all fit the cell's sums go to the region whole (CAPE
        // refines only at region borders).
        const int r = cand[0];
        const int fit = TestCell(cloud, cell, cx, cy, plane[r], r, seg.pixel_region.data());
        cells.most[c] = fit > cc / 4 ? r : -1;
        if (fit == static_cast<int>(cell_sums[c].n)) {
          refit[r].Add(cell_sums[c]);
          whole[c] = r;
        } else {
          SumCell(cloud, cell, cx, cy, seg.pixel_region.data(), r).AddTo(refit[r]);
        }
        continue;
      }
      LocalSums local[9];
      Eigen::Vector4f pl[9];
      for (int k = 0; k < nc; ++k) pl[k] = plane[cand[k]];
      // The plane through the crease of candidates a and b (where both are equally far) and
      // the sides of it their centroids lie on, made when a pixel first needs them.
      struct Crease {
        Eigen::Vector3d n;
        double da, db, sa, sb;
      };
      Crease crease[9][9];
      uint16_t made[9] = {0};  // bit b of made[a]: crease[a][b] is made
      for (int v = cy * cell; v < (cy + 1) * cell; ++v) {
        for (int u = cx * cell; u < (cx + 1) * cell; ++u) {
          const size_t i = static_cast<size_t>(v) * cloud.width + u;
          const Eigen::Vector3f& q = cloud.points_C[i];
          if (!std::isfinite(q.z())) continue;
          const float thr = PixelTolerance(q.z());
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
            Crease& e = crease[bk][sk];
            if (!(made[bk] >> sk & 1)) {
              const PlaneFit& a = fits[cand[bk]];
              const PlaneFit& b = fits[cand[sk]];
              Eigen::Vector3d nb = b.normal;
              double db = b.d;
              if (a.normal.dot(nb) < 0) {
                nb = -nb;
                db = -db;
              }
              e.n = a.normal - nb;
              e.da = a.d;
              e.db = db;
              e.sa = e.n.dot(a.mean) + e.da - e.db;
              e.sb = e.n.dot(b.mean) + e.da - e.db;
              made[bk] |= static_cast<uint16_t>(1u << sk);
            }
            const double sq = e.n.dot(q.cast<double>()) + e.da - e.db;
            if (sq * e.sb > 0 && sq * e.sa < 0) k = sk;
          }
          seg.pixel_region[i] = cand[k];
          local[k].Add(q);
        }
      }
      int most = -1, most_n = cc / 4;  // a quarter of the cell at least
      for (int k = 0; k < nc; ++k) {
        local[k].AddTo(refit[cand[k]]);
        if (local[k].n > most_n) {
          most_n = local[k].n;
          most = cand[k];
        }
      }
      cells.most[c] = most;
    }
  }
  for (size_t r = 0; r < refit.size(); ++r) {
    if (refit[r].n >= 3) seg.regions[r] = refit[r];
  }
}

}  // namespace

void SegmentCells(const OrganizedCloud& cloud, const PlaneParams& p, double quant_m_per_m2,
                  const Eigen::Vector3d* up_C, Segmentation& seg, CellScratch& cells) {
  std::vector<Sums>& cell_sums = cells.sums;
  std::vector<int>& cell_region = cells.region;
  // Level candidates up to twice the horizontal tolerance: a floor fitted across a crease leans
  // more; the fit test, not the angle, tells a true slope.
  const double cos_level = std::cos(2 * p.level_fit_deg * M_PI / 180);
  const int cell = p.cell_px;
  const int cw = cloud.width / cell, ch = cloud.height / cell;
  cell_sums.assign(static_cast<size_t>(cw) * ch, Sums{});
  cell_region.assign(static_cast<size_t>(cw) * ch, -1);
  seg.regions.clear();
  // 1. Per-cell sums, in float about each cell's first valid point.
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      SumCell(cloud, cell, cx, cy, nullptr, -1).AddTo(cell_sums[cy * cw + cx]);
    }
  }
  // 2. Per-cell plane fits; a cell is planar when its fit error is within the sensor noise.
  std::vector<PlaneFit>& fits = cells.fits;
  std::vector<char>& planar = cells.planar;
  std::vector<std::pair<double, int>>& order = cells.order;
  fits.assign(cell_sums.size(), PlaneFit{});
  planar.assign(cell_sums.size(), 0);
  order.clear();
  const double min_points = 0.6 * cell * cell;
  for (size_t c = 0; c < cell_sums.size(); ++c) {
    if (cell_sums[c].n < min_points) continue;
    const double z = cell_sums[c].s.z() / cell_sums[c].n;
    const double sig = std::max(0.002, 1.5 * SensorSigma(z));
    fits[c] = FitCell(cell_sums[c], sig * sig);
    if (fits[c].mse < sig * sig) {
      planar[c] = 1;
      order.emplace_back(fits[c].mse, static_cast<int>(c));
    }
  }
  std::sort(order.begin(), order.end());  // best fit first, ties by cell index
  // 3. Region growing over 4-neighbour cells.
  const double cos_merge = std::cos(p.merge_angle_deg * M_PI / 180.0);
  std::deque<int> queue;
  for (const auto& [mse, seed] : order) {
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
        if (members.size() <= 24) rf = FitCell(sums, std::numeric_limits<double>::infinity());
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
  std::vector<PlaneFit> region_fit(seg.regions.size());
  for (size_t i = 0; i < seg.regions.size(); ++i) region_fit[i] = Fit(seg.regions[i]);
  for (size_t i = 0; i < seg.regions.size(); ++i) {
    if (remap[i] != static_cast<int>(i)) continue;
    for (size_t j = i + 1; j < seg.regions.size(); ++j) {
      if (remap[j] != static_cast<int>(j)) continue;
      const PlaneFit& a = region_fit[i];
      const PlaneFit& b = region_fit[j];
      if (std::abs(a.normal.dot(b.normal)) < std::cos(5 * M_PI / 180)) continue;
      const double tol = CentroidTolerance(std::max(a.mean.z(), b.mean.z()), 16, quant_m_per_m2);
      if (std::abs(a.normal.dot(b.mean) + a.d) > tol || std::abs(b.normal.dot(a.mean) + b.d) > tol)
        continue;
      seg.regions[i].Add(seg.regions[j]);
      region_fit[i] = Fit(seg.regions[i]);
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
  RefinePixels(cloud, cell, cw, ch, cell_region, cell_sums, planar, up_C, cos_level, true, cells,
               seg);
  for (int pass = 1; pass < p.refine_passes; ++pass) {
    // Each cell takes the region most of its pixels went to (none when none did, or when that
    // is a quarter of the cell or less), so that a region whose cells were claimed by a
    // neighbour across a shallow crease gets them back.
    cell_region = cells.most;
    RefinePixels(cloud, cell, cw, ch, cell_region, cell_sums, planar, up_C, cos_level, false, cells,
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
