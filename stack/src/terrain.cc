// Stage: terrain (the wheelchair paper). A height map over the floor in G, small gaps
// filled; the first gradient map against bump and obstacle thresholds (Cockrell et al.,
// formula 1; the bump one raised to 4 times the floor cells' noise as measured, for a
// noisier sensor); the connected averaging mask and the second gradient map for ramps; then
// the bumps the voxel stage cannot see (a 2 cm cable is within the noise of single points)
// from the grid's averaged heights, unless higher than a bump or sloped ground
// (SlopedGround). ConfirmBumps then keeps the bumps a recent frame found too.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {

// The gradient of heights `h` at cell (i, j): central differences, missing neighbours 0.
float Gradient(const DrivabilityGrid& g, const std::vector<float>& h, size_t c, int i, int j) {
  auto d = [&](int di, int dj) {
    const int x = i + di, y = j + dj;
    if (x < 0 || y < 0 || x >= g.nx || y >= g.ny) return 0.0f;
    const float o = h[static_cast<size_t>(y) * g.nx + x];
    return std::isfinite(o) ? std::abs(h[c] - o) : 0.0f;
  };
  const float gx = d(-1, 0) + d(1, 0), gy = d(0, -1) + d(0, 1);
  return std::sqrt(gx * gx + gy * gy);
}

}  // namespace

void TerrainStage::Run(const TerrainParams& p, const BumpParams& bumps,
                       const ClassifyParams& classify, const CameraParams& cam, FrameState& s) {
  SceneReport& r = s.report;
  ramp_cell_.clear();
  if (r.floor_found) {
    DrivabilityGrid& g = r.grid;
    g.cell_m = p.cell_m;
    g.nx = static_cast<int>(std::ceil(p.range_m / g.cell_m));
    g.ny = static_cast<int>(std::ceil(4.0 / g.cell_m));
    g.x0 = 0.0;
    g.y0 = -2.0;
    const size_t nc = static_cast<size_t>(g.nx) * g.ny;
    sum_.assign(nc, 0.0f);
    n_.assign(nc, 0);
    hard_.assign(nc, 0);    // cells holding obstacle, wall or stair (2) or bump (1) points
    ground_.assign(nc, 0);  // cells holding floor or ramp points
    ramp_cell_.assign(nc, 0);
    // A product, not a quotient: for cells of 0.05 and 0.1 m it gives every float point
    // within 8 m the cell the quotient does (checked over all of them); for other sizes a
    // point on a cell's border may fall on its other side.
    const double inv_cell = 1.0 / g.cell_m;
    for (size_t i = 0; i < s.pts_G.size(); ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!std::isfinite(q.z())) continue;
      const Label l = static_cast<Label>(r.labels[i]);
      if (l == Label::kCeiling) continue;
      const int ix = static_cast<int>((q.x() - g.x0) * inv_cell),
                iy = static_cast<int>((q.y() - g.y0) * inv_cell);
      if (q.x() < g.x0 || ix >= g.nx || iy < 0 || iy >= g.ny) continue;
      const size_t c = static_cast<size_t>(iy) * g.nx + ix;
      sum_[c] += static_cast<float>(q.z() - s.floor_z);
      ++n_[c];
      if (l == Label::kObstacle || l == Label::kWall || l == Label::kStairRiser ||
          l == Label::kStairTread)
        hard_[c] = 2;
      if ((l == Label::kFloor && q.z() - s.floor_z > -kNearLevel) || l == Label::kRamp)
        ground_[c] = 1;
      if (l == Label::kBump && hard_[c] == 0) hard_[c] = 1;
      if (l == Label::kRamp) ramp_cell_[c] = 1;
    }
    g.height_m.assign(nc, std::numeric_limits<float>::quiet_NaN());
    for (size_t c = 0; c < nc; ++c) {
      if (n_[c]) g.height_m[c] = sum_[c] / static_cast<float>(n_[c]);
    }
    // Fill small gaps with the mean of the neighbours that have data.
    filled_ = g.height_m;
    for (int j = 1; j + 1 < g.ny; ++j) {
      for (int i = 1; i + 1 < g.nx; ++i) {
        const size_t c = static_cast<size_t>(j) * g.nx + i;
        if (std::isfinite(g.height_m[c])) continue;
        float sum = 0;
        int n = 0;
        for (int dj = -1; dj <= 1; ++dj) {
          for (int di = -1; di <= 1; ++di) {
            const float h = g.height_m[c + dj * g.nx + di];
            if (std::isfinite(h)) {
              sum += h;
              ++n;
            }
          }
        }
        if (n >= 4) filled_[c] = sum / static_cast<float>(n);
      }
    }
    g.height_m.swap(filled_);
    // The floor cells' height noise per range bin, measured (cell means: what averaging
    // leaves of the sensor's noise, correlated or not).
    cell_noise_.Clear();
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const size_t c = static_cast<size_t>(j) * g.nx + i;
        if (n_[c] < 3 || !ground_[c] || hard_[c] || ramp_cell_[c]) continue;
        const float h = g.height_m[c];
        if (!(std::abs(h) < 0.05f)) continue;
        const double x = g.x0 + (i + 0.5) * g.cell_m, y = g.y0 + (j + 0.5) * g.cell_m;
        cell_noise_.Add(std::sqrt(x * x + y * y + s.floor_z * s.floor_z), h);
      }
    }
    cell_noise_.Measure();
    Classes(p, bumps, s);
    Smooth(p, classify.ramp_min_deg, s);
  }
  if (r.floor_found && !r.grid.cells.empty()) GridBumps(bumps, cam, s);
}

