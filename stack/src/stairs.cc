// Stage: stairs. The height histogram of level surfaces in a lane ahead (the guide paper's),
// walked up and down from the floor in riser-sized steps; each level checked against a level
// plane or a strong peak, stairs going up against a riser facing the camera (one step up
// counts when the next level is out of view), and past the last level, the risers of steps
// whose treads are out of sight. Then the stair's extent, riser, tread,
// distance (going down with the floor out of view: within the view's nearest floor) and
// bearing, the class of its planes and of its pixels by height. The count ends at a landing
// (the levels past it are the next flight's, still stair pixels). Levels going down that a
// ramp spans, with no tread between them, are that ramp's heights (going up too, when the
// floor is assumed). Under an assumed floor, levels going up (or down past hidden ones) are
// measured by their spacing, and on a flight just seen going up that spacing stands for the
// riser not in view.
#include <algorithm>
#include <array>
#include <cmath>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {

constexpr double kBin = 0.01;
constexpr int kHalf = 330;  // the histogram spans +-3.3 m around the floor: 16 risers of 20 cm
// When the floor is assumed (out of view, as one stands right before or on stairs going
// up), the first levels may be hidden below the image too: the walk may then begin up to
// kMaxHidden + 1 risers up.
constexpr int kMaxHidden = 3;
// A level this deep (along the way) is a landing or the floor at another level, not a tread.
constexpr double kLandingM = 0.6;
// ... and this much deeper than the stair's treads measured the same way.
constexpr double kLandingMargin = 0.3;

// A level's depth is measured in bins this long along the way.
constexpr double kLevelBinM = 0.05;
// A common tread, for hidden levels where none was measured.
constexpr double kCommonTreadM = 0.29;

// What the stages of the stair search hand each other.
struct StairSearch {
  std::vector<double> hist;        // counts per height bin above the floor
  std::vector<double> peaks;       // heights of the smoothed histogram's peaks
  std::vector<double> weak_peaks;  // ... below a 500th of its points: far treads of a flight
  double total = 0;                // points in the histogram
  std::vector<double> lv;          // the levels walked, heights above the floor
  bool up = true;
  int skipped = 0;               // hidden first levels
  std::vector<int> level_plane;  // per level, the largest level plane at it (-1 none)
  size_t supported = 0;          // levels that count, from the first
  bool one_step = false;         // one level up, the next out of view (OneStepAtViewsEnd)
  struct LevelStats {
    double xmin = 1e9, xmax = -1e9, ysum = 0, hsum = 0;
    int n = 0;
    std::array<uint16_t, 160> xbins{};  // points per kLevelBinM along the way, from 0
  };
  std::vector<LevelStats> ls;  // per supported level, from the lane's points at its height
};

// The histogram is of heights of level surfaces: not of vertical planes (walls, risers, the
// pieces at a wall's foot, object faces), whose points pile up at every height, nor of the
// ceiling. Unfitted pixels count (far treads are too thin to fit as planes).
bool OnLevelSurface(const FrameState& s, size_t i) {
  const int reg = s.seg.pixel_region[i];
  return reg < 0 || (std::abs(s.report.planes[reg].normal_G.z()) > s.sin_vertical &&
                     s.report.planes[reg].cls != Label::kCeiling);
}

bool InLane(const StairParams& p, double range_m, const Eigen::Vector3f& q) {
  return std::isfinite(q.z()) && q.x() >= 0.3 && q.x() <= range_m && std::abs(q.y()) <= p.lane_m;
}

