#include "eval.h"

#include "wayfind/sensors/safe_io.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>

namespace wayfind::apps::eval {

using nlohmann::json;

double Stats::Quantile(double q) const {
  if (v.empty()) return std::nan("");
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[std::min(s.size() - 1, static_cast<size_t>(q * (s.size() - 1) + 0.5))];
}

double Stats::Mean() const {
  if (v.empty()) return std::nan("");
  double a = 0;
  for (double x : v) a += x;
  return a / v.size();
}

double Counter::Rate() const { return total ? static_cast<double>(hit) / total : std::nan(""); }

int TruthToStack(int c) {
  return static_cast<int>(sensors::AsStackLabel(static_cast<sensors::LabelId>(c)));
}

void FrameTruth::SetPose(const Eigen::Isometry3d& X_WC_in) {
  X_WC = X_WC_in;
  const Eigen::Vector3d ax = X_WC.linear().col(2);
  const double yaw = std::atan2(ax.y(), ax.x());
  R_GW = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

void AddStageTimes(const stack::SceneReport& r, Totals& T) {
  for (const auto& e : r.times.Entries()) {
    if (std::string(e.name) != "color_floor" || r.color_floor) T.stage_ms[e.name].Add(e.ms);
  }
}

void AddPixels(const FrameTruth& f, const stack::SceneReport& r, double within_m, Totals& T,
               std::ostream* verbose) {
  const int s = f.downsample;
  const sensors::Intrinsics& k = f.frame->intrinsics;
  std::map<std::pair<int, int>, long> floor_err;  // this frame's floor errors
  for (int v = 0; v < r.label_height; ++v) {
    for (int u = 0; u < r.label_width; ++u) {
      const int us = u * s, vs = v * s;
      const uint16_t mm = f.frame->depth.at(us, vs);
      if (mm == 0 || mm > within_m * 1000) continue;
      const int tc = TruthToStack(f.labels->rgb[3 * (static_cast<size_t>(vs) * k.width + us)]);
      const int pc = r.labels[static_cast<size_t>(v) * r.label_width + u];
      T.confusion[{tc, pc}]++;
      if (verbose && (tc == 1) != (pc == 1)) floor_err[{tc, pc}]++;
    }
  }
  // Rough ground, cell by cell of the smoothness map (the cell's centre pixel).
  const stack::SmoothnessMap& m = r.smoothness_map;
  for (int cy = 0; cy < m.height; ++cy) {
    for (int cx = 0; cx < m.width; ++cx) {
      const int us = (cx * m.cell_px + m.cell_px / 2) * s,
                vs = (cy * m.cell_px + m.cell_px / 2) * s;
      if (us >= k.width || vs >= k.height) continue;
      const uint16_t mm = f.frame->depth.at(us, vs);
      if (mm == 0 || mm > std::min(within_m, 3.5) * 1000) continue;
      const bool truth = f.labels->rgb[3 * (static_cast<size_t>(vs) * k.width + us)] ==
                         static_cast<int>(sensors::LabelId::kRough);
      const bool pred = m.rough[static_cast<size_t>(cy) * m.width + cx] != 0;
      if (pred) {
        T.rough_precision.total++;
        T.rough_precision.hit += truth;
      }
      if (truth) {
        T.rough_recall.total++;
        T.rough_recall.hit += pred;
      }
    }
  }
  if (verbose && !floor_err.empty()) {
    *verbose << f.name << " " << f.stamp << " floor errors (truth>pred px):";
    for (const auto& [kk, n] : floor_err)
      if (n >= 500)
        *verbose << " " << stack::LabelName(static_cast<stack::Label>(kk.first)) << ">"
                 << stack::LabelName(static_cast<stack::Label>(kk.second)) << " " << n;
    *verbose << "\n";
  }
}

void AddGrid(const FrameTruth& f, const stack::SceneReport& r, Totals& T) {
  const stack::DrivabilityGrid& g = r.grid;
  if (g.cells.empty()) return;
  using D = stack::Drivability;
  using L = sensors::LabelId;
  // Truth per cell, by rank: 0 none, then floor, ramp, bump, obstacle.
  std::vector<uint8_t> truth(g.cells.size(), 0);
  const int s = f.downsample;
  const sensors::Intrinsics& k = f.frame->intrinsics;
  for (int v = 0; v < r.label_height; ++v) {
    for (int u = 0; u < r.label_width; ++u) {
      const int us = u * s, vs = v * s;
      const uint16_t mm = f.frame->depth.at(us, vs);
      if (mm == 0) continue;
      const auto tc = static_cast<L>(f.labels->rgb[3 * (static_cast<size_t>(vs) * k.width + us)]);
      uint8_t rank = 0;
      if (tc == L::kFloor || tc == L::kRough) rank = 1;
      if (tc == L::kRamp) rank = 2;
      if (tc == L::kBump) rank = 3;
      if (tc == L::kObstacle || tc == L::kWall || tc == L::kDoor || tc == L::kStairTread ||
          tc == L::kStairRiser)
        rank = 4;
      if (rank == 0) continue;
      // The pixel's point as the stack makes it (undistorted ray times depth), in G.
      const Eigen::Vector2d ray = k.PixelRay(us, vs);
      const Eigen::Vector3d p_G = r.R_GC * (Eigen::Vector3d(ray.x(), ray.y(), 1.0) * (mm * 1e-3));
      // Floor well below the one the camera stands over (the foot of stairs going down, the
      // ground beyond a platform's edge) is no ground to drive on, as the stack grades it.
      if (rank == 1 && p_G.z() < -r.camera_height_m - 0.08) rank = 4;
      const int ix = static_cast<int>(std::floor((p_G.x() - g.x0) / g.cell_m));
      const int iy = static_cast<int>(std::floor((p_G.y() - g.y0) / g.cell_m));
      if (ix < 0 || iy < 0 || ix >= g.nx || iy >= g.ny) continue;
      uint8_t& t = truth[static_cast<size_t>(iy) * g.nx + ix];
      t = std::max(t, rank);
    }
  }
  for (size_t c = 0; c < g.cells.size(); ++c) {
    if (truth[c] == 0) continue;
    static_assert(static_cast<int>(D::kObstacle) == 4, "ranks are Drivability values");
    T.grid[truth[c]][static_cast<int>(g.cells[c])]++;
  }
}

void AddColorFloor(const FrameTruth& f, const stack::SceneReport& r, Totals& T) {
  T.color_methods[r.color_method]++;
  const int s = f.downsample;
  const sensors::Intrinsics& k = f.frame->intrinsics;
  const Eigen::Matrix3d R_WC = f.X_WC.linear();
  const Eigen::Vector3d c_W = f.X_WC.translation();
  for (int v = 0; v < r.label_height; ++v) {
    for (int u = 0; u < r.label_width; ++u) {
      const int us = u * s, vs = v * s;
      const size_t i = static_cast<size_t>(v) * r.label_width + u;
      const bool truth_floor =
          TruthToStack(f.labels->rgb[3 * (static_cast<size_t>(vs) * k.width + us)]) == 1;
      const bool range = r.labels[i] == 1, colour = r.floor_expanded[i] != 0;
      if (!truth_floor && !range && !colour) continue;
      const Eigen::Vector3d d = R_WC * Eigen::Vector3d((us - k.cx) / k.fx, (vs - k.cy) / k.fy, 1.0);
      const double dist = d.z() < 0 ? c_W.z() / -d.z() * std::hypot(d.x(), d.y()) : 1e9;
      const int bin = dist < 3 ? 0 : dist < 8 ? 1 : 2;
      for (int b : {bin, dist > 4 ? 3 : -1}) {
        if (b < 0) continue;
        auto& B = T.by_dist[b];
        B.truth += truth_floor;
        B.range_pred += range;
        B.range_tp += range && truth_floor;
        B.color_pred += colour;
        B.color_tp += colour && truth_floor;
      }
      T.color_only_tp += colour && !range && truth_floor;
    }
  }
}

namespace {

// Pixels with depth labelled `a` or `b` in the truth, every fourth one sampled.
long SampledLabelPixels(const FrameTruth& f, sensors::LabelId a, sensors::LabelId b) {
  long n = 0;
  for (size_t i = 0; i < f.frame->depth.mm.size(); i += 4) {
    const int tc = f.labels->rgb[3 * i];
    n += (tc == static_cast<int>(a) || tc == static_cast<int>(b)) && f.frame->depth.mm[i] > 0;
  }
  return n;
}

// Whether a stretch along the way from d0 to d1 (G, x) lies near ahead, as false stairs and
// false ramps count it: within 4 m, and behind no more than 0.5 m.
bool NearAhead(double d0, double d1) { return std::min(d0, d1) < 4.0 && std::max(d0, d1) > -0.5; }

// The steps of a true stair in view from the truth labels back-projected, counting only
// pixels over the stair's own footprint (its width, from its first edge to 1.5 m past its
// last): the farthest level seen within 4 m (what the stack should count), and the levels
// seen within 3 m. A level is seen by its tread (the landing or the lower floor for the
// last) or by the riser that leads to it, as one sees a stair's top step from below.
void VisibleSteps(const FrameTruth& f, const scenes::StairTruth& st, int& visible, int& visible3) {
  const sensors::Intrinsics& k = f.frame->intrinsics;
  std::map<int, int> level_px;
  const double base_z = st.first_edge_W.z();
  const Eigen::Vector3d side_W = Eigen::Vector3d::UnitZ().cross(st.direction_W);
  const double length = st.steps * st.tread_m + 1.5, half_width = st.width_m / 2 + 0.1;
  for (int v = 0; v < k.height; v += 2) {
    for (int u = 0; u < k.width; u += 2) {
      const size_t i = static_cast<size_t>(v) * k.width + u;
      const int tc = f.labels->rgb[3 * i];
      const bool riser = tc == static_cast<int>(sensors::LabelId::kStairRiser);
      if (tc != 5 && tc != 1 && !riser) continue;
      const double z = f.frame->depth.mm[i] * 1e-3;
      if (z <= 0) continue;
      const Eigen::Vector3d p_W =
          f.X_WC * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      const Eigen::Vector3d rel = p_W - st.first_edge_W;
      const double s = rel.dot(st.direction_W);
      if (s < -0.1 || s > length || std::abs(rel.dot(side_W)) > half_width) continue;
      const Eigen::Vector3d pg = f.ToG(p_W);
      const double dist = std::hypot(pg.x(), pg.y());
      if (dist > 4.0) continue;
      const double h = (p_W.z() - base_z) / st.riser_m;
      int lvl = static_cast<int>(std::lround(h));
      if (riser) {
        // A riser's middle: between levels k - 1 and k going up, -(k - 1) and -k going down.
        const double frac = h - std::floor(h);
        if (frac < 0.2 || frac > 0.8) continue;
        lvl = st.up ? static_cast<int>(std::ceil(h)) : static_cast<int>(std::floor(h));
      }
      if ((st.up && lvl >= 1) || (!st.up && lvl <= -1)) level_px[lvl * 2 + (dist <= 3.0 ? 1 : 0)]++;
    }
  }
  std::map<int, int> within4, within3;
  for (const auto& [key, px] : level_px) {
    const int lvl = key >= 0 ? key / 2 : -((-key + 1) / 2);
    within4[lvl] += px;
    if (key & 1) within3[lvl] += px;
  }
  // Steps up to the farthest level seen (a first step below the image still counts).
  visible = 0;
  visible3 = 0;
  for (const auto& [lvl, px] : within4) {
    if (px >= 40) visible = std::min(std::max(visible, std::abs(lvl)), st.steps);
  }
  for (const auto& [lvl, px] : within3) visible3 += px >= 40;
}

}  // namespace

Counter AddStairs(const FrameTruth& f, const stack::SceneReport& r, Totals& T,
                  std::ostream* verbose) {
  Counter seq;
  struct InView {
    const scenes::StairTruth* st;
    int visible, visible3;
    double dist;
  };
  std::vector<InView> stairs;
  for (const auto& st : f.truth->stairs) {
    InView s{&st, 0, 0, f.ToG(st.first_edge_W).x()};
    VisibleSteps(f, st, s.visible, s.visible3);
    stairs.push_back(s);
  }
  // False stairs: frames with no stair near ahead (its first edge within 4 m, its last
  // behind no more than 0.5 m) and hardly a stair pixel in view.
  bool stair_near = false;
  for (const auto& st : f.truth->stairs) {
    const double d0 = f.ToG(st.first_edge_W).x();
    const double d1 = f.ToG(st.first_edge_W + st.direction_W * (st.steps * st.tread_m)).x();
    stair_near = stair_near || NearAhead(d0, d1);
  }
  if (!stair_near &&
      SampledLabelPixels(f, sensors::LabelId::kStairTread, sensors::LabelId::kStairRiser) < 50) {
    T.stairs_false.total++;
    T.stairs_false.hit += r.stairs.found;
    if (verbose && r.stairs.found) {
      *verbose << f.name << " " << f.stamp << " false stairs " << r.stairs.steps << " "
               << (r.stairs.up ? "up" : "down") << " at " << r.stairs.distance_m << " m\n";
    }
  }
  // The report is judged against the stair in view it lies nearest to (a walk may see two).
  const InView* judged = nullptr;
  for (const auto& s : stairs) {
    if (s.visible3 < 2 || s.dist <= 0) continue;
    if (!judged ||
        std::abs(s.dist - r.stairs.distance_m) < std::abs(judged->dist - r.stairs.distance_m)) {
      judged = &s;
    }
  }
  for (const auto& s : stairs) {
    const scenes::StairTruth& st = *s.st;
    if (s.visible3 >= 2 && s.dist > 0) {
      T.stairs_detect.total++;
      if (r.stairs.found) {
        T.stairs_detect.hit++;
        if (&s == judged) {
          T.stairs_direction.total++;
          T.stairs_direction.hit += r.stairs.up == st.up;
          T.stairs_count_visible.total++;
          T.stairs_count_visible.hit += r.stairs.steps == s.visible;
          if (r.stairs.complete) {
            T.stairs_whole.total++;
            T.stairs_whole.hit += r.stairs.steps == st.steps;
          }
          T.riser_err.Add(std::abs(r.stairs.riser_m - st.riser_m));
          if (r.stairs.tread_m > 0) T.tread_err.Add(std::abs(r.stairs.tread_m - st.tread_m));
          T.stair_dist_err.Add(std::abs(r.stairs.distance_m - s.dist));
        }
      }
      seq.total++;
      seq.hit += r.stairs.found;
    }
    if (verbose) {
      *verbose << f.name << " " << f.stamp << " stairs truth " << s.visible << " visible of "
               << st.steps << " " << (st.up ? "up" : "down") << " at " << s.dist << " m; found "
               << r.stairs.found << " " << r.stairs.steps << " " << (r.stairs.up ? "up" : "down")
               << " riser " << r.stairs.riser_m << " tread " << r.stairs.tread_m << " at "
               << r.stairs.distance_m << " m" << (r.stairs.complete ? " whole" : "")
               << (&s == judged ? " judged" : "") << "\n";
    }
  }
  return seq;
}

void AddRamps(const FrameTruth& f, const stack::SceneReport& r, Totals& T, std::ostream* verbose) {
  // Ramps within 3 m with ramp pixels in view.
  const long ramp_px = SampledLabelPixels(f, sensors::LabelId::kRamp, sensors::LabelId::kRamp);
  // A frame counts when a ramp reaches within 3 m ahead; the slope is compared with the true
  // ramp the report lies on (nearest along the walk), which may be another one.
  bool ramp_ahead = false;
  const scenes::RampTruth* match = nullptr;
  double ramp_gap = 1e9;
  for (const auto& rt : f.truth->ramps) {
    const Eigen::Vector3d s0 = f.ToG(rt.start_W), s1 = f.ToG(rt.end_W);
    const double near = std::min(s0.x(), s1.x()), far = std::max(s0.x(), s1.x());
    if (near < 3.0 && far > 0.3 && ramp_px > 300) ramp_ahead = true;
    const double gap = r.ramp.distance_m < near  ? near - r.ramp.distance_m
                       : r.ramp.distance_m > far ? r.ramp.distance_m - far
                                                 : 0.0;
    if (gap < ramp_gap) {
      ramp_gap = gap;
      match = &rt;
    }
  }
  // False ramps: frames with no ramp in view within 4 m ahead.
  bool ramp_near = false;
  for (const auto& rt : f.truth->ramps)
    ramp_near = ramp_near || NearAhead(f.ToG(rt.start_W).x(), f.ToG(rt.end_W).x());
  if (!ramp_near && ramp_px < 50) {
    T.ramps_false.total++;
    T.ramps_false.hit += r.ramp.found;
    if (verbose && r.ramp.found) {
      *verbose << f.name << " " << f.stamp << " false ramp " << r.ramp.slope_deg << " deg "
               << (r.ramp.up ? "up" : "down") << " at " << r.ramp.distance_m << " m\n";
    }
  }
  if (!ramp_ahead) return;
  T.ramps_detect.total++;
  const double truth_deg = match ? match->slope_deg : 0.0;
  if (r.ramp.found) {
    T.ramps_detect.hit++;
    T.slope_err.Add(std::abs(r.ramp.slope_deg - truth_deg));
  }
  if (verbose) {
    *verbose << f.name << " " << f.stamp << " ramp truth " << truth_deg << " deg; found "
             << r.ramp.found << " " << r.ramp.slope_deg << " deg " << (r.ramp.up ? "up" : "down")
             << " at " << r.ramp.distance_m << " m\n";
  }
}

void AddLevel(const FrameTruth& f, const stack::SceneReport& r, Totals& T, std::ostream* verbose) {
  if (!r.floor_found) return;  // not levelled, or nothing levelled against
  // Up in C: the stack's, and the truth's (W's z seen from the camera).
  const Eigen::Vector3d up = r.R_GC.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d truth = f.X_WC.linear().transpose() * Eigen::Vector3d::UnitZ();
  const double deg = std::atan2(up.cross(truth).norm(), up.dot(truth)) * 180 / M_PI;
  T.level_err.Add(deg);
  if (verbose) *verbose << f.name << " " << f.stamp << " level error " << deg << " deg\n";
}

namespace {

// The pixel (pinhole, no distortion) of a point in C, when it lies in front of the camera
// and inside the image.
std::optional<Eigen::Vector2d> PixelOf(const sensors::Intrinsics& k, const Eigen::Vector3d& p_C) {
  if (p_C.z() <= 0) return std::nullopt;
  const double u = k.fx * p_C.x() / p_C.z() + k.cx, v = k.fy * p_C.y() / p_C.z() + k.cy;
  if (u < 0 || v < 0 || u >= k.width || v >= k.height) return std::nullopt;
  return Eigen::Vector2d(u, v);
}

// The truth label id at a point in G's image (-1 when out of view).
int TruthAt(const FrameTruth& f, const stack::SceneReport& r, const Eigen::Vector3d& p_G) {
  const sensors::Intrinsics& k = f.frame->intrinsics;
  const Eigen::Vector3d p_C = r.R_GC.transpose() * p_G;  // G shares C's origin
  if (p_C.z() <= 0) return -1;
  const int u = static_cast<int>(k.fx * p_C.x() / p_C.z() + k.cx),
            v = static_cast<int>(k.fy * p_C.y() / p_C.z() + k.cy);
  if (u < 0 || v < 0 || u >= k.width || v >= k.height) return -1;
  return f.labels->rgb[3 * (static_cast<size_t>(v) * k.width + u)];
}

// Precision of the reports within 3 m; `verbose` names the ones matching no truth, with the
// truth label at their centre.
void Precision(const FrameTruth& f, const stack::SceneReport& r,
               const std::vector<stack::ObstacleReport>& reports, const std::vector<bool>& hit,
               Counter& counter, const char* what, std::ostream* verbose) {
  for (size_t q = 0; q < reports.size(); ++q) {
    const stack::ObstacleReport& o = reports[q];
    if (o.distance_m > 3.0) continue;
    counter.total++;
    counter.hit += hit[q];
    if (verbose && !hit[q]) {
      *verbose << f.name << " " << f.stamp << " unmatched " << what << " at "
               << o.center_G.transpose() << " h " << o.height_m << " w " << o.width_m << " pts "
               << o.points << " on truth " << TruthAt(f, r, o.center_G) << "\n";
    }
  }
}

}  // namespace

void AddObjects(const FrameTruth& f, const stack::SceneReport& r, Totals& T,
                std::ostream* verbose) {
  const sensors::Intrinsics& k = f.frame->intrinsics;
  std::vector<bool> matched(r.obstacles.size(), false);
  std::vector<bool> bump_matched(r.bumps.size(), false);
  for (const auto& ot : f.truth->obstacles) {
    const Eigen::Vector3d c_G = f.ToG(ot.center_W);
    // Nearest point ahead: the box's corners (a cable across the way is near all along).
    const Eigen::Vector3d ax_o(std::cos(ot.yaw_rad), std::sin(ot.yaw_rad), 0),
        ay_o(-std::sin(ot.yaw_rad), std::cos(ot.yaw_rad), 0);
    Eigen::Vector2d foot_lo = Eigen::Vector2d::Constant(1e9), foot_hi = -foot_lo;
    for (int cx = -1; cx <= 1; cx += 2) {
      for (int cy = -1; cy <= 1; cy += 2) {
        const Eigen::Vector2d corner =
            f.ToG(ot.center_W + cx * ot.size_m.x() / 2 * ax_o + cy * ot.size_m.y() / 2 * ay_o)
                .head<2>();
        foot_lo = foot_lo.cwiseMin(corner);
        foot_hi = foot_hi.cwiseMax(corner);
      }
    }
    const double near = foot_lo.x();
    // A bump report anywhere on a true object's footprint (within 0.3 m) is true.
    for (size_t q = 0; q < r.bumps.size(); ++q) {
      const auto& b = r.bumps[q];
      if (b.max_G.x() > foot_lo.x() - 0.3 && b.min_G.x() < foot_hi.x() + 0.3 &&
          b.max_G.y() > foot_lo.y() - 0.3 && b.min_G.y() < foot_hi.y() + 0.3)
        bump_matched[q] = true;
    }
    // A report on the object: its centre within 0.3 m of the report's box, or the report's
    // box on its footprint (within 0.1 m), as a table's leg is.
    auto hits = [&](const stack::ObstacleReport& o) {
      const bool centre = c_G.x() > o.min_G.x() - 0.3 && c_G.x() < o.max_G.x() + 0.3 &&
                          c_G.y() > o.min_G.y() - 0.3 && c_G.y() < o.max_G.y() + 0.3;
      const bool on_foot = o.max_G.x() > foot_lo.x() - 0.1 && o.min_G.x() < foot_hi.x() + 0.1 &&
                           o.max_G.y() > foot_lo.y() - 0.1 && o.min_G.y() < foot_hi.y() + 0.1;
      return centre || on_foot;
    };
    // Any report on a true obstacle is a true positive, seen whole or not.
    for (size_t q = 0; q < r.obstacles.size(); ++q) {
      if (hits(r.obstacles[q])) matched[q] = true;
    }
    if (near > 3.0 || near < 0.3 || !PixelOf(k, f.X_WC.inverse() * ot.center_W)) continue;
    bool as_obstacle = false;
    for (size_t q = 0; q < r.obstacles.size(); ++q) {
      if (!hits(r.obstacles[q])) continue;
      as_obstacle = true;
      if (!ot.traversable)
        T.obstacle_pos_err.Add((r.obstacles[q].center_G.head<2>() - c_G.head<2>()).norm());
    }
    const bool as_bump = std::any_of(r.bumps.begin(), r.bumps.end(), hits);
    if (ot.traversable) {
      T.bumps_as_bumps.total++;
      T.bumps_as_bumps.hit += as_bump;
      T.cable_not_obstacle.total++;
      T.cable_not_obstacle.hit += !as_obstacle;
    } else if (ot.height_m >= 0.1) {
      T.obstacles_recall.total++;
      T.obstacles_recall.hit += as_obstacle;
    }
    if (verbose) {
      *verbose << f.name << " " << f.stamp << " " << ot.kind << " h " << ot.height_m << " at "
               << c_G.transpose() << ": obstacle " << as_obstacle << " bump " << as_bump << "\n";
    }
  }
  Precision(f, r, r.obstacles, matched, T.obstacles_precision, "obstacle", verbose);
  Precision(f, r, r.bumps, bump_matched, T.bumps_precision, "bump", verbose);
}

void AddDropoffs(const FrameTruth& f, const stack::SceneReport& r, Totals& T,
                 std::ostream* verbose) {
  const sensors::Intrinsics& k = f.frame->intrinsics;
  // False drop-offs: frames with no drop-off edge, hole or top of a stair going down within
  // 4 m (any direction: a stair's top seen from beside it may be reported).
  bool drop_near = false;
  for (const auto& dt : f.truth->dropoffs) {
    const Eigen::Vector3d a = f.ToG(dt.edge_a_W), b = f.ToG(dt.edge_b_W);
    drop_near = drop_near || std::min(a.head<2>().norm(), b.head<2>().norm()) < 4.0 ||
                f.ToG((dt.edge_a_W + dt.edge_b_W) / 2).head<2>().norm() < 4.0;
  }
  for (const auto& st : f.truth->stairs) {
    drop_near = drop_near || f.ToG(st.TopEdgeW()).head<2>().norm() < 4.0 + st.width_m / 2;
  }
  for (const auto& rt : f.truth->ramps) {  // a ramp's side walls drop beside it
    drop_near = drop_near || f.ToG(rt.start_W).head<2>().norm() < 4.0 ||
                f.ToG(rt.end_W).head<2>().norm() < 4.0;
  }
  if (!drop_near) {
    T.dropoffs_false.total++;
    T.dropoffs_false.hit += r.dropoff.found;
  }
  // Drop-offs (platform edges, and stairs going down) ahead within 3 m.
  for (const auto& dt : f.truth->dropoffs) {
    const Eigen::Vector3d e_W = (dt.edge_a_W + dt.edge_b_W) / 2;
    const Eigen::Vector3d e = f.ToG(e_W);
    // Only while the edge is in the image (a down-looking camera sees 2 m or less).
    const bool in_view = PixelOf(k, f.X_WC.inverse() * e_W).has_value();
    if (!(in_view && e.x() > 0.3 && e.x() < 3.0 && std::abs(e.y()) < 1.0)) continue;
    T.dropoffs_detect.total++;
    T.dropoffs_detect.hit += r.dropoff.found;
    if (r.dropoff.found) T.dropoff_dist_err.Add(std::abs(r.dropoff.distance_m - e.x()));
    if (verbose) {
      *verbose << f.name << " " << f.stamp << " drop-off truth " << e.x() << " m; found "
               << r.dropoff.found << " at " << r.dropoff.distance_m << " m, " << r.dropoff.drop_m
               << " m down\n";
    }
  }
}

json Metrics(const Totals& T, bool color_floor) {
  auto tp = [&](int c) {
    const auto it = T.confusion.find({c, c});
    return it == T.confusion.end() ? 0L : it->second;
  };
  auto row = [&](int c) {
    long s = 0;
    for (const auto& [kk, n] : T.confusion)
      if (kk.first == c) s += n;
    return s;
  };
  auto col = [&](int c) {
    long s = 0;
    for (const auto& [kk, n] : T.confusion)
      if (kk.second == c) s += n;
    return s;
  };
  const double fp = col(1) ? static_cast<double>(tp(1)) / col(1) : std::nan("");
  const double fr = row(1) ? static_cast<double>(tp(1)) / row(1) : std::nan("");
  json out;
  out["frames"] = T.frames;
  out["valid_frames"] = T.frames_valid.hit;  // frames the stack could see
  out["valid_frame_share"] = T.frames_valid.Rate();
  out["floor"] = {{"precision", fp},
                  {"recall", fr},
                  {"f1", 2 * fp * fr / (fp + fr)},
                  {"iou", static_cast<double>(tp(1)) / std::max(1L, row(1) + col(1) - tp(1))}};
  json iou;
  for (int c = 1; c <= 8; ++c) {
    const long u = row(c) + col(c) - tp(c);
    if (u > 0) iou[stack::LabelName(static_cast<stack::Label>(c))] = static_cast<double>(tp(c)) / u;
  }
  out["iou"] = iou;
  // Pixel confusion: truth class -> predicted class -> pixels.
  json conf = json::object();
  for (const auto& [kk, n] : T.confusion)
    conf[stack::LabelName(static_cast<stack::Label>(kk.first))]
        [stack::LabelName(static_cast<stack::Label>(kk.second))] = n;
  out["confusion"] = conf;
  out["confusion_layout"] = "confusion[truth class][predicted class] = pixels";
  out["stairs"] = {{"frames_with_2_steps_within_3m", T.stairs_detect.total},
                   {"detection_rate", T.stairs_detect.Rate()},
                   {"step_count_exact_rate", T.stairs_count_visible.Rate()},
                   {"frames_count_whole", T.stairs_whole.total},
                   {"whole_count_exact_rate", T.stairs_whole.Rate()},
                   {"direction_right_rate", T.stairs_direction.Rate()},
                   {"riser_error_m_mean", T.riser_err.Mean()},
                   {"riser_error_m_p95", T.riser_err.Quantile(0.95)},
                   {"tread_error_m_mean", T.tread_err.Mean()},
                   {"distance_error_m_mean", T.stair_dist_err.Mean()},
                   {"frames_without_stairs", T.stairs_false.total},
                   {"false_stairs_rate", T.stairs_false.Rate()}};
  out["ramps"] = {{"frames_within_3m", T.ramps_detect.total},
                  {"detection_rate", T.ramps_detect.Rate()},
                  {"slope_error_deg_mean", T.slope_err.Mean()},
                  {"slope_error_deg_p95", T.slope_err.Quantile(0.95)},
                  {"frames_without_ramp", T.ramps_false.total},
                  {"false_ramp_rate", T.ramps_false.Rate()}};
  out["levelling"] = {{"frames", T.level_err.v.size()},
                      {"error_deg_median", T.level_err.Quantile(0.5)},
                      {"error_deg_p95", T.level_err.Quantile(0.95)},
                      {"error_deg_max", T.level_err.Quantile(1.0)}};
  out["obstacles"] = {{"cases_within_3m", T.obstacles_recall.total},
                      {"recall", T.obstacles_recall.Rate()},
                      {"precision", T.obstacles_precision.Rate()},
                      {"position_error_m_mean", T.obstacle_pos_err.Mean()},
                      {"bumps_reported_as_bumps", T.bumps_as_bumps.Rate()},
                      {"bump_reports_within_3m", T.bumps_precision.total},
                      {"bump_precision", T.bumps_precision.Rate()},
                      {"bumps_not_obstacles", T.cable_not_obstacle.Rate()},
                      {"bump_cases", T.bumps_as_bumps.total}};
  {
    // The drivability grid: per class precision and recall over cells with truth.
    static const char* kNames[5] = {"unknown", "floor", "ramp", "bump", "obstacle"};
    json gj = json::object();
    long cells = 0, unknown = 0;
    for (int t = 1; t < 5; ++t) {
      for (int p = 0; p < 5; ++p) cells += T.grid[t][p];
      unknown += T.grid[t][0];
    }
    for (int c = 1; c < 5; ++c) {
      long truth = 0, pred = 0;
      for (int p = 0; p < 5; ++p) truth += T.grid[c][p];
      for (int t = 1; t < 5; ++t) pred += T.grid[t][c];
      gj[kNames[c]] = {{"truth_cells", truth},
                       {"predicted_cells", pred},
                       {"precision", pred > 0 ? json(double(T.grid[c][c]) / pred) : json(nullptr)},
                       {"recall", truth > 0 ? json(double(T.grid[c][c]) / truth) : json(nullptr)}};
    }
    gj["cells_with_truth"] = cells;
    gj["unknown_share"] = cells > 0 ? json(double(unknown) / cells) : json(nullptr);
    json conf = json::object();
    for (int t = 1; t < 5; ++t)
      for (int p = 0; p < 5; ++p) conf[kNames[t]][kNames[p]] = T.grid[t][p];
    gj["confusion"] = conf;
    gj["confusion_layout"] =
        "confusion[truth class][predicted class] = cells; truth is the worst class of a cell's "
        "pixels (walls, doors, stairs and floor 8 cm or more below the camera's are "
        "obstacles)";
    out["drivability_grid"] = gj;
  }
  out["rough_ground"] = {{"cells_true_within_3_5m", T.rough_recall.total},
                         {"cells_called_rough", T.rough_precision.total},
                         {"precision", T.rough_precision.Rate()},
                         {"recall", T.rough_recall.Rate()}};
  out["dropoffs"] = {{"cases_within_3m", T.dropoffs_detect.total},
                     {"detection_rate", T.dropoffs_detect.Rate()},
                     {"distance_error_m_mean", T.dropoff_dist_err.Mean()},
                     {"frames_without_dropoff", T.dropoffs_false.total},
                     {"false_dropoff_rate", T.dropoffs_false.Rate()}};
  if (color_floor) {  // whole-image floor figures need the colour floor's pass
    Totals::FloorBin all;
    for (int b = 0; b < 3; ++b) {
      all.truth += T.by_dist[b].truth;
      all.range_pred += T.by_dist[b].range_pred;
      all.range_tp += T.by_dist[b].range_tp;
      all.color_pred += T.by_dist[b].color_pred;
      all.color_tp += T.by_dist[b].color_tp;
    }
    auto ratio = [](long a, long b) { return b ? static_cast<double>(a) / b : std::nan(""); };
    auto bin_json = [&](const Totals::FloorBin& B) {
      return json{{"truth_px", B.truth},
                  {"range_precision", ratio(B.range_tp, B.range_pred)},
                  {"range_recall", ratio(B.range_tp, B.truth)},
                  {"color_precision", ratio(B.color_tp, B.color_pred)},
                  {"color_recall", ratio(B.color_tp, B.truth)}};
    };
    json cf = bin_json(all);
    cf["0_3m"] = bin_json(T.by_dist[0]);
    cf["3_8m"] = bin_json(T.by_dist[1]);
    cf["beyond_8m"] = bin_json(T.by_dist[2]);
    cf["beyond_4m"] = bin_json(T.by_dist[3]);
    cf["share_from_range"] = ratio(all.color_tp - T.color_only_tp, all.color_tp);
    cf["share_from_color"] = ratio(T.color_only_tp, all.color_tp);
    cf["methods"] = T.color_methods;
    out["floor_whole_image"] = cf;
  }
  json times;
  for (const auto& [kname, s] : T.stage_ms)
    times[kname] = {{"median_ms", s.Quantile(0.5)}, {"p95_ms", s.Quantile(0.95)}};
  out["stage_times"] = times;
  return out;
}

namespace {

Stats Stage(const Totals& T, const std::string& name) {
  const auto it = T.stage_ms.find(name);
  return it == T.stage_ms.end() ? Stats{} : it->second;
}

}  // namespace

void PrintMetrics(const json& out, const Totals& T, double within_m, const std::string& method,
                  std::ostream& o) {
  o << std::fixed << std::setprecision(3);
  const double fp = out["floor"]["precision"].get<double>();
  const double fr = out["floor"]["recall"].get<double>();
  o << "frames " << T.frames << " (method " << method << ", within " << within_m << " m)\n"
    << "floor      precision " << fp << "  recall " << fr << "  IoU "
    << out["floor"]["iou"].get<double>() << "\n";
  // A category with no truth in view says so instead of printing nan.
  const char* none = " none in view (no truth to score)\n";
  o << "stairs    ";
  if (T.stairs_detect.total == 0) {
    o << none;
  } else {
    o << " detected " << T.stairs_detect.Rate() << " of " << T.stairs_detect.total
      << " frames, count exact " << T.stairs_count_visible.Rate() << " (called whole in "
      << T.stairs_whole.total << " frames"
      << (T.stairs_whole.total ? ", the true total in " + std::to_string(T.stairs_whole.Rate())
                               : std::string())
      << "), direction " << T.stairs_direction.Rate() << ", riser err " << T.riser_err.Mean()
      << " m (p95 " << T.riser_err.Quantile(0.95) << "), tread err " << T.tread_err.Mean()
      << " m, distance err " << T.stair_dist_err.Mean() << " m\n";
  }
  if (T.stairs_false.total > 0) {
    o << "           false stairs in " << T.stairs_false.Rate() << " of " << T.stairs_false.total
      << " frames with none within 4 m\n";
  }
  o << "ramps     ";
  if (T.ramps_detect.total == 0) {
    o << none;
  } else {
    o << " detected " << T.ramps_detect.Rate() << " of " << T.ramps_detect.total << ", slope err "
      << T.slope_err.Mean() << " deg (p95 " << T.slope_err.Quantile(0.95) << ")\n";
  }
  if (T.ramps_false.total > 0) {
    o << "           false ramp in " << T.ramps_false.Rate() << " of " << T.ramps_false.total
      << " frames with none within 4 m\n";
  }
  if (!T.level_err.v.empty()) {
    o << "levelling  up off the truth by " << T.level_err.Quantile(0.5) << " deg (median), "
      << T.level_err.Quantile(0.95) << " (p95), " << T.level_err.Quantile(1.0) << " (max) over "
      << T.level_err.v.size() << " frames\n";
  }
  o << "obstacles ";
  if (T.obstacles_recall.total == 0) {
    o << " none in view; " << T.obstacles_precision.total
      << " obstacle reports within 3 m, none of them true\n";
  } else {
    o << " recall " << T.obstacles_recall.Rate() << " of " << T.obstacles_recall.total
      << ", precision " << T.obstacles_precision.Rate() << ", position err "
      << T.obstacle_pos_err.Mean() << " m\n";
  }
  o << "bumps     ";
  if (T.bumps_as_bumps.total == 0) {
    o << " none in view; " << T.bumps_precision.total << " bump reports, none of them true\n";
  } else {
    o << " as bumps " << T.bumps_as_bumps.Rate() << ", not obstacles "
      << T.cable_not_obstacle.Rate() << " of " << T.bumps_as_bumps.total << ", precision "
      << T.bumps_precision.Rate() << " of " << T.bumps_precision.total << " reports\n";
  }
  {
    const json& gj = out["drivability_grid"];
    o << "grid      ";
    for (const char* c : {"floor", "ramp", "bump", "obstacle"}) {
      const json& x = gj[c];
      o << c << " P ";
      if (x["precision"].is_null())
        o << "-";
      else
        o << x["precision"].get<double>();
      o << " R ";
      if (x["recall"].is_null())
        o << "-";
      else
        o << x["recall"].get<double>();
      o << (std::string(c) == "obstacle" ? "" : ", ");
    }
    o << "; unknown " << (gj["unknown_share"].is_null() ? 0.0 : gj["unknown_share"].get<double>())
      << " of " << gj["cells_with_truth"].get<long>() << " cells\n";
  }
  o << "rough     ";
  if (T.rough_recall.total == 0) {
    o << " none in view; " << T.rough_precision.total << " map cells called rough\n";
  } else {
    o << " recall " << T.rough_recall.Rate() << " of " << T.rough_recall.total
      << " cells, precision " << T.rough_precision.Rate() << " of " << T.rough_precision.total
      << "\n";
  }
  o << "drop-offs ";
  if (T.dropoffs_detect.total == 0) {
    o << none;
  } else {
    o << " detected " << T.dropoffs_detect.Rate() << " of " << T.dropoffs_detect.total;
    if (!T.dropoff_dist_err.v.empty()) o << ", distance err " << T.dropoff_dist_err.Mean() << " m";
    o << "\n";
  }
  if (T.dropoffs_false.total > 0) {
    o << "           false drop-off in " << T.dropoffs_false.Rate() << " of "
      << T.dropoffs_false.total << " frames with none within 4 m\n";
  }
  o << "time       range stack median " << Stage(T, "total").Quantile(0.5) << " ms, p95 "
    << Stage(T, "total").Quantile(0.95) << " ms (thread CPU time";
  if (T.stage_ms.count("color_floor"))
    o << "; colour floor apart: median " << Stage(T, "color_floor").Quantile(0.5) << " ms";
  o << ")\n";
  if (out.contains("floor_whole_image")) {
    const json& cf = out["floor_whole_image"];
    auto pr = [&](const json& b, const char* what) {
      o << b[std::string(what) + "_precision"].get<double>() << " / "
        << b[std::string(what) + "_recall"].get<double>();
    };
    o << "floor, whole image (precision / recall): range ";
    pr(cf, "range");
    o << ", range + colour ";
    pr(cf, "color");
    o << "\n";
    for (const char* bin : {"0_3m", "3_8m", "beyond_8m", "beyond_4m"}) {
      o << "  " << bin << ": range ";
      pr(cf[bin], "range");
      o << ", range + colour ";
      pr(cf[bin], "color");
      o << " (" << cf[bin]["truth_px"].get<long>() << " floor px)\n";
    }
    o << "  found floor from range " << cf["share_from_range"].get<double>() << ", from colour "
      << cf["share_from_color"].get<double>() << "; methods";
    for (auto it = cf["methods"].begin(); it != cf["methods"].end(); ++it)
      o << " " << it.key() << " " << it.value().get<int>();
    o << "; colour median " << Stage(T, "color_floor").Quantile(0.5) << " ms\n";
  }
  o << "IoU       ";
  const json& iou = out["iou"];
  for (auto it = iou.begin(); it != iou.end(); ++it)
    o << " " << it.key() << " " << it.value().get<double>();
  o << "\n";
}

std::vector<Pose> ReadGroundTruth(const std::string& path) {
  sensors::RequireRegularFile(path);
  std::vector<Pose> out;
  std::ifstream in(path);
  if (!in) throw std::runtime_error(sensors::Printable(path) + ": cannot open");
  std::string line;
  int n = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(sensors::Printable(path) + ":" + std::to_string(n) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string ts;
    double v[7];
    if (!(ss >> ts >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5] >> v[6])) {
      fail("expected: timestamp tx ty tz qx qy qz qw");
    }
    for (double x : v) {
      if (!std::isfinite(x)) fail("numbers must be finite");
    }
    const double qn = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
    if (!(qn > 0.5 && qn < 1.5))
      fail("the quaternion is not a rotation (norm " + std::to_string(qn) + ")");
    const auto dot = ts.find('.');
    const std::string whole = ts.substr(0, dot);
    std::string frac = dot == std::string::npos ? "" : ts.substr(dot + 1);
    long long sec = 0;
    const auto [end, ec] = std::from_chars(whole.data(), whole.data() + whole.size(), sec);
    if (ec != std::errc() || end != whole.data() + whole.size() || whole.empty() ||
        std::abs(sec) > 9'000'000'000LL || frac.size() > 9 ||
        !std::all_of(frac.begin(), frac.end(), ::isdigit)) {
      fail("bad time stamp '" + sensors::Printable(ts) + "'");
    }
    frac.resize(9, '0');
    Pose p;
    p.t = sec * 1000000000LL + std::stoll(frac);
    if (!out.empty() && p.t <= out.back().t) fail("time stamp not after the previous line's");
    p.X_WC = Eigen::Isometry3d::Identity();
    p.X_WC.linear() = Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized().toRotationMatrix();
    p.X_WC.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    out.push_back(p);
  }
  return out;
}

const Pose* PoseAt(const std::vector<Pose>& gt, int64_t t_ns) {
  auto it = std::lower_bound(gt.begin(), gt.end(), t_ns,
                             [](const Pose& p, int64_t t) { return p.t < t; });
  const Pose* best = nullptr;
  for (auto c : {it, it == gt.begin() ? gt.end() : std::prev(it)}) {
    if (c == gt.end()) continue;
    if (std::llabs(c->t - t_ns) <= 1'000'000 &&
        (!best || std::llabs(c->t - t_ns) < std::llabs(best->t - t_ns)))
      best = &*c;
  }
  return best;
}

double ScenarioCameraHeight(const std::string& scenario_yaml) {
  YAML::Node root;
  try {
    sensors::RequireRegularFile(scenario_yaml, 1 << 20);
    root = YAML::LoadFile(scenario_yaml);
  } catch (const std::exception&) {
    return 1.3;
  }
  const YAML::Node w = root.IsMap() ? root["walker"] : YAML::Node();
  const bool chair =
      w.IsMap() && w["type"] && w["type"].IsScalar() && w["type"].Scalar() == "wheelchair";
  if (w.IsMap() && w["camera_height"]) {
    try {
      const double h = w["camera_height"].as<double>();
      if (std::isfinite(h) && h > 0.1 && h < 5) return h;
    } catch (const YAML::Exception&) {
    }
  }
  return chair ? 1.0 : 1.3;
}

}  // namespace wayfind::apps::eval