// The first gradient map with the bump and obstacle thresholds; lower ground that is not
// ground to drive on is an obstacle.
void TerrainStage::Classes(const TerrainParams& p, const BumpParams& bumps, FrameState& s) {
  DrivabilityGrid& g = s.report.grid;
  g.cells.assign(static_cast<size_t>(g.nx) * g.ny, Drivability::kUnknown);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const size_t c = static_cast<size_t>(j) * g.nx + i;
      if (!std::isfinite(g.height_m[c])) continue;
      const float gr = Gradient(g, g.height_m, c, i, j);
      // A noisier sensor's floor makes bump-sized gradients of its own: the gradient of cells
      // of noise sigma is some 3 sigma (5.5 in one cell of ten), so a bump's stands above 4
      // sigma as measured here (at 5, a rendered 2 cm cable 2.4 m ahead is lost).
      auto bump_sized = [&] {
        if (gr < p.bump_gradient_m) return false;
        const double x = g.x0 + (i + 0.5) * g.cell_m, y = g.y0 + (j + 0.5) * g.cell_m;
        return gr >= 4.0 * cell_noise_.At(std::sqrt(x * x + y * y + s.floor_z * s.floor_z));
      };
      Drivability dv = Drivability::kFloor;
      if (gr >= p.obstacle_gradient_m || hard_[c] == 2 ||
          (g.height_m[c] < -bumps.max_m && !ground_[c])) {
        dv = Drivability::kObstacle;
      } else if (hard_[c] == 1 || bump_sized()) {
        dv = Drivability::kBump;
      }
      g.cells[c] = dv;
    }
  }
}

// As the paper writes it: the mask grows from the centre cell through floor cells inside the
// window only.
void TerrainStage::AverageInWindow(int half, const DrivabilityGrid& g) {
  const size_t nc = g.cells.size();
  stamp_.assign(nc, 0);
  int stamp = 0;
  for (size_t c0 = 0; c0 < nc; ++c0) {
    if (g.cells[c0] != Drivability::kFloor) continue;
    ++stamp;
    const int ci = static_cast<int>(c0) % g.nx, cj = static_cast<int>(c0) / g.nx;
    stack_.assign(1, static_cast<int>(c0));
    stamp_[c0] = stamp;
    double sum = 0;
    int n = 0;
    while (!stack_.empty()) {
      const int e = stack_.back();
      stack_.pop_back();
      sum += g.height_m[e];
      ++n;
      const int ei = e % g.nx, ej = e / g.nx;
      const int nb[4][2] = {{ei - 1, ej}, {ei + 1, ej}, {ei, ej - 1}, {ei, ej + 1}};
      for (const auto& b : nb) {
        if (b[0] < 0 || b[1] < 0 || b[0] >= g.nx || b[1] >= g.ny) continue;
        if (std::abs(b[0] - ci) > half || std::abs(b[1] - cj) > half) continue;
        const int f = b[1] * g.nx + b[0];
        if (stamp_[f] == stamp || g.cells[f] != Drivability::kFloor) continue;
        stamp_[f] = stamp;
        stack_.push_back(f);
      }
    }
    smooth_h_[c0] = static_cast<float>(sum / n);
  }
}