void Histogram(const StairParams& p, double range_m, const FrameState& s, StairSearch& st) {
  st.hist.assign(2 * kHalf + 1, 0.0);
  for (size_t i = 0; i < s.pts_G.size(); ++i) {
    const Eigen::Vector3f& q = s.pts_G[i];
    if (!InLane(p, range_m, q) || !OnLevelSurface(s, i)) continue;
    const int b = static_cast<int>(std::lround((q.z() - s.floor_z) / kBin)) + kHalf;
    if (b >= 0 && b < static_cast<int>(st.hist.size())) st.hist[b] += 1;
  }
  // Gaussian smoothing (sigma 1.5 bins), then peaks.
  const int nb = static_cast<int>(st.hist.size());
  std::vector<double> sm(st.hist.size(), 0.0);
  for (int i = 0; i < nb; ++i) {
    double acc = 0, w = 0;
    for (int k = -4; k <= 4; ++k) {
      const int j = i + k;
      if (j < 0 || j >= nb) continue;
      const double g = std::exp(-0.5 * k * k / 2.25);
      acc += g * st.hist[j];
      w += g;
    }
    sm[i] = acc / w;
  }
  st.total = 0;
  for (double h : st.hist) st.total += h;
  st.peaks.clear();
  st.weak_peaks.clear();
  for (int i = 1; i + 1 < nb; ++i) {
    if (sm[i] < sm[i - 1] || sm[i] <= sm[i + 1] || sm[i] <= 8.0) continue;
    (sm[i] > 0.002 * st.total ? st.peaks : st.weak_peaks).push_back((i - kHalf) * kBin);
  }
}

// The mean height step between the first n levels (n >= 2).
double MeanSpacing(const std::vector<double>& levels, size_t n) {
  return std::abs(levels[n - 1] - levels[0]) / static_cast<double>(n - 1);
}

