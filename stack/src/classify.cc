// Stage: classification. Each region's statistics in G (extent, pixels, rms), whether it is
// a plane within the sensor's noise, the floor one stands on, and a first class per plane:
// floor, wall, ceiling, ramp, unknown (not planar) or other (stairs and levels decide later).
// A ramp must be long and wide, rise as it is tilted, leave no gap along its slope, and meet
// the floor at an edge, not cross its height midway. A wall is wide over its points above
// the floor, and stands taller than 1.5 m where its top is in view; a wall's end face, a
// corner piece, a noisy face's pieces and a wall across with a doorway are wall too.
#include <algorithm>
#include <cmath>
#include <limits>

#include "stages.h"

namespace wayfind::stack::internal {

namespace {

// Per plane: its statistics in G; per region: whether it reaches the image's top or side.
void PlaneStatistics(FrameState& s) {
  SceneReport& r = s.report;
  const size_t R = s.fits.size(), N = s.cloud.points_C.size();
  const int width = s.cloud.width;
  r.planes.resize(R);
  for (size_t i = 0; i < R; ++i) {
    Plane& pl = r.planes[i];
    pl.normal_G = r.R_GC * s.fits[i].normal;
    pl.d = s.fits[i].d;
    pl.centroid_G = r.R_GC * s.fits[i].mean;
    pl.rms_m = std::sqrt(s.fits[i].mse);
    pl.pixels = 0;
    pl.min_G = Eigen::Vector3d::Constant(1e9);
    pl.max_G = Eigen::Vector3d::Constant(-1e9);
  }
  s.at_edge.assign(R, 0);
  s.at_top.assign(R, 0);
  s.at_bottom.assign(R, 0);
  // For PlaneSpans, a vertical region's points (along its plane, z): for regions of up to
  // kSpanMaxPixels, the larger being walls by any measure.
  constexpr double kSpanMaxPixels = 4000;
  s.span_slot.assign(R, -1);
  s.plane_span.assign(R, -1.0);
  size_t slots = 0;
  for (size_t i = 0; i < R; ++i) {
    const Eigen::Vector3d& n = r.planes[i].normal_G;
    if (std::abs(n.z()) > s.sin_vertical || s.seg.regions[i].n > kSpanMaxPixels ||
        n.head<2>().norm() < 1e-9)
      continue;
    s.span_slot[i] = static_cast<int>(slots++);
  }
  if (s.span_values.size() < slots) s.span_values.resize(slots);
  for (size_t k = 0; k < slots; ++k) s.span_values[k].clear();
  // The image's sides are its outermost columns with depth in a twentieth of the rows or
  // more: a sensor leaves a band at its border without depth (a Kinect v1 eight columns on
  // its right).
  const size_t rows = N / std::max(1, width);
  std::vector<int>& valid = s.column_valid;
  valid.assign(static_cast<size_t>(width), 0);
  for (size_t v = 0, i = 0; v < rows; ++v) {
    for (size_t u = 0; u < static_cast<size_t>(width); ++u, ++i)
      valid[u] += s.pts_G[i].z() == s.pts_G[i].z();  // not NaN
  }
  size_t u_lo = 0, u_hi = static_cast<size_t>(width) - 1;
  while (u_lo < u_hi && valid[u_lo] * 20 < static_cast<int>(rows)) ++u_lo;
  while (u_hi > u_lo && valid[u_hi] * 20 < static_cast<int>(rows)) --u_hi;
  s.col_lo = static_cast<int>(u_lo);
  s.col_hi = static_cast<int>(u_hi);
  for (size_t i = 0; i < N; ++i) {
    const int reg = s.seg.pixel_region[i];
    if (reg < 0) continue;
    Plane& pl = r.planes[reg];
    const Eigen::Vector3d q = s.pts_G[i].cast<double>();
    pl.min_G = pl.min_G.cwiseMin(q);
    pl.max_G = pl.max_G.cwiseMax(q);
    ++pl.pixels;
    const size_t u = i % width;
    const bool top = i < 3 * static_cast<size_t>(width);
    if (top) s.at_top[reg] = 1;
    if (top || u < u_lo + 3 || u + 3 > u_hi) s.at_edge[reg] = 1;
    if (i + 3 * static_cast<size_t>(width) >= N) s.at_bottom[reg] = 1;
    if (s.span_slot[reg] >= 0) {
      const Eigen::Vector3d& n = pl.normal_G;
      s.span_values[static_cast<size_t>(s.span_slot[reg])].emplace_back(
          static_cast<float>(-n.y() * q.x() + n.x() * q.y()), static_cast<float>(q.z()));
    }
  }
}

// The widths of PlaneStatistics' vertical regions along their planes, from their points 10 cm
// or more above the floor: the floor's pixels along an object's shadow lie on a line, which
// any vertical plane through it fits (a box's side fit with them is as wide as a wall).
void PlaneSpans(FrameState& s) {
  const SceneReport& r = s.report;
  const float above = std::isfinite(s.floor_z) ? static_cast<float>(s.floor_z + 0.1)
                                               : -std::numeric_limits<float>::infinity();
  for (size_t i = 0; i < r.planes.size(); ++i) {
    if (s.span_slot[i] < 0) continue;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (const auto& [a, z] : s.span_values[static_cast<size_t>(s.span_slot[i])]) {
      if (z <= above) continue;
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    if (hi > lo) s.plane_span[i] = (hi - lo) / r.planes[i].normal_G.head<2>().norm();
  }
}

// With an expected camera height (a worn or mounted camera), only a plane near it is the
// floor the user stands on; when none is in view (the floor right ahead is below the image
// as one nears a stair) the floor is taken at the expected height, so that levels keep
// their meaning. Without one, the largest plane below the camera is the floor.
void FindFloor(const CameraParams& cam, FrameState& s) {
  SceneReport& r = s.report;
  int floor = -1;
  for (size_t i = 0; i < r.planes.size(); ++i) {
    const Plane& pl = r.planes[i];
    if (!s.planar[i] || std::abs(pl.normal_G.z()) < s.cos_level || pl.centroid_G.z() > -0.3 ||
        pl.pixels < 50)
      continue;
    if (cam.height_m > 0 && std::abs(-pl.centroid_G.z() - cam.height_m) > 0.1) continue;
    if (floor < 0 || pl.pixels > r.planes[floor].pixels) floor = static_cast<int>(i);
  }
  s.floor_z = std::numeric_limits<double>::quiet_NaN();
  s.floor_plane = floor;
  if (floor >= 0) {
    s.floor_z = r.planes[floor].centroid_G.z();
    r.floor_found = true;
    r.camera_height_m = -s.floor_z;
  } else if (cam.height_m > 0 && r.tilt_from_imu) {
    s.floor_z = -cam.height_m;
    r.floor_found = true;
    r.floor_assumed = true;
    r.camera_height_m = cam.height_m;
  }
}

Label ClassOf(const ClassifyParams& p, const FrameState& s, size_t i) {
  const SceneReport& r = s.report;
  const Plane& pl = r.planes[i];
  const double tilt_deg = std::acos(std::min(1.0, std::abs(pl.normal_G.z()))) * 180 / M_PI;
  const Eigen::Vector2d ext_xy = (pl.max_G - pl.min_G).head<2>();
  if (!s.planar[i]) return Label::kUnknown;
  if (std::abs(pl.normal_G.z()) >= s.cos_level) {
    if (r.floor_found && std::abs(pl.height_m) < kFloorLevelTol) return Label::kFloor;
    if (pl.centroid_G.z() > 0.3) return Label::kCeiling;
    return Label::kOther;  // stair treads and other levels are decided later
  }
  if (std::abs(pl.normal_G.z()) <= s.sin_vertical) {
    // Walls are wide; a narrow vertical patch (a person, a post, a box face) is an object,
    // unless it runs along the way, rising from the floor out of the view's top or side: the
    // part of a side wall in sight.
    const double span = s.plane_span[i] >= 0 ? s.plane_span[i] : ext_xy.norm();
    // (Rising from the floor, or from below the view's bottom where the floor is out of view.)
    const bool from_floor = pl.min_G.z() - s.floor_z < 0.3 || s.at_bottom[i];
    const bool side_wall =
        s.at_edge[i] && r.floor_found && from_floor && RunsAlongTheWay(pl.normal_G);
    return span >= p.min_wall_span_m || side_wall ? Label::kWall : Label::kOther;  // risers later
  }
  // A ramp is a surface one can use: wide enough across and long enough along; tilted strips
  // where the floor meets a wall or an object are not.
  const double min_along = CutAlongItsSlope(s, i) ? p.ramp_min_along_cut_m : p.ramp_min_along_m;
  if (tilt_deg >= p.ramp_min_deg && tilt_deg <= p.ramp_max_deg && r.floor_found &&
      pl.min_G.z() - s.floor_z < 0.3 && pl.max_G.z() - s.floor_z > -0.3 &&
      std::max(ext_xy.x(), ext_xy.y()) > p.ramp_min_across_m &&
      std::min(ext_xy.x(), ext_xy.y()) > min_along)
    return Label::kRamp;
  return Label::kOther;
}

// A ramp candidate measured in its own frame: extents along its uphill direction and across
// it (2nd to 98th percentiles, so a few stray pixels do not count). A ramp one can walk is
// long along its slope and wide across it: a tilted strip where the floor curves up into a
// wall is long across and short along (the box around it in G, turned, is not). Its points
// must rise over its length as its tilt says: a patch fit with a tilt its points do not
// show is noise. (Whether it meets the floor one stands on is not asked: a ramp after a
// landing or another ramp meets that level instead.) Its class: kRamp when it holds, kFloor
// when it is a patch of the floor tilted by noise, else kOther.
Label RampHolds(const ClassifyParams& p, FrameState& s, size_t i) {
  const Plane& pl = s.report.planes[i];
  const Eigen::Vector2d n = pl.normal_G.head<2>();
  if (n.norm() < 1e-9) return Label::kOther;
  const Eigen::Vector2d up = -n.normalized() * (pl.normal_G.z() > 0 ? 1 : -1);
  const Eigen::Vector2d side(-up.y(), up.x());
  auto &a = s.ramp_along, &c = s.ramp_across, &h = s.ramp_height;
  a.clear();
  c.clear();
  h.clear();
  const size_t N = s.pts_G.size();
  for (size_t k = 0; k < N; ++k) {
    if (s.seg.pixel_region[k] != static_cast<int>(i)) continue;
    const Eigen::Vector3f& q = s.pts_G[k];
    a.push_back(static_cast<float>(up.x() * q.x() + up.y() * q.y()));
    c.push_back(static_cast<float>(side.x() * q.x() + side.y() * q.y()));
    h.push_back(static_cast<float>(q.z() - s.floor_z));
  }
  if (a.size() < 20) return Label::kOther;
  auto pct = [](std::vector<float>& v, double f) {
    const size_t k = static_cast<size_t>(f * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<ptrdiff_t>(k), v.end());
    return static_cast<double>(v[k]);
  };
  const double a_lo = pct(a, 0.02), a_hi = pct(a, 0.98);
  const double along = a_hi - a_lo;
  const double across = pct(c, 0.98) - pct(c, 0.02);
  // A surface seen along its slope leaves no gap there (rows a few cm apart); a fit across
  // a kerb's shadow, of the floor's end and the lower floor beyond, leaves one.
  constexpr double kBinM = 0.05;
  s.ramp_bins.assign(static_cast<size_t>(std::min(along, 20.0) / kBinM) + 1, 0);
  for (float v : a) {
    const double b = (v - a_lo) / kBinM;
    if (b >= 0 && b < static_cast<double>(s.ramp_bins.size()))
      s.ramp_bins[static_cast<size_t>(b)] = 1;
  }
  size_t run = 0, gap = 0;
  for (uint8_t filled : s.ramp_bins) {
    run = filled ? 0 : run + 1;
    gap = std::max(gap, run);
  }
  const double gap_m = static_cast<double>(gap) * kBinM;
  if (gap_m >= p.ramp_max_gap_m && gap_m >= 0.3 * along) return Label::kOther;
  const double h_lo = pct(h, 0.02), h_hi = pct(h, 0.98);
  const double tilt = std::acos(std::min(1.0, std::abs(pl.normal_G.z())));
  const bool rises = h_hi - h_lo > 0.5 * along * std::tan(tilt);
  // A ramp meets the floor at an edge: its foot, or its top when it goes down. A patch of a
  // floor in view (half its size or less) whose plane crosses the floor's height between 20%
  // and 80% of its length is that floor, tilted by correlated depth noise. (Its points are
  // floor points, weighed as such against bumps.)
  if (s.floor_plane >= 0 && 2 * pl.pixels <= s.report.planes[s.floor_plane].pixels) {
    const double rise = std::tan(tilt);
    const double a_c = up.dot(pl.centroid_G.head<2>()), h_c = pl.centroid_G.z() - s.floor_z;
    const double foot = h_c - (a_c - a_lo) * rise, top = h_c + (a_hi - a_c) * rise;
    const double cross = -foot / std::max(1e-6, top - foot);
    if (cross > 0.2 && cross < 0.8) return Label::kFloor;
  }
  // Cut by the view's bottom, a shorter ramp will do if it rises clear of the noise.
  const bool cut = CutAlongItsSlope(s, i) && along < p.ramp_min_along_m;
  return along >= (cut ? p.ramp_min_along_cut_m : p.ramp_min_along_m) &&
                 across >= p.ramp_min_across_m && rises &&
                 (!cut || h_hi - h_lo >= p.ramp_min_rise_cut_m)
             ? Label::kRamp
             : Label::kOther;
}

// A doorway's or a corridor's wall ends in a face across its thickness: a narrow vertical
// patch square to the wall, where the wall is, lying at or behind its surface as the camera
// sees it. That patch is the wall's (a jamb is no obstacle in the way). A box against a
// wall faces the camera in front of the wall's surface and stays what it is; so does a
// box's side behind its wide front, which classification may call a wall.
constexpr double kWallEndMaxM = 0.4;     // the patch's width: a wall's thickness and more
constexpr double kCornerPieceM = 0.6;    // how far a doorway's wall piece juts from a wall
constexpr double kCornerSeenM = 1.4;     // a wall piece rising out of view is seen this high
constexpr double kTallMinM = 0.8;        // and this much of its height
constexpr int kTallMinPixels = 500;      // in this many pixels
constexpr double kTallMinWidthM = 0.25;  // and wider than a pole
constexpr double kTallNearM = 2.0;       // and so near, when nothing else says wall
constexpr double kJambMinM = 0.6;        // a jamb near is seen this much of its height
constexpr double kPieceDeg = 12.0;       // a noisy face's pieces' normals agree within this
constexpr double kDoorMinM = 0.6;        // a doorway's opening: a narrow door's, at least
constexpr double kDoorMaxM = 1.6;        // and a double door's at most
constexpr double kDoorTopTolM = 0.1;     // two faces' tops cut by the view's top line
// Two vertical planes facing alike are one when their centroids lie within tol of each other
// along their mean normal, level (a wall stands upright: a small piece's normal, tilted by
// noise, would carry the other's centroid off over the distance between them).
bool Coplanar(const Plane& a, const Plane& b, double tol) {
  const Eigen::Vector2d na = a.normal_G.head<2>(), nb = b.normal_G.head<2>();
  const Eigen::Vector2d n = na + (na.dot(nb) < 0 ? -1.0 : 1.0) * nb;
  if (n.norm() < 1e-9) return false;
  return std::abs(n.normalized().dot((a.centroid_G - b.centroid_G).head<2>())) < tol;
}

void WallEnds(const ClassifyParams& p, FrameState& s) {
  std::vector<Plane>& planes = s.report.planes;
  // The walls: wide (not the part of a side wall in sight, which an object's side can be),
  // and going on above the view or standing 1.8 m (not a wide box's face); and four times
  // the patch's size (not a few noisy pixels of a person and a wall fit as one).
  std::vector<char>& wall = s.wall_end_ref;
  wall.assign(planes.size(), 0);
  for (size_t k = 0; k < planes.size(); ++k) {
    const Plane& w = planes[k];
    wall[k] = w.cls == Label::kWall && (w.max_G - w.min_G).head<2>().norm() >= p.min_wall_span_m &&
              (s.at_top[k] || w.max_G.z() - s.floor_z > 1.8);
  }
  // Far off, noise cuts a face into pieces, each too small to be a plane one can judge: the
  // vertical pieces of one plane (within kPieceDeg, each centroid on the other's plane within
  // the sensor's noise, boxes touching) are judged as one face, their boxes joined.
  const size_t P = planes.size();
  auto candidate = [&](size_t i) {
    return planes[i].cls == Label::kOther && s.planar[i] &&
           std::abs(planes[i].normal_G.z()) <= s.sin_vertical;
  };
  std::vector<int>& face = s.face_of;
  face.assign(P, -1);
  for (size_t i = 0; i < P; ++i) {
    if (!candidate(i)) continue;
    if (face[i] < 0) face[i] = static_cast<int>(i);
    for (size_t j = i + 1; j < P; ++j) {
      if (!candidate(j) || face[j] >= 0) continue;
      const Plane &a = planes[i], &b = planes[j];
      if (std::abs(a.normal_G.dot(b.normal_G)) < std::cos(kPieceDeg * M_PI / 180) ||
          (a.max_G.array() < b.min_G.array() - 0.1).any() ||
          (a.min_G.array() > b.max_G.array() + 0.1).any())
        continue;
      const double tol = std::max(0.03, 3.0 * SensorSigma(b.centroid_G.norm()));
      if (Coplanar(a, b, tol)) face[j] = face[i];
    }
  }
  std::vector<Plane>& joined = s.face_joined;
  std::vector<char>& top = s.face_at_top;
  std::vector<char>& bottom = s.face_at_bottom;
  joined.assign(P, Plane{});
  top.assign(P, 0);
  bottom.assign(P, 0);
  s.face_members.assign(P, 0);
  for (size_t i = 0; i < P; ++i) {
    if (face[i] < 0) continue;
    Plane& f = joined[static_cast<size_t>(face[i])];
    const Plane& pl = planes[i];
    if (f.pixels == 0) {
      f = pl;
    } else {
      f.min_G = f.min_G.cwiseMin(pl.min_G);
      f.max_G = f.max_G.cwiseMax(pl.max_G);
      if (pl.pixels > f.pixels) {
        f.normal_G = pl.normal_G;
        f.d = pl.d;
        f.centroid_G = pl.centroid_G;
      }
      f.pixels += pl.pixels;
    }
    top[static_cast<size_t>(face[i])] |= s.at_top[i];
    bottom[static_cast<size_t>(face[i])] |= s.at_bottom[i];
  }
  std::vector<int>& members = s.face_members;
  for (size_t i = 0; i < P; ++i) {
    if (face[i] >= 0) ++members[static_cast<size_t>(face[i])];
  }
  // A piece of wall in view that stands taller than any object's face rising out of the
  // view (a jamb, a doorway's wall piece beside it): not a wall for its width, but a corner
  // against it is a wall's too, and so is an end behind it.
  std::vector<char>& tall = s.wall_tall;
  tall.assign(P, 0);
  auto stands_tall = [&](size_t k) {
    const Plane& w = planes[k];
    return w.cls == Label::kWall && s.planar[k] && s.at_top[k] && w.pixels >= kTallMinPixels &&
           w.max_G.z() - s.floor_z >= kCornerSeenM && w.max_G.z() - w.min_G.z() >= kTallMinM;
  };
  for (size_t k = 0; k < P; ++k) tall[k] = !wall[k] && stands_tall(k);
  auto narrow = [&](const Plane& pl) {
    return (pl.max_G - pl.min_G).head<2>().norm() <= kWallEndMaxM;
  };
  // Piece i, or every piece of face i, is a wall's; given the wall `w` it stands against,
  // it runs the wall's height (what the sensor left out of it above and below is wall too).
  bool marked = false;
  auto mark = [&](size_t i, bool whole, const Plane* w) {
    for (size_t m = i; m < P; ++m) {
      if (whole ? face[m] != static_cast<int>(i) : m != i) continue;
      Plane& piece = planes[m];
      piece.cls = Label::kWall;
      if (w != nullptr) {
        piece.min_G.z() = std::min(piece.min_G.z(), w->min_G.z());
        piece.max_G.z() = std::max(piece.max_G.z(), w->max_G.z());
      }
      tall[m] = !wall[m] && stands_tall(m);
    }
    marked = true;
  };
  // Each piece alone, then each face of two pieces or more; again when that marked any, as a
  // piece found a wall's may be what another stands against (an unchanged pass changes
  // nothing).
  for (int pass = 0; pass < 2 && (pass == 0 || marked); ++pass) {
    for (size_t u = 0; u < 2 * P; ++u) {
      const size_t i = u % P;
      const bool whole = u >= P;
      if (face[i] < 0 || (whole && (face[i] != static_cast<int>(i) || members[i] < 2)) ||
          (!whole && planes[i].cls != Label::kOther))
        continue;
      const Plane& pl = whole ? joined[i] : planes[i];
      const bool end = narrow(pl);
      // Or a wall's piece between a wall along the way and a doorway: square to that wall,
      // from it to at most kCornerPieceM out, rising from the floor out of the view's top.
      // (Or from below the view's bottom, when what is in view stands higher than any box's
      // top that rises out of the view: a steep view cuts a box's face at both.)
      const bool corner =
          (whole ? top[i] : s.at_top[i]) &&
          (pl.min_G.z() - s.floor_z < 0.3 ||
           ((whole ? bottom[i] : s.at_bottom[i]) && pl.max_G.z() - s.floor_z >= kCornerSeenM));
      // Or a plane wider than a pole, rising out of the view's top and seen higher than the
      // furniture one walks around: a wall's piece (a doorway's beside its opening, a
      // partition), whoever stands by it; near, where a person is no plane that wide (farther
      // off, a person's front fits a plane within the noise). (Corner's bounds hold too:
      // standing on the floor, or cut at the view's bottom.)
      if (corner && pl.max_G.z() - s.floor_z >= kCornerSeenM &&
          (pl.max_G - pl.min_G).head<2>().norm() >= kTallMinWidthM &&
          pl.centroid_G.head<2>().norm() <= kTallNearM) {
        mark(i, whole, nullptr);
        continue;
      }
      if (!end && !corner) continue;
      for (size_t k = 0; k < P; ++k) {
        const Plane& w = planes[k];
        // (A corner piece rising out of the view's top is no person's few noisy pixels; a
        // doorway's face seen head-on may hold twice the pixels of the wall seen along it. A
        // piece standing tall serves whatever its pixels, an end behind it if it holds more.)
        if (wall[k] ? 2 * w.pixels < (corner && !end ? 1 : 8) * pl.pixels
                    : !tall[k] || (end && w.pixels < pl.pixels))
          continue;
        if (std::abs(w.normal_G.dot(pl.normal_G)) > 0.5) continue;
        if (((pl.max_G.head<2>().array() < w.min_G.head<2>().array() - 0.1).any()) ||
            ((pl.min_G.head<2>().array() > w.max_G.head<2>().array() + 0.1).any()))
          continue;
        // Signed distance from the wall's plane, positive on the camera's side: the patch's
        // two ends.
        const auto [lo, hi] = SideDistanceExtent(w, pl.min_G, pl.max_G, pl.centroid_G.z());
        // (Against a jamb, a doorway's wall piece runs away from the camera's side of it: the
        // wall's corner at the opening.)
        if ((end && hi < 0.05 && lo > -kWallThicknessM) ||
            (corner && std::abs(lo) < 0.05 && hi < kCornerPieceM) ||
            (corner && tall[k] && std::abs(hi) < 0.05 && lo > -p.min_wall_span_m)) {
          mark(i, whole, &w);
          break;
        }
      }
    }
  }
  // A wall across the way with a doorway in it: two faces in one plane, each rising out of
  // the view's top, an opening kDoorMinM-kDoorMaxM wide between them. Both are wall, however
  // far each juts from the walls along the way.
  // (Either may have been found a corner piece above.)
  std::vector<char>& open = s.face_open;  // per face: a piece of it not yet a wall
  open.assign(P, 0);
  for (size_t m = 0; m < P; ++m) {
    if (face[m] >= 0 && planes[m].cls == Label::kOther) open[static_cast<size_t>(face[m])] = 1;
  }
  // (The other face may be wide enough to be a wall already: the wider of the two.)
  for (size_t i = 0; i < P; ++i) {
    if (face[i] != static_cast<int>(i) || !top[i]) continue;
    const Plane& a = joined[i];
    if (a.normal_G.head<2>().norm() < 0.5) continue;
    for (size_t j = 0; j < P; ++j) {
      const bool is_wall = face[j] < 0 && wall[j];
      if (j == i || (!is_wall && (face[j] != static_cast<int>(j) || (top[j] && j < i))) ||
          (!open[i] && !open[j]))
        continue;
      const Plane& b = is_wall ? planes[j] : joined[j];
      // (The other may stop a few rows short of the view's top, as high as this one.)
      if (!is_wall && !top[j] && b.max_G.z() < a.max_G.z() - kDoorTopTolM) continue;
      if (std::abs(a.normal_G.dot(b.normal_G)) < std::cos(kPieceDeg * M_PI / 180)) continue;
      const double tol = std::max(0.05, 3.0 * SensorSigma(b.centroid_G.norm()));
      if (!Coplanar(a, b, tol)) continue;
      const auto [a0, a1] = AlongExtent(a.normal_G, a.min_G, a.max_G);
      const auto [b0, b1] = AlongExtent(a.normal_G, b.min_G, b.max_G);
      const double gap = std::max(b0 - a1, a0 - b1);
      if (gap < kDoorMinM || gap > kDoorMaxM) continue;
      for (size_t m = 0; m < P; ++m) {
        const bool piece = face[m] == static_cast<int>(i) || face[m] == static_cast<int>(j);
        if (piece && planes[m].cls == Label::kOther) planes[m].cls = Label::kWall;
      }
      break;
    }
  }
  // A doorway's jambs face each other across its opening. A narrow upright face (a wall's
  // thickness) seen higher than any box, facing a jamb that stands tall across kDoorMinM-
  // kDoorMaxM, level with it along the way, is the other jamb; and a narrow face square to
  // it, at or behind its surface, is the wall's piece beside it (the rest out of view).
  for (size_t i = 0; i < P; ++i) {
    Plane& a = planes[i];
    if (a.cls != Label::kOther || !s.planar[i] || std::abs(a.normal_G.z()) > s.sin_vertical ||
        !narrow(a) || a.max_G.z() - s.floor_z < kCornerSeenM ||
        a.max_G.z() - a.min_G.z() < kJambMinM)
      continue;
    for (size_t j = 0; j < P; ++j) {
      const Plane& b = planes[j];
      if (!tall[j] || !narrow(b) || b.normal_G.dot(a.normal_G) > -std::cos(kPieceDeg * M_PI / 180))
        continue;
      const double gap = CameraSideDistance(b, a.centroid_G);
      if (gap < kDoorMinM || gap > kDoorMaxM || CameraSideDistance(a, b.centroid_G) < kDoorMinM)
        continue;
      const auto [a0, a1] = AlongExtent(a.normal_G, a.min_G, a.max_G);
      const auto [b0, b1] = AlongExtent(a.normal_G, b.min_G, b.max_G);
      if (std::min(a1, b1) - std::max(a0, b0) < 0.5 * std::min(a1 - a0, b1 - b0)) continue;
      a.cls = Label::kWall;
      for (size_t m = 0; m < P; ++m) {
        Plane& piece = planes[m];
        if (piece.cls != Label::kOther || !s.planar[m] ||
            std::abs(piece.normal_G.z()) > s.sin_vertical || !narrow(piece) ||
            std::abs(piece.normal_G.dot(a.normal_G)) > 0.5 ||
            (piece.max_G.array() < a.min_G.array() - 0.1).any() ||
            (piece.min_G.array() > a.max_G.array() + 0.1).any())
          continue;
        const auto [lo, hi] = SideDistanceExtent(a, piece.min_G, piece.max_G, piece.centroid_G.z());
        if (hi < 0.05 && lo > -kWallThicknessM) piece.cls = Label::kWall;
      }
      break;
    }
  }
  // A vertical fragment beside a wall other than the reference ones (an end or piece just
  // found, or a narrower wall), in its plane within 5 cm and 10 deg, is that wall's too: the
  // sensor split it above and below. (A fragment found so is a wall the next may join.)
  for (bool grew = true; grew;) {
    grew = false;
    for (size_t i = 0; i < planes.size(); ++i) {
      Plane& pl = planes[i];
      if (pl.cls != Label::kOther || !s.planar[i] || std::abs(pl.normal_G.z()) > s.sin_vertical)
        continue;
      for (size_t k = 0; k < planes.size(); ++k) {
        const Plane& w = planes[k];
        if (w.cls != Label::kWall || wall[k] || std::abs(w.normal_G.dot(pl.normal_G)) < 0.985 ||
            !Coplanar(w, pl, 0.05) || (pl.max_G.array() < w.min_G.array() - 0.1).any() ||
            (pl.min_G.array() > w.max_G.array() + 0.1).any())
          continue;
        pl.cls = Label::kWall;
        grew = true;
        break;
      }
    }
  }
}

// A wall stands taller than a person. A vertical face standing on the floor whose top is in
// view, clear of the view's edges, and lower than that is an object's (a table's legs seen
// along it, a bench, a wide box), unless the wall goes on above it: its plane holds points
// 0.2-0.4 m above its top (another piece, or points left unsegmented, as noise splits a far
// wall), not just a table's top at its edge.
// (A riser or a kerb is lower still: stairs later.)
constexpr double kWallMinTopM = 1.5;     // a wall's top, when in view, is higher
constexpr double kObjectFaceMinM = 0.3;  // an object's face is taller than a riser or a kerb
constexpr double kAboveM = 0.2;          // above its top by more than a table's top or apron
void LowFaces(FrameState& s) {
  std::vector<Plane>& planes = s.report.planes;
  if (!s.report.floor_found) return;
  std::vector<int>& cand = s.low_face;
  cand.clear();
  for (size_t i = 0; i < planes.size(); ++i) {
    const Plane& pl = planes[i];
    if (pl.cls != Label::kWall || s.at_edge[i] || pl.min_G.z() - s.floor_z >= 0.3 ||
        pl.max_G.z() - s.floor_z >= kWallMinTopM || pl.max_G.z() - pl.min_G.z() < kObjectFaceMinM)
      continue;
    cand.push_back(static_cast<int>(i));
  }
  if (cand.empty()) return;
  // Every other row and column: its own points and points on its plane above it.
  std::vector<int>&own = s.low_face_own, &above = s.low_face_above;
  own.assign(cand.size(), 0);
  above.assign(cand.size(), 0);
  const size_t W = static_cast<size_t>(std::max(1, s.cloud.width)), N = s.pts_G.size();
  for (size_t v = 0; v * W < N; v += 2) {
    for (size_t i = v * W; i < v * W + W && i < N; i += 2) {
      const Eigen::Vector3f& q = s.pts_G[i];
      if (!std::isfinite(q.z())) continue;
      for (size_t k = 0; k < cand.size(); ++k) {
        if (s.seg.pixel_region[i] == cand[k]) {
          ++own[k];
          continue;
        }
        const Plane& pl = planes[static_cast<size_t>(cand[k])];
        if (q.z() <= pl.max_G.z() + kAboveM || q.z() > pl.max_G.z() + 2 * kAboveM ||
            q.x() < pl.min_G.x() - 0.1 || q.x() > pl.max_G.x() + 0.1 ||
            q.y() < pl.min_G.y() - 0.1 || q.y() > pl.max_G.y() + 0.1)
          continue;
        const double tol = std::max(0.05, 3.0 * SensorSigma(static_cast<double>(q.norm())));
        if (std::abs(pl.normal_G.dot(q.cast<double>()) + pl.d) < tol) ++above[k];
      }
    }
  }
  for (size_t k = 0; k < cand.size(); ++k) {
    if (8 * above[k] < own[k]) planes[static_cast<size_t>(cand[k])].cls = Label::kOther;
  }
}

}  // namespace

bool CutAlongItsSlope(const FrameState& s, size_t i) {
  const Eigen::Vector3d& n = s.report.planes[i].normal_G;
  return s.at_bottom[i] && std::abs(n.x()) > std::cos(M_PI / 6) * n.head<2>().norm();
}

void Classify(const ClassifyParams& p, const CameraParams& cam, FrameState& s) {
  SceneReport& r = s.report;
  s.cos_level = std::cos(p.horizontal_deg * M_PI / 180);
  s.sin_vertical = std::sin(p.vertical_deg * M_PI / 180);
  PlaneStatistics(s);
  const size_t R = r.planes.size();
  // A region is a plane only if its points lie on it within the sensor's noise (a curved
  // surface such as a person grows into a region of many nearly-planar cells).
  s.planar.assign(R, 1);
  for (size_t i = 0; i < R; ++i) {
    const double z = s.fits[i].mean.z();
    const double allowed = std::max(0.008, 2.0 * SensorSigma(z) + 0.3 * cam.quant_m_per_m2 * z * z);
    if (r.planes[i].rms_m > allowed) s.planar[i] = 0;
  }
  FindFloor(cam, s);
  PlaneSpans(s);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < R; ++i) {
    Plane& pl = r.planes[i];
    pl.height_m = r.floor_found ? pl.centroid_G.z() - s.floor_z : nan;
    pl.cls = ClassOf(p, s, i);
    if (pl.cls == Label::kRamp) pl.cls = RampHolds(p, s, i);
  }
  LowFaces(s);
  WallEnds(p, s);
  if (!r.floor_found) r.status = "no floor found";
}

}  // namespace wayfind::stack::internal