// Each floor cell over the floor of its window that is connected to it anywhere in the grid.
void TerrainStage::AverageOverStretches(int half, int mask_cells, const DrivabilityGrid& g) {
  const size_t nc = g.cells.size();
  comp_.assign(nc, -1);  // connected floor stretch of each cell, -1 none
  members_.clear();      // the cells of each stretch, stretch after stretch
  comp_start_.clear();
  for (size_t c0 = 0; c0 < nc; ++c0) {
    if (g.cells[c0] != Drivability::kFloor || comp_[c0] >= 0) continue;
    const int k = static_cast<int>(comp_start_.size());
    comp_start_.push_back(static_cast<int>(members_.size()));
    comp_[c0] = k;
    stack_.assign(1, static_cast<int>(c0));
    while (!stack_.empty()) {
      const int e = stack_.back();
      stack_.pop_back();
      members_.push_back(e);
      const int ei = e % g.nx, ej = e / g.nx;
      const int nb[4][2] = {{ei - 1, ej}, {ei + 1, ej}, {ei, ej - 1}, {ei, ej + 1}};
      for (const auto& b : nb) {
        if (b[0] < 0 || b[1] < 0 || b[0] >= g.nx || b[1] >= g.ny) continue;
        const int f = b[1] * g.nx + b[0];
        if (comp_[f] >= 0 || g.cells[f] != Drivability::kFloor) continue;
        comp_[f] = k;
        stack_.push_back(f);
      }
    }
  }
  comp_start_.push_back(static_cast<int>(members_.size()));
  // A large stretch sums its window from a summed-area table of its own cells; a small one
  // pairs up its cells directly (no more work than its window holds).
  const int W = g.nx + 1;
  for (size_t k = 0; k + 1 < comp_start_.size(); ++k) {
    const int* m0 = members_.data() + comp_start_[k];
    const int* m1 = members_.data() + comp_start_[k + 1];
    if (m1 - m0 < 4 * mask_cells) {
      for (const int* a = m0; a < m1; ++a) {
        const int ai = *a % g.nx, aj = *a / g.nx;
        double sum = 0;
        int n = 0;
        for (const int* b = m0; b < m1; ++b) {
          if (std::abs(*b % g.nx - ai) > half || std::abs(*b / g.nx - aj) > half) continue;
          sum += g.height_m[*b];
          ++n;
        }
        smooth_h_[*a] = static_cast<float>(sum / n);
      }
      continue;
    }
    sat_h_.assign(static_cast<size_t>(W) * (g.ny + 1), 0.0);
    sat_n_.assign(sat_h_.size(), 0);
    for (int j = 0; j < g.ny; ++j) {
      double row_h = 0;
      int row_n = 0;
      for (int i = 0; i < g.nx; ++i) {
        const size_t c = static_cast<size_t>(j) * g.nx + i;
        if (comp_[c] == static_cast<int>(k)) {
          row_h += g.height_m[c];
          ++row_n;
        }
        const size_t t = static_cast<size_t>(j + 1) * W + i + 1;
        sat_h_[t] = sat_h_[t - W] + row_h;
        sat_n_[t] = sat_n_[t - W] + row_n;
      }
    }
    for (const int* a = m0; a < m1; ++a) {
      const int i = *a % g.nx, j = *a / g.nx;
      const size_t x0 = std::max(0, i - half), x1 = std::min(g.nx - 1, i + half) + 1,
                   y0 = std::max(0, j - half), y1 = std::min(g.ny - 1, j + half) + 1;
      const double sum =
          sat_h_[y1 * W + x1] - sat_h_[y0 * W + x1] - sat_h_[y1 * W + x0] + sat_h_[y0 * W + x0];
      const int n =
          sat_n_[y1 * W + x1] - sat_n_[y0 * W + x1] - sat_n_[y1 * W + x0] + sat_n_[y0 * W + x0];
      smooth_h_[*a] = static_cast<float>(sum / n);
    }
  }
}

