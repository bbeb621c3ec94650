// Stage: obstacles and bumps (the obstacle paper's chain). Points above the floor (beyond
// its noise, the model's and as measured) that no classified surface explains go into a
// voxel grid in G (pass-through ahead); connected voxels (26-neighbourhood) are clusters,
// a fragment inside a larger one's box joining it; their points' boxes, clear of the
// floor's noise, are reported as bumps (lower than bumps.max_m) or obstacles, unless sloped
// ground, except what lies on the stair's own footprint (or, beyond stairs going up,
// across their width), flush on a wall, behind a wall's surface as its end face (a jamb),
// or is a side wall's sliver in the view's corner.
#include <algorithm>
#include <cmath>
#include <deque>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {

constexpr double kFlushM = 0.1;      // how far in front of a wall a thing is flush on it
constexpr double kWallReachM = 0.5;  // how far beyond a wall's seen extent it goes on
constexpr int kMinWallPixels = 300;
constexpr double kJambM = 0.1;  // a jamb's width along its wall, and its reach past the wall's ends
constexpr size_t kMaxWalls = 16;

// The voxel grid over the ground ahead: x in [0, range), y in [-2.5, 2.5), z from the floor
// up 2 m.
struct VoxelGrid {
  double vs = 0.04, floor_z = 0;
  int nx = 0, ny = 0, nz = 0;
  long Of(const Eigen::Vector3f& q) const {
    const int ix = static_cast<int>(q.x() / vs), iy = static_cast<int>((q.y() + 2.5) / vs),
              iz = static_cast<int>((q.z() - floor_z) / vs);
    if (q.x() < 0 || ix >= nx || iy < 0 || iy >= ny || iz < 0 || iz >= nz) return -1;
    return (static_cast<long>(iz) * ny + iy) * nx + ix;
  }
  size_t size() const { return static_cast<size_t>(nx) * ny * nz; }
};

// Sloped ground no class took (a ramp beyond a landing, seen from the stairs below it): a
// plane within the sensor's noise, rising 1.5-12 deg (as SlopedGround), 0.5 m or more each
// way, wholly 0.3 m or more above the floor (too high for a ramp one steps onto from here:
// Classify's bound; nearer the floor, a tilted plane may be a low box's top fit with the
// floor behind it). Ground one may walk: what stands on it, or its face towards the camera,
// is in the way; its surface is not.
bool SlopedPlane(const FrameState& s, size_t k) {
  const Plane& pl = s.report.planes[k];
  const double up = std::abs(pl.normal_G.z());
  if (!s.planar[k] || up < std::cos(kSlopedMaxDeg * M_PI / 180) ||
      up > std::cos(kSlopedMinDeg * M_PI / 180) || pl.min_G.z() - s.floor_z < 0.3)
    return false;
  const Eigen::Vector3d ext = pl.max_G - pl.min_G;
  return ext.x() >= 0.5 && ext.y() >= 0.5;
}