// Walks the levels from the floor in riser-sized steps, up (sign +1) or down (-1);
// `skipped` counts the hidden first levels.
std::vector<double> Chain(const StairParams& p, bool floor_assumed,
                          const std::vector<double>& strong, const std::vector<double>& weak,
                          int sign, int& skipped) {
  std::vector<double> levels;
  double last = 0;
  skipped = 0;
  for (int guard = 0; guard < 30; ++guard) {
    double best = 0;
    bool found = false;
    // Going down past the second level, the flight's spacing is known: weak peaks (far
    // treads) may go on with it. (Going up, far treads turn edge-on: RisersAbove counts them.)
    const bool with_weak = sign < 0 && levels.size() >= 2;
    for (const std::vector<double>* peaks : {&strong, &weak}) {
      if (peaks == &weak && !with_weak) continue;
      for (double pk : *peaks) {
        const double dz = sign * (pk - last);
        // Hidden first levels: the fewest risers of a valid height that make up dz.
        const int hidden = static_cast<int>(std::ceil(dz / p.riser_max_m - 1e-9)) - 1;
        const bool gap = levels.empty() && floor_assumed && hidden >= 1 && hidden <= kMaxHidden &&
                         dz / (hidden + 1) >= p.riser_min_m;
        if ((dz >= p.riser_min_m && dz <= p.riser_max_m) || gap) {
          // An assumed floor's height is off by the tilt's error times the distance (a few
          // cm at a metre): the first level up is then no measure of the riser. (Going down,
          // a first level a little below an assumed floor is most often the floor itself,
          // unless levels are hidden above it: it is then no measure of the riser either.)
          if (!levels.empty() &&
              (levels.size() >= 2 || !floor_assumed || (sign < 0 && skipped == 0))) {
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
    }
    if (!found) break;
    // Nor is any riser measured when a level lies between the first and the second: the
    // first is then no step of this flight.
    if (levels.size() == 1 && floor_assumed && sign > 0 &&
        std::any_of(strong.begin(), strong.end(),
                    [&](double pk) { return pk > last + 0.02 && pk < best - 0.02; }))
      break;
    if (levels.empty() && sign * best > p.riser_max_m)
      skipped = static_cast<int>(std::ceil(sign * best / p.riser_max_m - 1e-9)) - 1;
    levels.push_back(best);
    last = best;
  }
  // Under an assumed floor, the levels hidden below the view (up, or down past levels
  // hidden) are counted in the flight's own risers (the levels' spacing), not in the first
  // level's height from that floor. A level a riser nearer the floor than the first one,
  // short of a riser itself, is the floor, seen off the height assumed: nothing is hidden.
  if (floor_assumed && (sign > 0 || skipped > 0) && levels.size() >= 2) {
    const double spacing = MeanSpacing(levels, levels.size());
    // (The first level lies within kMaxHidden + 1 of the highest risers: of the flight's
    // own, as many as that height holds.)
    const int most = static_cast<int>((kMaxHidden + 1) * p.riser_max_m / p.riser_min_m);
    skipped =
        std::clamp(static_cast<int>(std::lround(std::abs(levels.front()) / spacing)) - 1, 0, most);
    for (double pk : strong) {
      if (std::abs(levels.front() - sign * spacing - pk) < 0.04) skipped = 0;
    }
  }
  return levels;
}

// One level up whose next level is not in view yet: the first step of a flight (or a kerb)
// seen at the far end of a steep view. It counts when a level plane at a riser's height, as
// wide as a flight, has a riser below its near edge (points from near the floor to near the
// level within 10 cm: no ramp is that steep) and runs to the end of what the lane shows (a
// box's top ends with the floor seen behind it).
bool OneStepAtViewsEnd(const StairParams& p, double range_m, const FrameState& s,
                       const StairSearch& st) {
  constexpr double kMinWidth = 0.7;  // the narrowest flight is 0.8 m wide
  if (st.level_plane[0] < 0 || st.skipped) return false;
  const Plane& pl = s.report.planes[st.level_plane[0]];
  if (pl.max_G.y() - pl.min_G.y() < kMinWidth) return false;
  const double lv = st.lv[0];
  double lx0 = 1e9, lx1 = -1e9, far = -1e9;
  for (size_t i = 0; i < s.pts_G.size(); ++i) {
    const Eigen::Vector3f& q = s.pts_G[i];
    if (!InLane(p, range_m, q)) continue;
    far = std::max<double>(far, q.x());
    if (s.seg.pixel_region[i] == st.level_plane[0]) {
      lx0 = std::min<double>(lx0, q.x());
      lx1 = std::max<double>(lx1, q.x());
    }
  }
  if (lx1 < lx0 || far > lx1 + 0.15) return false;
  double rlo = 1e9, rhi = -1e9, ry0 = 1e9, ry1 = -1e9;
  for (size_t i = 0; i < s.pts_G.size(); ++i) {
    const Eigen::Vector3f& q = s.pts_G[i];
    if (!InLane(p, range_m, q) || std::abs(q.x() - lx0) > 0.1) continue;
    const double h = q.z() - s.floor_z;
    if (h < 0.02 || h > lv - 0.02) continue;
    rlo = std::min(rlo, h);
    rhi = std::max(rhi, h);
    ry0 = std::min<double>(ry0, q.y());
    ry1 = std::max<double>(ry1, q.y());
  }
  return rlo < 0.4 * lv && rhi > 0.6 * lv && ry1 - ry0 >= 0.5 * kMinWidth;
}

// Which of the walked levels count: each must be a level plane in the lane or a strong peak
// (far treads are too thin in the image to fit as planes, but their points still pile up at
// one height); stairs going up always show a riser facing the camera; or one step up
// at the view's end (OneStepAtViewsEnd).
void Support(const StairParams& p, double range_m, const FrameState& s, double recent_riser_m,
             StairSearch& st) {
  const SceneReport& r = s.report;
  st.level_plane.assign(st.lv.size(), -1);
  for (size_t k = 0; k < st.lv.size(); ++k) {
    for (size_t i = 0; i < r.planes.size(); ++i) {
      const Plane& pl = r.planes[i];
      if (std::abs(pl.normal_G.z()) < s.cos_level || pl.cls == Label::kCeiling) continue;
      if (std::abs(pl.height_m - st.lv[k]) > 0.03) continue;
      if (st.level_plane[k] < 0 || pl.pixels > r.planes[st.level_plane[k]].pixels)
        st.level_plane[k] = static_cast<int>(i);
    }
  }
  auto peak_mass = [&](double h) {
    const int b = static_cast<int>(std::lround(h / kBin)) + kHalf;
    double acc = 0;
    for (int k = -2; k <= 2; ++k) {
      if (b + k >= 0 && b + k < static_cast<int>(st.hist.size())) acc += st.hist[b + k];
    }
    return acc;
  };
  // A level counts with a plane at it or a peak of a hundredth of the lane's points; past
  // the second, a peak of a quarter of the level before it does (each tread farther down a
  // flight shows fewer points, however many the near floor has).
  st.supported = 0;
  double prev_mass = 0;
  while (st.supported < st.lv.size()) {
    const double mass = peak_mass(st.lv[st.supported]);
    if (st.level_plane[st.supported] < 0 && mass < std::max(60.0, 0.01 * st.total) &&
        !(st.supported >= 2 && mass >= std::max(40.0, 0.25 * prev_mass)))
      break;
    prev_mass = mass;
    ++st.supported;
  }
  if (st.supported == 1 && st.up && OneStepAtViewsEnd(p, range_m, s, st)) {
    st.one_step = true;
    return;
  }
  if (st.supported >= 2 && st.up) {
    bool riser = false;
    for (const auto& pl : r.planes) {
      if (std::abs(pl.normal_G.z()) > s.sin_vertical || pl.cls == Label::kUnknown) continue;
      const double zlo = pl.min_G.z() - s.floor_z, zhi = pl.max_G.z() - s.floor_z;
      riser = riser || (zlo > -0.05 && zhi < st.lv[st.supported - 1] + 0.05 &&
                        zhi - zlo < p.riser_max_m + 0.06 && zhi - zlo > 0.5 * p.riser_min_m);
    }
    // On a flight just seen going up, with the floor out of view, levels spaced by its riser
    // are more of it: the riser between them is too near or too small to fit.
    const double spacing = MeanSpacing(st.lv, st.supported);
    riser = riser ||
            (r.floor_assumed && recent_riser_m > 0 && std::abs(spacing - recent_riser_m) < 0.03);
    if (!riser) st.supported = 0;
  }
}

// The extent and mean height of each level from the lane's points; the riser by least
// squares through the floor; the classes of the step planes.
void MeasureLevels(const StairParams& p, double range_m, FrameState& s, StairSearch& st) {
  SceneReport& r = s.report;
  st.ls.assign(st.supported, {});
  for (size_t i = 0; i < s.pts_G.size(); ++i) {
    const Eigen::Vector3f& q = s.pts_G[i];
    if (!InLane(p, range_m, q) || !OnLevelSurface(s, i)) continue;
    const double h = q.z() - s.floor_z;
    for (size_t k = 0; k < st.supported; ++k) {
      if (std::abs(h - st.lv[k]) > 0.025) continue;
      StairSearch::LevelStats& L = st.ls[k];
      L.xmin = std::min<double>(L.xmin, q.x());
      L.xmax = std::max<double>(L.xmax, q.x());
      L.ysum += q.y();
      L.hsum += h;
      ++L.n;
      const int b = static_cast<int>(q.x() / kLevelBinM);
      if (b < static_cast<int>(L.xbins.size())) ++L.xbins[b];
    }
  }
  auto height = [&](size_t k) {
    return st.level_plane[k] >= 0 ? r.planes[st.level_plane[k]].height_m
                                  : st.ls[k].hsum / std::max(1, st.ls[k].n);
  };
  double num = 0, den = 0;
  for (size_t k = 0; k < st.supported; ++k) {
    const double idx = static_cast<double>(k + 1 + st.skipped);
    num += idx * std::abs(height(k));
    den += idx * idx;
  }
  r.stairs.riser_m = num / den;
  // Under an assumed floor the levels' heights are off by the tilt's error: their spacing is
  // the riser.
  if (r.floor_assumed && st.supported >= 2) {
    r.stairs.riser_m =
        std::abs(height(st.supported - 1) - height(0)) / static_cast<double>(st.supported - 1);
  }
  for (size_t k = 0; k < st.supported; ++k) {
    if (st.level_plane[k] >= 0) s.stair_class[st.level_plane[k]] = Label::kStairTread;
  }
  // Risers: vertical planes spanning about one riser within the stair's height range.
  const double top = st.lv[st.supported - 1];
  const double lo = std::min(0.0, top) - 0.05, hi = std::max(0.0, top) + 0.05;
  for (size_t i = 0; i < r.planes.size(); ++i) {
    const Plane& pl = r.planes[i];
    if (std::abs(pl.normal_G.z()) > s.sin_vertical || pl.cls == Label::kUnknown) continue;
    const double zlo = pl.min_G.z() - s.floor_z, zhi = pl.max_G.z() - s.floor_z;
    if (zlo >= lo && zhi <= hi && zhi - zlo < p.riser_max_m + 0.06)
      s.stair_class[i] = Label::kStairRiser;
  }
}

// Edges: up - where each level begins (its nearest x); down - where each ends (its farthest
// x), the first being where the floor ends. The distance to the first, the tread from their
// spacing, the bearing.
void MeasureEdges(double range_m, FrameState& s, const StairSearch& st) {
  StairReport& sr = s.report.stairs;
  std::vector<double> edges;
  double fmax = -1e9;
  if (st.up) {
    for (size_t k = 0; k < st.supported; ++k) edges.push_back(st.ls[k].xmin);
    sr.distance_m = edges.front();
  } else {
    // The floor's own points (of a plane classed floor): a person on the flight has points
    // at the floor's height too (their legs), farther than its edge.
    for (size_t i = 0; i < s.pts_G.size(); ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!std::isfinite(q.z()) || std::abs(q.y()) > 0.5 || q.x() > range_m) continue;
      const int reg = s.seg.pixel_region[i];
      if (reg < 0 || s.report.planes[reg].cls != Label::kFloor) continue;
      if (std::abs(q.z() - s.floor_z) < 0.025) fmax = std::max<double>(fmax, q.x());
    }
    edges.push_back(fmax);
    for (size_t k = 0; k + 1 < st.supported; ++k) edges.push_back(st.ls[k].xmax);
    sr.distance_m = fmax > 0 ? fmax : st.ls[0].xmin;
    if (fmax <= 0 && s.report.floor_assumed) {
      // The floor out of view (one stands at the edge): the edge lies nearer than the nearest
      // floor the view would show, and a tread nearer per hidden level than the first seen.
      // (0.25 m: the shallowest tread a code allows.)
      sr.distance_m -= st.skipped * 0.25;
      const sensors::Intrinsics& k = s.frame->intrinsics;
      const Eigen::Vector3d ray =
          s.report.R_GC * Eigen::Vector3d(0, (k.height - 1 - k.cy) / k.fy, 1);
      if (ray.z() < -1e-6) sr.distance_m = std::min(sr.distance_m, s.floor_z / ray.z() * ray.x());
      sr.distance_m = std::max(0.0, sr.distance_m);
    }
  }
  std::vector<double> diffs;
  for (size_t k = 1; k < edges.size(); ++k) {
    const double dd = edges[k] - edges[k - 1];
    if (dd > 0.2 && dd < 0.5) diffs.push_back(dd);
  }
  if (!diffs.empty()) {
    std::nth_element(diffs.begin(), diffs.begin() + diffs.size() / 2, diffs.end());
    sr.tread_m = diffs[diffs.size() / 2];
  }
  // Hidden first levels: their edges lie a tread each nearer than the first one seen. Going
  // down with the floor out of view, the first level's far edge (no nearer level hides it)
  // lies a tread past its own near edge and one per hidden level past the flight's.
  if (st.skipped && st.up)
    sr.distance_m =
        std::max(0.0, sr.distance_m - st.skipped * (sr.tread_m > 0 ? sr.tread_m : kCommonTreadM));
  if (!st.up && fmax <= 0 && s.report.floor_assumed && st.ls[0].n > 0) {
    const double tread = sr.tread_m > 0 ? sr.tread_m : kCommonTreadM;
    sr.distance_m = std::clamp(st.ls[0].xmax - (st.skipped + 1) * tread, 0.0, sr.distance_m);
  }
  sr.bearing_rad =
      std::atan2(st.ls[0].ysum / std::max(1, st.ls[0].n), std::max(0.1, sr.distance_m));
}

// Steps up past the last level walked whose treads are out of sight (at or above the eye,
// or too thin at a grazing angle): each shows as a riser facing the camera, a tread past
// the one before. A riser counts when most of the lane's points at its middle heights stand
// at one distance along the way (a vertical face) 0.1-0.55 m past the riser before (a tread,
// give or take a far edge's noise), across half a metre, and the face does not go on up (a
// wall behind a landing does). Side walls, ceilings and level planes take no part; far
// steps fitted as one sloped plane do (their points still stand on the risers).
int RisersAbove(const StairParams& p, double range_m, const FrameState& s, const StairSearch& st) {
  // (One step at the view's end: its height above a floor in view is the riser.)
  const bool one = st.one_step && !s.report.floor_assumed;
  if (!st.up || (st.supported < 2 && !one)) return 0;
  constexpr double kBinX = 0.02, kBinH = 0.01, kFace = 0.04, kMinPoints = 60;
  const SceneReport& r = s.report;
  const double riser = one ? st.lv[0] : MeanSpacing(st.lv, st.supported);
  double top = st.lv[st.supported - 1], x_prev = st.ls[st.supported - 1].xmin;
  auto usable = [&](size_t i) {
    const int reg = s.seg.pixel_region[i];
    if (reg < 0) return true;
    const Plane& pl = r.planes[reg];
    return pl.cls != Label::kCeiling && std::abs(pl.normal_G.y()) < 0.5 &&
           std::abs(pl.normal_G.z()) < s.cos_level;
  };
  int extra = 0;
  std::array<int, 32> bins;
  std::array<int, 64> foot;  // heights at a face, kBinH bins
  for (int guard = 0; guard < 16; ++guard) {
    const double lo = top + 0.2 * riser, hi = top + 0.8 * riser;
    const double x0 = x_prev + 0.1, x1 = std::min(range_m, x_prev + 0.55);
    if (x1 <= x0) break;
    const int nb = static_cast<int>((x1 - x0) / kBinX) + 1;
    bins.fill(0);
    int band = 0;
    for (size_t i = 0; i < s.pts_G.size(); ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!InLane(p, range_m, q)) continue;
      const double h = q.z() - s.floor_z;
      if (h < lo || h > hi || q.x() < x0 - kFace || q.x() > x1 + kFace || !usable(i)) continue;
      ++band;
      const int b = static_cast<int>((q.x() - x0) / kBinX);
      if (b >= 0 && b < nb) ++bins[b];
    }
    const int win = static_cast<int>(kFace / kBinX);
    int best = -1, best_n = 0;
    for (int b = 0; b < nb; ++b) {
      int n = 0;
      for (int k = -win; k <= win; ++k) {
        if (b + k >= 0 && b + k < nb) n += bins[b + k];
      }
      if (n > best_n) {
        best_n = n;
        best = b;
      }
    }
    if (best < 0 || best_n < kMinPoints || best_n < 0.6 * band) break;
    const double xf = x0 + (best + 0.5) * kBinX;
    // The face's foot (the 10th percentile of its heights from half a riser below `top`,
    // moving `top` by a quarter riser at most): `top` summed from an estimated riser drifts
    // a centimetre a step, and a few steps on both bands would lie on one face.
    foot.fill(0);
    const double f0 = top - 0.5 * riser;
    int face_n = 0;
    for (size_t i = 0; i < s.pts_G.size(); ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!InLane(p, range_m, q) || std::abs(q.x() - xf) > kFace || !usable(i)) continue;
      const int b = static_cast<int>((q.z() - s.floor_z - f0) / kBinH);
      if (b < 0 || b >= static_cast<int>(foot.size()) || b * kBinH > 1.5 * riser) continue;
      ++foot[b];
      ++face_n;
    }
    for (int b = 0, acc = 0; b < static_cast<int>(foot.size()) && face_n >= kMinPoints; ++b) {
      acc += foot[b];
      if (acc < 0.1 * face_n) continue;
      top = std::clamp(f0 + (b + 0.5) * kBinH, top - 0.25 * riser, top + 0.25 * riser);
      break;
    }
    double y0 = 1e9, y1 = -1e9;
    int above = 0;
    for (size_t i = 0; i < s.pts_G.size(); ++i) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!InLane(p, range_m, q) || std::abs(q.x() - xf) > kFace || !usable(i)) continue;
      const double h = q.z() - s.floor_z;
      if (h >= lo && h <= hi) {
        y0 = std::min<double>(y0, q.y());
        y1 = std::max<double>(y1, q.y());
      } else if (h >= top + 1.2 * riser && h <= top + 1.8 * riser) {
        ++above;
      }
    }
    if (y1 - y0 < 0.5 || above > 0.5 * best_n) break;
    ++extra;
    top += riser;
    x_prev = xf;
  }
  return extra;
}