// Connected averaging mask: each floor cell's height is averaged over the floor cells of a
// mask_cells window that belong to its own connected stretch of floor, so no average crosses
// an obstacle's or a bump's edge into floor beyond it. (By default connection is taken over
// the whole grid, not only inside the window: floor on both sides of a post, joined around
// it, is the same floor; mask_in_window grows it inside the window, as the paper does.) Then the
// second gradient map on the smoothed heights: floor against ramp.
void TerrainStage::Smooth(const TerrainParams& p, double ramp_min_deg, FrameState& s) {
  DrivabilityGrid& g = s.report.grid;
  smooth_h_.assign(g.cells.size(), std::numeric_limits<float>::quiet_NaN());
  const int half = p.mask_cells / 2;
  if (p.mask_in_window) {
    AverageInWindow(half, g);
  } else {
    AverageOverStretches(half, p.mask_cells, g);
  }
  const float ramp_grad = static_cast<float>(2 * g.cell_m * std::tan(ramp_min_deg * M_PI / 180));
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const size_t c = static_cast<size_t>(j) * g.nx + i;
      if (g.cells[c] != Drivability::kFloor) continue;
      if (Gradient(g, smooth_h_, c, i, j) > ramp_grad * 1.2f) g.cells[c] = Drivability::kRamp;
    }
  }
}

// Connected bump cells away from obstacles and off ramps (a ramp's own slope makes
// bump-sized gradients) are bumps, unless the voxel stage reported them already.
void TerrainStage::GridBumps(const BumpParams& bumps, const CameraParams& cam, FrameState& s) {
  SceneReport& r = s.report;
  const DrivabilityGrid& g = r.grid;
  seen_.assign(g.cells.size(), 0);
  std::vector<int> comp;
  for (int j0 = 0; j0 < g.ny; ++j0) {
    for (int i0 = 0; i0 < g.nx; ++i0) {
      const size_t c0 = static_cast<size_t>(j0) * g.nx + i0;
      if (g.cells[c0] != Drivability::kBump || seen_[c0] || ramp_cell_[c0]) continue;
      comp.assign(1, static_cast<int>(c0));
      seen_[c0] = 1;
      for (size_t k = 0; k < comp.size(); ++k) {
        const int ci = comp[k] % g.nx, cj = comp[k] / g.nx;
        for (int dj = -1; dj <= 1; ++dj) {
          for (int di = -1; di <= 1; ++di) {
            const int x = ci + di, y = cj + dj;
            if (x < 0 || y < 0 || x >= g.nx || y >= g.ny) continue;
            const size_t f = static_cast<size_t>(y) * g.nx + x;
            if (g.cells[f] == Drivability::kBump && !seen_[f] && !ramp_cell_[f]) {
              seen_[f] = 1;
              comp.push_back(static_cast<int>(f));
            }
          }
        }
      }
      int touching = 0;  // cells next to an obstacle cell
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
      std::vector<float>& heights = comp_heights_;
      heights.clear();
      Sums pts;
      for (int e : comp) {
        heights.push_back(g.height_m[e]);
        const double x = g.x0 + (e % g.nx + 0.5) * g.cell_m, y = g.y0 + (e / g.nx + 0.5) * g.cell_m;
        b.min_G = b.min_G.cwiseMin(Eigen::Vector3d(x, y, s.floor_z));
        b.max_G = b.max_G.cwiseMax(Eigen::Vector3d(x, y, s.floor_z));
        top = std::max<double>(top, g.height_m[e]);
        pts.Add(Eigen::Vector3d(x, y, g.height_m[e]));
      }
      if (SlopedGround(pts, b.max_G.x() - b.min_G.x() + g.cell_m,
                       b.max_G.y() - b.min_G.y() + g.cell_m))
        continue;  // a ramp's foot
      // Cells higher than any bump, most of them, are no bump: the top of something, or a
      // ceiling or a person above the floor where the grid's cells mix them with it.
      const auto mid_h = heights.begin() + static_cast<std::ptrdiff_t>(heights.size() / 2);
      std::nth_element(heights.begin(), mid_h, heights.end());
      if (*mid_h > bumps.max_m) continue;
      // Averaged heights at a few centimetres' quantisation steps make low gradients of
      // their own, and depth noise is correlated over tens of pixels, so a patch of floor
      // rises as a whole: a bump stands clear of both at its range (cell averages halve the
      // quantisation's share), and at least bumps.min_m above the floor.
      const Eigen::Vector3d mid((b.min_G.x() + b.max_G.x()) / 2, (b.min_G.y() + b.max_G.y()) / 2,
                                s.floor_z);
      const double range = std::max(0.3, mid.norm());
      const HeightNoise n = HeightNoiseAt(range, s.floor_z, cam.quant_m_per_m2);
      // Four times the floor cells' noise as measured at this range, too: another sensor's,
      // or one whose noise is correlated over more than a cell. A few cells of noise clear
      // that somewhere in a grid of thousands, frame after frame: beyond 2.4 m (1.7 s ahead at
      // a walking pace; a bump there is seen again nearer, under less noise) a patch smaller
      // than a cable's 0.6 m across the way must clear it by a third.
      b.distance_m = std::max(0.0, b.min_G.x() - g.cell_m / 2);
      const double small = comp.size() < 12 && b.distance_m > 2.4 ? 1.3 : 1.0;
      if (top < small * std::max({bumps.min_m, 1.5 * n.sigma_m + 0.5 * n.step_m,
                                  4.0 * cell_noise_.At(range)}))
        continue;
      b.height_m = std::min(top, bumps.max_m);
      b.max_G.z() = s.floor_z + b.height_m;
      b.center_G = (b.min_G + b.max_G) / 2;
      b.width_m = b.max_G.y() - b.min_G.y() + g.cell_m;
      b.bearing_rad = std::atan2(b.center_G.y(), b.center_G.x());
      b.points = static_cast<int>(comp.size());
      bool dup = false;  // already reported by the voxel stage
      for (const auto& o : r.bumps) dup = dup || (o.center_G - b.center_G).head<2>().norm() < 0.3;
      if (!dup && b.distance_m < 3.0) r.bumps.push_back(b);
    }
  }
}