// Whether point i is a candidate: ahead, above the floor, and not on a classified surface
// (or sloped ground, SlopedPlane).
class Candidates {
 public:
  Candidates(const BumpParams& bumps, double near_m, double far_m, const NoiseByRange& noise,
             const FrameState& s)
      : bumps_(bumps), near_m_(near_m), far_m_(far_m), noise_(noise), s_(s) {
    // Points near a classified plane (within its extent) are that surface, not an obstacle.
    // The planes are tested in float: the tolerance is centimetres at metres.
    for (size_t k = 0; k < s.report.planes.size(); ++k) {
      const Plane& pl = s.report.planes[k];
      if (pl.cls == Label::kUnknown || pl.cls == Label::kCeiling ||
          (pl.cls == Label::kOther && !SlopedPlane(s, k)))
        continue;
      Surface w;
      w.lo = (pl.min_G.array() - 0.1).cast<float>();
      w.hi = (pl.max_G.array() + 0.1).cast<float>();
      w.plane << pl.normal_G.cast<float>(), static_cast<float>(pl.d);
      // A floor point was weighed against the floor one stands on above, with the noise in
      // height; other levels still take their own points.
      w.skip_floor_points = pl.cls == Label::kFloor && std::abs(pl.height_m) < kFloorLevelTol;
      surfaces_.push_back(w);
    }
  }
  bool operator()(size_t i) const {
    const Eigen::Vector3f& q = s_.pts_G[i];
    if (!std::isfinite(q.z()) || q.x() < near_m_ || q.x() > far_m_) return false;  // pass-through
    const float h = q.z() - static_cast<float>(s_.floor_z);
    if (h < bumps_.min_m || h > 2.0f) return false;
    const uint8_t l = s_.report.labels[i];
    const bool floor_point = l == static_cast<uint8_t>(Label::kFloor);
    if (!floor_point && l != 0 && l != static_cast<uint8_t>(Label::kOther)) return false;
    // Floor removal; points clearly above the floor plane (beyond its noise) stay, so that a
    // cable or a threshold shows up as a bump. A floor point's noise is the model's: its
    // depth noise runs along the ray, and its share in height is |z| / range. A point of no
    // plane must clear the floor's noise as measured at its range (another sensor's): a
    // RealSense floor's strays at 3 m joined a doorway's jambs into one obstacle.
    const float range = q.norm();
    const float clear = floor_point ? std::max(static_cast<float>(bumps_.min_m),
                                               2.5f * SensorSigma(range) * std::abs(q.z()) / range)
                                    : 2.5f * static_cast<float>(noise_.At(range));
    if (h < clear) return false;
    const float tol = std::max(0.03f, 3 * SensorSigma(q.x()));
    for (const Surface& w : surfaces_) {
      if (floor_point && w.skip_floor_points) continue;
      if ((q.array() < w.lo).any() || (q.array() > w.hi).any()) continue;
      if (std::abs(w.plane.head<3>().dot(q) + w.plane[3]) < tol)
        return false;  // G shares C's origin
    }
    return true;
  }

 private:
  struct Surface {
    Eigen::Array3f lo, hi;  // the plane's extent in G, 0.1 m wider
    Eigen::Vector4f plane;  // normal_G, d
    bool skip_floor_points = false;
  };
  const BumpParams& bumps_;
  float near_m_, far_m_;
  const NoiseByRange& noise_;
  const FrameState& s_;
  std::vector<Surface> surfaces_;
};

// Connected voxels holding two points or more form clusters: their voxel bounds, points and
// voxel count. `occupied` lists the voxels holding points, in increasing order. Writes the
// cluster id of each clustered voxel into `label`.
void Cluster(const VoxelGrid& g, const std::vector<long>& occupied,
             const std::vector<uint16_t>& count, std::vector<int>& label,
             std::vector<ObstacleReport>& clusters, std::vector<int>& cluster_voxels) {
  std::deque<long> q;
  for (const long v0 : occupied) {
    if (count[v0] < 2 || label[v0] >= 0) continue;
    const int id = static_cast<int>(clusters.size());
    ObstacleReport ob;
    ob.min_G = Eigen::Vector3d::Constant(1e9);
    ob.max_G = Eigen::Vector3d::Constant(-1e9);
    int voxels = 0;
    label[v0] = id;
    q.assign(1, static_cast<long>(v0));
    while (!q.empty()) {
      const long v = q.front();
      q.pop_front();
      ++voxels;
      ob.points += count[v];
      const int ix = static_cast<int>(v % g.nx), iy = static_cast<int>((v / g.nx) % g.ny),
                iz = static_cast<int>(v / (static_cast<long>(g.nx) * g.ny));
      const Eigen::Vector3d lo(ix * g.vs, iy * g.vs - 2.5, iz * g.vs + g.floor_z);
      ob.min_G = ob.min_G.cwiseMin(lo);
      ob.max_G = ob.max_G.cwiseMax(lo + Eigen::Vector3d::Constant(g.vs));
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int x = ix + dx, y = iy + dy, z = iz + dz;
            if (x < 0 || y < 0 || z < 0 || x >= g.nx || y >= g.ny || z >= g.nz) continue;
            const long w = (static_cast<long>(z) * g.ny + y) * g.nx + x;
            if (count[w] < 2 || label[w] >= 0) continue;
            label[w] = id;
            q.push_back(w);
          }
        }
      }
    }
    clusters.push_back(ob);
    cluster_voxels.push_back(voxels);
  }
}