// Pixels of the stair by height: at a level - tread; between levels - riser; a level much
// deeper than a tread is a landing, floor at another level.
void StairPixels(const StairParams& p, FrameState& s, const StairSearch& st) {
  const SceneReport& r = s.report;
  const double top = st.lv[st.supported - 1];
  const double lo = std::min(0.0, top) - 0.05, hi = std::max(0.0, top) + 0.05;
  const double xs0 = st.up ? st.ls[0].xmin - 0.05 : r.stairs.distance_m - 0.05;
  double xs1 = 0;
  for (const auto& L : st.ls) xs1 = std::max(xs1, L.xmax);
  const size_t N = s.pts_G.size();
  for (size_t i = 0; i < N; ++i) {
    const Eigen::Vector3f& q = s.pts_G[i];
    if (!std::isfinite(q.z()) || q.x() < xs0 || q.x() > xs1 + 0.05 || std::abs(q.y()) > p.lane_m)
      continue;
    const int reg = s.seg.pixel_region[i];
    if (reg >= 0) {
      const Label c =
          s.stair_class[reg] != Label::kUnknown ? s.stair_class[reg] : r.planes[reg].cls;
      if (c == Label::kWall || c == Label::kCeiling) continue;
    }
    const double h = q.z() - s.floor_z;
    if (st.up ? (h < 0.03 || h > lo + hi + 0.05) : (h > -0.03 || h < lo - 0.05)) continue;
    bool at_level = false;
    for (size_t k = 0; k < st.supported; ++k) at_level = at_level || std::abs(h - st.lv[k]) < 0.025;
    s.stair_pixel[i] = at_level ? static_cast<uint8_t>(Label::kStairTread)
                                : static_cast<uint8_t>(Label::kStairRiser);
  }
  for (size_t k = 0; k < st.supported; ++k) {
    if (st.ls[k].xmax - st.ls[k].xmin < kLandingM || (st.up && k + 1 < st.supported)) continue;
    for (size_t i = 0; i < N; ++i) {
      if (s.stair_pixel[i] != static_cast<uint8_t>(Label::kStairTread)) continue;
      if (std::abs(s.pts_G[i].z() - s.floor_z - st.lv[k]) < 0.025)
        s.stair_pixel[i] = static_cast<uint8_t>(Label::kFloor);
    }
  }
}