void ConfirmBumps(FrameState& s, StackMemory& m) {
  // A bump's box found within kWindowS before, grown by how far the camera (and its G frame)
  // can have moved in between (a brisk walk's 1.5 m/s, a turn of 90 deg/s) and by noise,
  // must meet one found now.
  constexpr double kSpeedMps = 1.5, kTurnRadps = M_PI / 2, kSlackM = 0.1, kWindowS = 0.5;
  // Across the way, a cable's pieces: noise cuts a thin thing in different places each frame.
  constexpr double kAlongM = 0.5;
  std::vector<ObstacleReport>& bumps = s.report.bumps;
  const int64_t now = s.frame->stamp_ns;
  std::vector<StackMemory::SeenBump>& seen = m.recent_bumps;
  std::erase_if(seen, [&](const StackMemory::SeenBump& q) {
    return q.stamp_ns >= now || (now - q.stamp_ns) * 1e-9 > kWindowS;
  });
  auto confirmed = [&](const ObstacleReport& b) {
    for (const StackMemory::SeenBump& q : seen) {
      const double dt = (now - q.stamp_ns) * 1e-9;
      const double reach = std::max(std::abs(q.lo.y()), std::abs(q.hi.y())) + q.hi.x();
      const double grow_x = kSlackM + dt * kSpeedMps, grow_y = kAlongM + dt * kTurnRadps * reach;
      if (b.max_G.x() > q.lo.x() - grow_x && b.min_G.x() < q.hi.x() + grow_x &&
          b.max_G.y() > q.lo.y() - grow_y && b.min_G.y() < q.hi.y() + grow_y)
        return true;
    }
    return false;
  };
  std::vector<ObstacleReport>& alone = s.report.unconfirmed_bumps;
  alone.clear();
  size_t kept = 0;
  for (size_t i = 0; i < bumps.size(); ++i) {
    if (confirmed(bumps[i])) {
      bumps[kept++] = bumps[i];
    } else {
      alone.push_back(bumps[i]);
    }
  }
  bumps.resize(kept);
  // This frame's, confirmed or not, for the frames to come.
  for (const auto* list : {&bumps, &alone}) {
    for (const ObstacleReport& b : *list) seen.push_back({b.min_G, b.max_G, now});
  }
}

}  // namespace wayfind::stack::internal