// The ground's height under a box in G: the floor's, or a ramp's beneath it (its plane at
// the box's middle, where the ramp's extent holds it).
double GroundZ(const SceneReport& r, double floor_z, const Eigen::Vector3d& lo,
               const Eigen::Vector3d& hi) {
  const Eigen::Vector3d mid = (lo + hi) / 2;
  double z = floor_z;
  for (const Plane& pl : r.planes) {
    if (pl.cls != Label::kRamp || std::abs(pl.normal_G.z()) < 0.5 ||
        (hi.head<2>().array() < pl.min_G.head<2>().array() - 0.3).any() ||
        (lo.head<2>().array() > pl.max_G.head<2>().array() + 0.3).any())
      continue;
    const double rz = PlaneZAt(pl, mid.x(), mid.y());
    if (std::abs(rz - lo.z()) < std::abs(z - lo.z())) z = rz;
  }
  return z;
}

}  // namespace

void ObstacleStage::Run(const ObstacleParams& p, const BumpParams& bumps, const CameraParams& cam,
                        FrameState& s) {
  SceneReport& r = s.report;
  floor_noise_.Clear();
  if (!r.floor_found) return;
  // The floor's height noise, measured on its points (every third, within 0.1 m of its
  // height).
  const float fz = static_cast<float>(s.floor_z);
  for (size_t i = 0; i < s.pts_G.size(); i += 3) {
    if (r.labels[i] != static_cast<uint8_t>(Label::kFloor)) continue;
    const Eigen::Vector3f& q = s.pts_G[i];
    const float h = q.z() - fz;
    if (std::abs(h) < 0.1f) floor_noise_.Add(q.norm(), h);
  }
  floor_noise_.Measure();
  VoxelGrid g;
  g.vs = p.voxel_m;
  g.floor_z = s.floor_z;
  const double far_m = p.pass_far_m > 0 ? p.pass_far_m : cam.range_m;
  g.nx = static_cast<int>(std::ceil(far_m / g.vs));
  g.ny = static_cast<int>(std::ceil(5.0 / g.vs));
  g.nz = static_cast<int>(std::ceil(2.0 / g.vs));
  // The grid is cleared once and then only where the last frame wrote.
  if (voxel_count_.size() != g.size()) {
    voxel_count_.assign(g.size(), 0);
    voxel_label_.assign(g.size(), -1);
    occupied_.clear();
  }
  for (const long v : occupied_) {
    voxel_count_[v] = 0;
    voxel_label_[v] = -1;
  }
  occupied_.clear();
  const Candidates candidate(bumps, p.pass_near_m, far_m, floor_noise_, s);
  const size_t N = s.pts_G.size();
  candidates_.clear();
  for (size_t i = 0; i < N; ++i) {
    const long v = candidate(i) ? g.Of(s.pts_G[i]) : -1;
    if (v < 0) continue;
    candidates_.emplace_back(static_cast<uint32_t>(i), v);
    if (voxel_count_[v] == 0) occupied_.push_back(v);
    if (voxel_count_[v] < 65535) ++voxel_count_[v];
  }
  std::sort(occupied_.begin(), occupied_.end());
  std::vector<ObstacleReport> clusters;
  std::vector<int> cluster_voxels;
  Cluster(g, occupied_, voxel_count_, voxel_label_, clusters, cluster_voxels);
  // A fragment within a larger cluster's box, grown by a voxel and a half, is of that cluster: a
  // face seen at a grazing angle leaves voxels too sparse to connect its pieces.
  std::vector<int>& parent = cluster_parent_;
  parent.resize(clusters.size());
  bool merged = false;
  for (size_t c = 0; c < clusters.size(); ++c) {
    parent[c] = static_cast<int>(c);
    for (size_t b = 0; b < clusters.size(); ++b) {
      if (cluster_voxels[b] <= cluster_voxels[c] ||
          (parent[c] != static_cast<int>(c) &&
           cluster_voxels[b] <= cluster_voxels[static_cast<size_t>(parent[c])]))
        continue;
      if ((clusters[c].min_G.array() >= clusters[b].min_G.array() - 1.5 * g.vs).all() &&
          (clusters[c].max_G.array() <= clusters[b].max_G.array() + 1.5 * g.vs).all())
        parent[c] = static_cast<int>(b);
    }
    merged = merged || parent[c] != static_cast<int>(c);
  }
  if (merged) {
    // Each to its root: a larger cluster is never inside a smaller one, so chains end.
    for (size_t c = 0; c < clusters.size(); ++c) {
      size_t root = c;
      while (parent[root] != static_cast<int>(root)) root = static_cast<size_t>(parent[root]);
      parent[c] = static_cast<int>(root);
    }
    for (size_t c = 0; c < clusters.size(); ++c) {
      const size_t root = static_cast<size_t>(parent[c]);
      if (root == c) continue;
      cluster_voxels[root] += cluster_voxels[c];
      clusters[root].points += clusters[c].points;
      cluster_voxels[c] = 0;
    }
    for (const long v : occupied_)
      if (voxel_label_[v] >= 0) voxel_label_[v] = parent[static_cast<size_t>(voxel_label_[v])];
  }
  // Boxes from the cluster's points (tighter than voxel bounds), then labels.
  std::vector<Eigen::Vector3d> lo(clusters.size(), Eigen::Vector3d::Constant(1e9)),
      hi(clusters.size(), Eigen::Vector3d::Constant(-1e9));
  // And the image columns and mean row of its pixels, for how far the view reaches beside it.
  const int W = s.cloud.width;
  std::vector<int> col_lo(clusters.size(), W), col_hi(clusters.size(), -1);
  std::vector<double> row_sum(clusters.size(), 0.0);
  std::vector<int> row_lo(clusters.size(), 1 << 30);
  std::vector<int> pixels(clusters.size(), 0);
  // And the sums of its points, for the plane they fit.
  std::vector<Sums> sums(clusters.size());
  // And how many of its points lie flush on each wall: in front of its plane by kFlushM at
  // most, or behind it within the noise.
  walls_.clear();
  for (size_t k = 0; k < r.planes.size() && walls_.size() < kMaxWalls; ++k) {
    const Plane& pl = r.planes[k];
    if (pl.cls == Label::kWall && pl.pixels >= kMinWallPixels && std::abs(pl.normal_G.z()) < 0.3)
      walls_.push_back(static_cast<int>(k));
  }
  const size_t nw = walls_.size();
  flush_.assign(clusters.size() * nw, 0);
  for (const auto& [i, v] : candidates_) {
    if (voxel_label_[v] < 0) continue;
    const int c = voxel_label_[v];
    const Eigen::Vector3d q = s.pts_G[i].cast<double>();
    for (size_t w = 0; w < nw; ++w) {
      const double d = CameraSideDistance(r.planes[static_cast<size_t>(walls_[w])], q);
      flush_[c * nw + w] += d <= kFlushM && d >= -std::max(0.03, 3 * SensorSigma(q.norm()));
    }
    sums[c].Add(q);
    lo[c] = lo[c].cwiseMin(q);
    hi[c] = hi[c].cwiseMax(q);
    const int u = static_cast<int>(i % W);
    col_lo[c] = std::min(col_lo[c], u);
    col_hi[c] = std::max(col_hi[c], u);
    row_sum[c] += static_cast<double>(i / W);
    row_lo[c] = std::min(row_lo[c], static_cast<int>(i / W));
    ++pixels[c];
  }
  const sensors::Intrinsics& k = s.cloud.intrinsics;
  // The lateral slope (y / x in G) of the image's border column u at row v.
  auto border_slope = [&](int u, double v) {
    const Eigen::Vector3d ray = r.R_GC * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
    return ray.x() > 1e-6 ? ray.y() / ray.x() : (u < k.cx ? 1e9 : -1e9);
  };
  // The stairs' own footprint: what lies there is part of the stair.
  Eigen::Vector3d stair_lo = Eigen::Vector3d::Constant(1e9),
                  stair_hi = Eigen::Vector3d::Constant(-1e9);
  for (const auto& pl : r.planes) {
    if (pl.cls == Label::kStairTread || pl.cls == Label::kStairRiser) {
      stair_lo = stair_lo.cwiseMin(pl.min_G);
      stair_hi = stair_hi.cwiseMax(pl.max_G);
    }
  }
  std::vector<int> kind(clusters.size(), 0);  // 0 dropped, 1 bump, 2 obstacle, 3 wall
  for (size_t c = 0; c < clusters.size(); ++c) {
    if (cluster_voxels[c] < p.min_cluster_voxels) continue;
    const Eigen::Vector3d mid = (lo[c] + hi[c]) / 2;
    if (r.stairs.found && (mid.array() > stair_lo.array() - 0.1).all() &&
        (mid.array() < stair_hi.array() + 0.1).all())
      continue;
    // Beyond the first edge of stairs going up, across their width, lies more stair: a
    // cluster within it, or half of it or more (a flight seen at an angle, or wider than
    // its treads seen so far).
    if (r.stairs.found && r.stairs.up && lo[c].x() > r.stairs.distance_m - 0.1) {
      const double across = std::min(hi[c].y(), stair_hi.y()) - std::max(lo[c].y(), stair_lo.y());
      if ((lo[c].y() > stair_lo.y() - 0.1 && hi[c].y() < stair_hi.y() + 0.1) ||
          across >= 0.5 * (hi[c].y() - lo[c].y()))
        continue;
    }
    // A thin thing flush on a wall, within the wall's reach, is the wall's: the strips its
    // plane left out (noise at range, a corner's rounding), a skirting, a pipe. Nothing
    // that deep stands in the way.
    bool on_wall = false;
    for (size_t w = 0; w < nw && !on_wall; ++w) {
      const Plane& pl = r.planes[static_cast<size_t>(walls_[w])];
      on_wall = flush_[c * nw + w] >= 0.95 * pixels[c] &&
                (lo[c].head<2>().array() > pl.min_G.head<2>().array() - kWallReachM).all() &&
                (hi[c].head<2>().array() < pl.max_G.head<2>().array() + kWallReachM).all();
    }
    // Or a wall's end face (a doorway's jamb, seen edge-on): narrow along the wall and
    // deeper across it than it is wide (no pole), behind the wall's surface within a wall's
    // thickness, within the wall's extent (as segmentation may join the pieces of a wall
    // across its doorway): seen past the wall's end, where nothing stands in the way.
    for (size_t w = 0; w < nw && !on_wall; ++w) {
      const Plane& pl = r.planes[static_cast<size_t>(walls_[w])];
      if (pl.normal_G.head<2>().norm() < 0.9) continue;
      const auto [c0, c1] = AlongExtent(pl.normal_G, lo[c], hi[c]);
      const auto [w0, w1] = AlongExtent(pl.normal_G, pl.min_G, pl.max_G);
      if (c1 - c0 > kJambM || c0 < w0 - kJambM || c1 > w1 + kJambM) continue;
      const auto [d_lo, d_hi] = SideDistanceExtent(pl, lo[c], hi[c], pl.centroid_G.z());
      on_wall = d_hi < 0.05 && d_lo > -kWallThicknessM && d_hi - d_lo >= 2 * (c1 - c0);
    }
    // Or the part of a side wall in the view's corner, too small for a plane of its own
    // (seen with the camera pitched far down): its points on a plane upright within 20 deg
    // and along the way within 27, rising from the ground (the floor, or a ramp), and cut by
    // the view's side on its own side or by its top.
    const bool at_left = col_lo[c] <= s.col_lo + 1, at_right = col_hi[c] >= s.col_hi - 1;
    if (!on_wall && sums[c].n >= 20 &&
        ((at_left && lo[c].y() > 0) || (at_right && hi[c].y() < 0) || row_lo[c] <= 1) &&
        lo[c].z() - GroundZ(r, s.floor_z, lo[c], hi[c]) < 0.15) {
      const PlaneFit f = Fit(sums[c]);
      const double range = ((lo[c] + hi[c]) / 2).norm();
      on_wall = std::abs(f.normal.z()) < 0.35 && RunsAlongTheWay(f.normal) &&
                std::sqrt(f.mse) < std::max(0.01, 2 * SensorSigma(range));
    }
    if (on_wall) {
      kind[c] = 3;
      continue;
    }
    ObstacleReport ob = clusters[c];
    ob.min_G = lo[c];
    ob.max_G = hi[c];
    ob.center_G = (lo[c] + hi[c]) / 2;
    ob.height_m = hi[c].z() - s.floor_z;
    ob.width_m = hi[c].y() - lo[c].y();
    ob.distance_m = std::max(0.0, lo[c].x());
    ob.bearing_rad = std::atan2(ob.center_G.y(), ob.center_G.x());
    // Within a pixel of the image's side (its outermost columns with depth), it goes on out
    // of view.
    const double row = row_sum[c] / std::max(1, pixels[c]);
    const double near_x = std::max(lo[c].x(), 0.1);
    ob.seen_left_m =
        at_left ? 0.0 : std::max(0.0, near_x * border_slope(s.col_lo, row) - hi[c].y());
    ob.seen_right_m =
        at_right ? 0.0 : std::max(0.0, lo[c].y() - near_x * border_slope(s.col_hi, row));
    // A bump or an obstacle must stand clear of the floor's noise at its range: depth noise
    // is correlated over tens of pixels, so a patch of floor can rise a few sigma as a whole.
    // The depth quantisation step (a whole patch can sit one step off) counts too.
    {
      const double range = std::max(0.3, ob.center_G.norm());
      // The noise model's, or four times the floor's as measured at this range (another
      // sensor's noise).
      const HeightNoise n = HeightNoiseAt(range, ob.center_G.z(), cam.quant_m_per_m2);
      const double measured = floor_noise_.At(range);
      if (ob.height_m < std::max(4.0 * n.sigma_m + n.step_m, 4.0 * measured)) continue;
      const double sigma = std::max(n.sigma_m, measured);
      // Its top is its highest point, raised by the noise (about two sigma over a cluster's
      // points): a 3 cm cable at 3 m stands 6 cm. Bump or obstacle is judged without that.
      kind[c] = ob.height_m - 2.0 * sigma < bumps.max_m ? 1 : 2;
      // Sloped along the way, ground no ramp plane took: low, a ramp's foot, not a bump;
      // higher, a ramp beyond a landing seen from the stairs below it or a ramp's far part,
      // its plane split off: ground one may walk, not a thing in the way (what stands on it
      // or its face towards the camera is). An obstacle's plane is judged within twice the
      // model's height noise at its range.
      const double rms = kind[c] == 1 ? kSlopedRmsM : std::max(kSlopedRmsM, 2.0 * n.sigma_m);
      if (SlopedGround(sums[c], hi[c].x() - lo[c].x(), ob.width_m, rms)) continue;
    }
    (kind[c] == 1 ? r.bumps : r.obstacles).push_back(ob);
  }
  for (const auto& [i, v] : candidates_) {
    if (voxel_label_[v] < 0) continue;
    const int k = kind[voxel_label_[v]];
    if (k == 1) r.labels[i] = static_cast<uint8_t>(Label::kBump);
    if (k == 2) r.labels[i] = static_cast<uint8_t>(Label::kObstacle);
    if (k == 3) r.labels[i] = static_cast<uint8_t>(Label::kWall);
  }
  auto by_distance = [](const ObstacleReport& a, const ObstacleReport& b) {
    return a.distance_m < b.distance_m;
  };
  std::sort(r.obstacles.begin(), r.obstacles.end(), by_distance);
  std::sort(r.bumps.begin(), r.bumps.end(), by_distance);
}

}  // namespace wayfind::stack::internal