// The levels of the flight up to where it ends: the first level past a tread that is a
// landing (or the floor at the other level), deeper along the way than a landing's minimum
// and clearly deeper than the treads before it (an approach at an angle stretches every
// level alike); 0 when no level is (one step seen: what follows is out of view). Levels
// past a landing are the next flight's.
size_t FlightEnd(const StairSearch& st) {
  // A level's depth: its longest run of bins with points (2 or more; a bin short bridged),
  // not its extent: stray points at its height (a wall's foot beyond, a far outlier) would
  // make a tread a landing. (Chain walks at most 30 levels.)
  std::array<double, 32> depth{}, treads;
  const size_t n_lv = std::min(st.supported, depth.size());
  for (size_t k = 0; k < n_lv; ++k) {
    int best = 0, run = 0, gap = 0;
    for (uint16_t c : st.ls[k].xbins) {
      if (c >= 2) {
        run += 1 + gap;
        gap = 0;
      } else if (run > 0 && gap == 0) {
        gap = 1;
      } else {
        run = 0;
        gap = 0;
      }
      best = std::max(best, run);
    }
    depth[k] = best * kLevelBinM;
  }
  // The last level is compared with the median of the treads before it; a level between
  // flights, with its neighbours: a landing is deeper than the treads on both sides of it
  // (at an angle, the near treads are stretched and the far ones cut by the view's sides,
  // so a median of them is no measure of a near one).
  for (size_t k = 1; k < n_lv; ++k) {
    double ref = 0;
    if (k + 1 < n_lv) {
      ref = std::max(depth[k - 1], depth[k + 1]);
    } else {
      std::copy(depth.begin(), depth.begin() + k, treads.begin());
      std::nth_element(treads.begin(), treads.begin() + k / 2, treads.begin() + k);
      ref = treads[k / 2];
    }
    if (depth[k] >= kLandingM && depth[k] >= ref + kLandingMargin) return k + 1;
  }
  return 0;
}

// Levels going down with no tread between them, spanned by a plane classed ramp across the
// lane: a ramp's heights fall evenly and noise piles them into peaks a riser apart (most
// often on its crest, the floor behind out of view). No level plane but the ramp is at them.
// The same going up the ramp, with the floor underfoot out of view.
bool RampExplains(const StairParams& p, const FrameState& s, const StairSearch& st) {
  const SceneReport& r = s.report;
  // Going up, only under an assumed floor (the levels chained from any height).
  if ((st.up && !r.floor_assumed) || r.stairs.tread_m > 0) return false;
  for (const Plane& pl : r.planes) {
    if (pl.cls != Label::kRamp || pl.min_G.y() > p.lane_m || pl.max_G.y() < -p.lane_m) continue;
    const double zlo = pl.min_G.z() - s.floor_z, zhi = pl.max_G.z() - s.floor_z;
    bool explained = true;
    for (size_t k = 0; k < st.supported && explained; ++k) {
      // Within the ramp's heights; a level plane only at the last (the floor it runs down to).
      const int lp = st.level_plane[k];
      explained = st.lv[k] >= zlo - 0.05 && st.lv[k] <= zhi + 0.03 &&
                  (lp < 0 || r.planes[lp].cls == Label::kRamp || k + 1 == st.supported);
    }
    if (explained) return true;
  }
  return false;
}

}  // namespace

void DetectStairs(const StairParams& p, const CameraParams& cam, FrameState& s,
                  StackMemory& memory) {
  SceneReport& r = s.report;
  s.stair_pixel.assign(s.pts_G.size(), 0);
  s.stair_class.assign(r.planes.size(), Label::kUnknown);
  if (r.floor_found) {
    StairSearch st;
    Histogram(p, cam.range_m, s, st);
    int skipped_up = 0, skipped_down = 0;
    std::vector<double> up = Chain(p, r.floor_assumed, st.peaks, st.weak_peaks, +1, skipped_up);
    std::vector<double> down = Chain(p, r.floor_assumed, st.peaks, st.weak_peaks, -1, skipped_down);
    st.up = up.size() >= down.size();
    st.lv = st.up ? std::move(up) : std::move(down);
    st.skipped = st.up ? skipped_up : skipped_down;
    // Stairs going up seen within kRecentUpS, and their riser.
    constexpr double kRecentUpS = 2.0;
    const bool recent = memory.recent_up_riser_m > 0 &&
                        s.frame->stamp_ns - memory.recent_up_stamp_ns >= 0 &&
                        (s.frame->stamp_ns - memory.recent_up_stamp_ns) * 1e-9 < kRecentUpS;
    Support(p, cam.range_m, s, recent ? memory.recent_up_riser_m : 0.0, st);
    if (st.supported >= 2 || st.one_step) {
      r.stairs.found = true;
      r.stairs.up = st.up;
      r.stairs.steps = static_cast<int>(st.supported) + st.skipped;
      MeasureLevels(p, cam.range_m, s, st);
      const size_t flight = FlightEnd(st);
      r.stairs.complete = flight > 0;
      if (flight > 0) r.stairs.steps = static_cast<int>(flight) + st.skipped;
      MeasureEdges(cam.range_m, s, st);
      // (Sought only when no landing ended the flight: such a count is never whole.)
      if (!r.stairs.complete) r.stairs.steps += RisersAbove(p, cam.range_m, s, st);
      if (RampExplains(p, s, st)) {
        r.stairs = StairReport{};
        s.stair_class.assign(r.planes.size(), Label::kUnknown);
      } else {
        StairPixels(p, s, st);
      }
    }
  }
  if (r.stairs.found && r.stairs.up && r.stairs.riser_m > 0) {
    memory.recent_up_riser_m = r.stairs.riser_m;
    memory.recent_up_stamp_ns = s.frame->stamp_ns;
  }
}

}  // namespace wayfind::stack::internal
