// Stage: levelling. Gravity from the attitude sensor, else from the largest plane facing
// up-ish; then the cloud rotated into G.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "stages.h"

namespace wayfind::stack::internal {

Eigen::Matrix3d LevelFromImu(const sensors::ImuSample& s) {
  Eigen::Vector3d rpy;
  if (s.rpy_rad) {
    rpy = *s.rpy_rad;
  } else {
    const Eigen::Vector2d t = sensors::TiltFromAccel(s.accel_mps2);
    rpy = {t[0], t[1], 0};
  }
  const Eigen::Matrix3d R_GK = (Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  return R_GK * sensors::OpticalFromBody();
}

Eigen::Matrix3d LevelFromUp(const Eigen::Vector3d& up_C) {
  const Eigen::Vector3d z = up_C.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - z.z() * z;  // optical axis, horizontal
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY().cross(z);
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  return R;
}

namespace {

// The rotation by rotation vector w.
Eigen::Matrix3d Rot(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// The rotation vector that turns unit a onto unit b.
Eigen::Vector3d Between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d c = a.cross(b);
  const double sn = c.norm();
  if (sn < 1e-12) return Eigen::Vector3d::Zero();
  return c / sn * std::atan2(sn, a.dot(b));
}

double Median(std::vector<double>& v) {
  const size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<ptrdiff_t>(h), v.end());
  return v[h];
}

// This frame's measure of the sensor's offset: the floor one stands on, taken as the plane
// facing up within the allowed angle of the sensor's up with the most pixels in the bottom
// third of the image (the ground nearest the feet). Its distance from the camera does not
// depend on the sensor, so with the camera height known the plane must lie that far below
// (within the gait's bob): a ramp or stair ahead does not pass under the camera and is not
// taken for the floor. A ramp under the feet does: the estimate is the median of a cluster
// of the kept frames' measures (within kAgreeRad of one another), the first one until
// another has held twice as many for kSwitchS, applied from the first such frame when the
// height is known, else from the kMinOffsetFrames-th. Walls stand plumb whatever the floor
// does: when two large upright planes facing different ways are in view (LevelWalls), their
// up is the measure if the floor's disagrees (a ramp underfoot), or with no floor in view;
// else two parallel level planes a riser or more apart are (LevelPair). Such frames vouch
// for their measure, and a cluster vouched for in kMinEvidenceFrames frames takes over at
// once from one never vouched for: a walk that began on a ramp. So does, later, a floor
// walked on at the camera's height from one whose first floor was a plane walked towards
// (CameSweeping: a walk that began before a ramp, the floor underfoot out of view), and at
// once one walked on again after a ramp from one walked only at first (Visits: a walk that
// began on a ramp).
constexpr size_t kMinOffsetFrames = 15;
constexpr double kHeightTol = 0.06;
constexpr double kAgreeRad = 1.0 * M_PI / 180.0;
// A ramp runs 9.1 m at most between landings (ADA 405.6); a wheelchair takes it at 0.4 m/s
// (the advisor's limit on a ramp) in 23 s.
constexpr double kSwitchS = 30.0;
// Walls' up and the floor's disagree beyond this when the floor is not level.
constexpr double kWallsAgreeRad = 2.0 * M_PI / 180.0;
constexpr int kMinEvidenceFrames = 3;

// A plane facing up within the allowed angle of the sensor's up (cos_max), 0.3 m or more
// below the camera.
bool FacesUp(const PlaneFit& f, const Eigen::Vector3d& up_C, double cos_max) {
  return f.normal.dot(up_C) >= cos_max && f.d >= 0.3;
}

// With no floor underfoot in view: two large level-looking planes, parallel (within
// kAgreeRad) and a riser or more apart in height, are level: stair treads, a landing and
// the floor beyond, a floor and a table top, a floor and the ceiling (facing down, above
// the camera). A ramp has no parallel twin at another height. Their normal, facing up and
// weighted by pixels, is the up; none when there is no such pair.
std::optional<Eigen::Vector3d> LevelPair(const FrameState& s, double cos_max) {
  constexpr double kMinApartM = 0.08;  // the lowest riser a code allows, about
  constexpr double kMinPixels = 1000;
  const double cos_agree = std::cos(kAgreeRad);
  auto pixels = [&](size_t i) { return static_cast<double>(s.seg.regions[i].n); };
  // The plane's normal facing up, and its height in C along it; none for a plane that
  // neither faces up below the camera nor down above it.
  auto level = [&](size_t i) -> std::optional<std::pair<Eigen::Vector3d, double>> {
    const PlaneFit& f = s.fits[i];
    if (pixels(i) < kMinPixels) return std::nullopt;
    if (FacesUp(f, s.imu_up_C, cos_max)) return std::make_pair(f.normal, -f.d);
    if (FacesUp(f, -s.imu_up_C, cos_max))  // facing down, 0.3 m or more above: a ceiling
      return std::make_pair(Eigen::Vector3d(-f.normal), f.d);
    return std::nullopt;
  };
  const size_t n = s.fits.size();
  double best = 0;
  std::optional<Eigen::Vector3d> up;
  for (size_t i = 0; i < n; ++i) {
    const auto a = level(i);
    if (!a) continue;
    for (size_t j = i + 1; j < n; ++j) {
      const auto b = level(j);
      if (!b || a->first.dot(b->first) < cos_agree || std::abs(a->second - b->second) < kMinApartM)
        continue;
      const double na = pixels(i), nb = pixels(j);
      if (std::min(na, nb) > best) {
        best = std::min(na, nb);
        up = (na * a->first + nb * b->first).normalized();
      }
    }
  }
  return up;
}

// Two large upright planes facing ways 45 deg or more apart (a side wall and the wall at the
// corridor's end, a doorway's wall, a corner, a box): walls stand plumb whatever the floor
// under the feet does, so the up lies along both. The pair with the most pixels; none when
// there is no such pair.
std::optional<Eigen::Vector3d> LevelWalls(FrameState& s, double cos_max) {
  const double sin_max = std::sqrt(std::max(0.0, 1 - cos_max * cos_max));
  const double min_px = s.cloud.width * s.cloud.height / 40.0;
  const double cos_apart = std::cos(45.0 * M_PI / 180.0);
  // Spread (the fit's middle eigenvalue) of a plane 0.7 m across its narrower way: no riser,
  // kerb or strip.
  constexpr double kMinSpread2 = 0.7 * 0.7 / 12;
  // And its noise small against its spread (rms / spread <= 0.03): a far wall's normal,
  // through noise of centimetres, may be off by degrees.
  constexpr double kMaxTilt2 = 0.03 * 0.03;
  std::vector<size_t>& walls = s.level_walls;
  walls.clear();
  for (size_t i = 0; i < s.fits.size(); ++i) {
    const PlaneFit& f = s.fits[i];
    if (static_cast<double>(s.seg.regions[i].n) >= min_px && f.second >= kMinSpread2 &&
        std::abs(f.normal.dot(s.imu_up_C)) <= sin_max &&
        std::sqrt(f.mse) <= std::max(0.01, 1.5 * SensorSigma(f.mean.norm())) &&
        f.mse <= kMaxTilt2 * f.second)
      walls.push_back(i);
  }
  double best = 0;
  std::optional<Eigen::Vector3d> up;
  for (size_t a = 0; a < walls.size(); ++a) {
    const size_t i = walls[a];
    for (size_t b = a + 1; b < walls.size(); ++b) {
      const size_t j = walls[b];
      if (std::abs(s.fits[i].normal.dot(s.fits[j].normal)) > cos_apart) continue;
      Eigen::Vector3d u = s.fits[i].normal.cross(s.fits[j].normal).normalized();
      if (u.dot(s.imu_up_C) < 0) u = -u;
      const double px = static_cast<double>(std::min(s.seg.regions[i].n, s.seg.regions[j].n));
      if (u.dot(s.imu_up_C) >= cos_max && px > best) {
        best = px;
        up = u;
      }
    }
  }
  return up;
}

// A plane the floor measure passed over for its distance alone (within kMissM of the
// camera's height, not kHeightTol), in the frames of the last kSweepS: a plane ahead. When
// a cluster takes over with such a plane's normal, and its distance came nearer the height
// frame after frame (by kApproachM or more, on one side) and on into the floor now taken
// (within kStepM of the last miss: no riser between), that cluster's first floor was a plane
// walked towards (a ramp, its crest nearing), not the floor the walk began on.
constexpr double kSweepS = 1.5, kMissM = 0.3, kApproachM = 0.02, kStepM = 0.05;
// The gait's bob: the floor walked on lies this near the camera's height.
constexpr double kBobM = 0.03;

bool CameSweeping(const StackMemory& m, const Eigen::Vector3d& c, double d_now) {
  const StackMemory::Miss *first = nullptr, *last = nullptr;
  for (const StackMemory::Miss& q : m.up_misses) {
    if ((q.w - c).squaredNorm() >= kAgreeRad * kAgreeRad) continue;
    if (!first || q.stamp_ns < first->stamp_ns) first = &q;
    if (!last || q.stamp_ns > last->stamp_ns) last = &q;
  }
  if (!first || !std::isfinite(d_now) || (first->d_off < 0) != (d_now < 0)) return false;
  return std::abs(d_now) <= std::abs(first->d_off) - kApproachM &&
         std::abs(d_now - last->d_off) <= kStepM;
}

// The floors walked on, stretch by stretch: a floor measure joins the last stretch when
// within kAgreeRad of its mean and kVisitGapS of its last frame, else begins another. The
// level recurs: the floors before and after a ramp are parallel. Of two orientations a and
// b, a walked on in two stretches with a third orientation walked between them (a second
// ramp: levels are parallel, so at most one of the three is level) is the level rather than
// b, unless b recurs so too; a ramp then a landing then a ramp again is no such evidence, as
// the stretch between them is b's.
constexpr size_t kMaxVisits = 64;
constexpr double kVisitGapS = 2.0;

void AddVisit(StackMemory& m, const Eigen::Vector3d& w, int64_t now) {
  auto& v = m.up_visits;
  if (!v.empty() && (w - v.back().w).squaredNorm() < kAgreeRad * kAgreeRad &&
      now >= v.back().last_ns && (now - v.back().last_ns) * 1e-9 <= kVisitGapS) {
    StackMemory::Visit& b = v.back();
    ++b.n;
    b.w += (w - b.w) / b.n;
    b.last_ns = now;
    return;
  }
  if (v.size() >= kMaxVisits) v.erase(v.begin());
  v.push_back({w, now, 1});
}

// How many separate stretches walked on lie within kAgreeRad of c, each of
// kMinEvidenceFrames frames or more; two are separate when a stretch kAgreeRad * 2 or more
// from both c and `other` lies between them.
int Visits(const StackMemory& m, const Eigen::Vector3d& c, const Eigen::Vector3d& other) {
  const double r2 = kAgreeRad * kAgreeRad;
  int count = 0;
  bool on = false;
  for (const StackMemory::Visit& q : m.up_visits) {
    if (q.n < kMinEvidenceFrames) continue;
    if ((q.w - c).squaredNorm() < r2) {
      count += !on;
      on = true;
    } else if ((q.w - c).squaredNorm() >= 4 * r2 && (q.w - other).squaredNorm() >= 4 * r2) {
      on = false;
    }
  }
  return count;
}

void LearnUpOffset(const CameraParams& cam, FrameState& s, StackMemory& m) {
  const double cos_max = std::cos(cam.attitude_offset_max_deg * M_PI / 180.0);
  const size_t nreg = s.fits.size();
  std::vector<int>& low = s.level_low_px;
  low.assign(nreg, 0);
  const int W = s.cloud.width, H = s.cloud.height;
  for (int v = H - H / 3; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const int r = s.seg.pixel_region[static_cast<size_t>(v) * W + u];
      if (r >= 0 && static_cast<size_t>(r) < nreg) ++low[r];
    }
  }
  const int min_low = std::max(200, W * (H / 3) / 20);
  int best = 0, best_miss = 0;
  int fi = -1, miss = -1;
  for (size_t i = 0; i < nreg; ++i) {
    const PlaneFit& f = s.fits[i];
    if (low[i] < min_low || !FacesUp(f, s.imu_up_C, cos_max)) continue;
    if (cam.height_m > 0 && std::abs(f.d - cam.height_m) > kHeightTol) {
      if (std::abs(f.d - cam.height_m) <= kMissM && low[i] > best_miss) {
        best_miss = low[i];
        miss = static_cast<int>(i);
      }
      continue;
    }
    if (low[i] > best) {
      best = low[i];
      fi = static_cast<int>(i);
    }
  }
  // The floor's measure, unless the walls in view say it is not level (a ramp underfoot):
  // then theirs. Walls or a level pair are evidence of the level; the floor alone is not.
  const std::optional<Eigen::Vector3d> walls = LevelWalls(s, cos_max);
  std::optional<Eigen::Vector3d> up_seen;
  bool evidence = false;
  if (fi >= 0) {
    up_seen = s.fits[fi].normal;
    if (walls) {
      evidence = true;
      if (Between(*walls, *up_seen).norm() > kWallsAgreeRad) up_seen = walls;
    }
  } else if (walls) {
    up_seen = walls;
    evidence = true;
  } else {
    up_seen = LevelPair(s, cos_max);
    evidence = up_seen.has_value();
  }
  const int64_t now = s.frame->stamp_ns;
  std::erase_if(m.up_misses, [&](const StackMemory::Miss& q) {
    return q.stamp_ns > now || (now - q.stamp_ns) * 1e-9 > kSweepS;
  });
  if (miss >= 0) {
    m.up_misses.push_back(
        {Between(s.imu_up_C, s.fits[miss].normal), s.fits[miss].d - cam.height_m, now});
  }
  if (!up_seen) return;
  // The floor's distance off the camera's height (NaN: no floor measured this frame).
  const double d_off = fi >= 0 && cam.height_m > 0 ? s.fits[fi].d - cam.height_m
                                                   : std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d w = Between(s.imu_up_C, *up_seen);
  if (std::isfinite(d_off)) AddVisit(m, w, now);
  const size_t cap = static_cast<size_t>(cam.attitude_offset_frames);
  auto& o = m.up_offsets;
  auto& nb = m.up_neighbours;
  auto& ev = m.up_evidence;
  const double r2 = kAgreeRad * kAgreeRad;
  size_t slot = o.size();
  if (o.size() < cap) {
    o.push_back(w);
    nb.push_back(0);
    ev.push_back(evidence);
    m.up_d.push_back(d_off);
    m.up_stamp.push_back(now);
  } else {  // the oldest sample leaves, with its share of its neighbours' counts
    slot = m.up_offsets_next % cap;
    for (size_t j = 0; j < o.size(); ++j) {
      if (j != slot && (o[slot] - o[j]).squaredNorm() < r2) --nb[j];
    }
    o[slot] = w;
    nb[slot] = 0;
    ev[slot] = evidence;
    m.up_d[slot] = d_off;
    m.up_stamp[slot] = now;
  }
  for (size_t j = 0; j < o.size(); ++j) {
    if (j != slot && (w - o[j]).squaredNorm() < r2) {
      ++nb[j];
      ++nb[slot];
    }
  }
  m.up_offsets_next = (m.up_offsets_next + 1) % cap;
  // The cluster in use stays until another has been the largest for kSwitchS and holds twice
  // its frames: walking a ramp for longer than the level floor before it (or for longer than
  // the kept frames span) does not make the ramp the level. Only one of fewer than
  // kMinEvidenceFrames frames, not yet established, gives way at once to a larger one that
  // walls or level pairs vouch for more often (a first pair off by noise does not stay; a
  // floor seen briefly before a ramp does).
  const size_t best_i = static_cast<size_t>(std::max_element(nb.begin(), nb.end()) - nb.begin());
  Eigen::Vector3d center = o[best_i];
  bool move = true;                  // the estimate follows its cluster's median
  bool changed = !m.has_up_cluster;  // another cluster is in use from this frame
  if (m.has_up_cluster) {
    int current = 0;
    for (size_t j = 0; j < o.size(); ++j) current += (o[j] - m.up_offset).squaredNorm() < r2;
    if ((o[best_i] - m.up_offset).squaredNorm() < r2) {
      m.up_rival_since_ns = -1;
    } else {
      if (m.up_rival_since_ns < 0 || (o[best_i] - m.up_rival).squaredNorm() >= 4 * r2 ||
          now < m.up_rival_since_ns)
        m.up_rival_since_ns = now;
      m.up_rival = o[best_i];
    }
    const bool lasting = m.up_rival_since_ns >= 0 &&
                         static_cast<double>(now - m.up_rival_since_ns) * 1e-9 >= kSwitchS;
    // A cluster the walls (or a level pair) vouch for in kMinEvidenceFrames frames takes over
    // at once from one they never did: the first floor walked was a ramp.
    auto evidence_near = [&](const Eigen::Vector3d& c) {
      int k = 0;
      for (size_t j = 0; j < o.size(); ++j) k += ev[j] && (o[j] - c).squaredNorm() < r2;
      return k;
    };
    const int current_ev = evidence_near(m.up_offset);
    // A cluster whose first floor came sweeping into the camera's height (CameSweeping: the
    // first floor seen was a plane ahead) gives way, unvouched, to one of kMinOffsetFrames
    // frames, twice its own, whose last kMinEvidenceFrames floors lie at the height within
    // the gait's bob: the floor one walks on.
    // (Whether the last kMinEvidenceFrames floors of the cluster around c lie at the height.)
    auto steady = [&](const Eigen::Vector3d& c) {
      std::vector<std::pair<int64_t, double>>& recent = s.level_recent;
      recent.clear();
      for (size_t j = 0; j < o.size(); ++j) {
        if ((o[j] - c).squaredNorm() < r2) recent.emplace_back(m.up_stamp[j], m.up_d[j]);
      }
      std::sort(recent.begin(), recent.end());
      int k = 0;
      for (size_t j = recent.size(); j-- > 0 && k < kMinEvidenceFrames;) {
        if (!(std::abs(recent[j].second) <= kBobM)) break;
        ++k;
      }
      return k >= kMinEvidenceFrames;
    };
    const bool swept_out = m.up_swept && current_ev == 0 &&
                           static_cast<size_t>(nb[best_i]) + 1 >= kMinOffsetFrames &&
                           nb[best_i] + 1 > 2 * current &&
                           (o[best_i] - m.up_offset).squaredNorm() >= r2 && steady(o[best_i]);
    // Unvouched, it gives way at once to this frame's floor when that orientation has been
    // walked on in more separate stretches than it (Visits: the level recurs, a ramp walked
    // first does not), its last floors at the height.
    bool recurred =
        current_ev == 0 && std::isfinite(d_off) && (w - m.up_offset).squaredNorm() >= 4 * r2;
    if (recurred) {
      const int here = Visits(m, w, m.up_offset);
      recurred = here >= 2 && here > Visits(m, m.up_offset, w) && steady(w);
    }
    int vouched = -1, vouched_n = 0;
    for (size_t i = 0; current_ev == 0 && i < o.size(); ++i) {
      if (!ev[i]) continue;
      const int k = evidence_near(o[i]);
      if (k > vouched_n) {
        vouched_n = k;
        vouched = static_cast<int>(i);
      }
    }
    if (vouched >= 0 && vouched_n >= kMinEvidenceFrames) {
      center = o[static_cast<size_t>(vouched)];
      m.up_established = false;
      m.up_rival_since_ns = -1;
      changed = true;
    } else if (recurred) {
      center = w;
      m.up_established = true;
      m.up_rival_since_ns = -1;
      changed = true;
    } else if (!swept_out &&
               (m.up_established || current >= kMinEvidenceFrames
                    ? nb[best_i] + 1 <= 2 * current || !lasting
                    : nb[best_i] + 1 <= current || evidence_near(o[best_i]) <= current_ev)) {
      center = m.up_offset;
      // Kept, once it has had a cluster's worth of frames it moves only with that many of
      // its own: the few frames of a ramp's crease, halfway between, do not carry it off
      // towards the ramp.
      if (static_cast<size_t>(current) >= kMinOffsetFrames) m.up_established = true;
      move = !m.up_established || static_cast<size_t>(current) >= kMinOffsetFrames;
    } else {  // the rival takes over
      m.up_established = static_cast<size_t>(nb[best_i]) + 1 >= kMinOffsetFrames;
      m.up_rival_since_ns = -1;
      changed = true;
    }
  }
  std::vector<double>& c = s.level_median;
  for (int k = 0; move && k < 3; ++k) {
    c.clear();
    for (const auto& x : o) {
      if ((x - center).squaredNorm() < r2) c.push_back(x[k]);
    }
    if (c.empty()) c.push_back(center[k]);
    m.up_offset[k] = Median(c);
  }
  if (changed) m.up_swept = CameSweeping(m, m.up_offset, d_off);
  m.has_up_cluster = true;
  m.has_up_offset = cam.height_m > 0 || m.up_offsets.size() >= kMinOffsetFrames;
}

}  // namespace

void GravityHint(const CameraParams& cam, FrameState& s, const StackMemory& m) {
  s.has_up_C = s.imu != nullptr;
  s.up_C = s.imu_up_C = Eigen::Vector3d::Zero();
  if (!s.imu) return;
  s.imu_up_C = LevelFromImu(*s.imu).transpose() * Eigen::Vector3d::UnitZ();
  s.up_C = s.imu_up_C;
  if (cam.attitude_offset_max_deg > 0 && m.has_up_offset) {
    s.up_C = (Rot(m.up_offset) * s.imu_up_C).normalized();
  }
}

bool Level(const CameraParams& cam, FrameState& s, StackMemory& m) {
  SceneReport& r = s.report;
  if (s.imu) {
    r.R_GC = LevelFromImu(*s.imu);
    r.tilt_from_imu = true;
    if (cam.attitude_offset_max_deg > 0) {
      LearnUpOffset(cam, s, m);
      if (m.has_up_offset) r.R_GC = LevelFromUp(Rot(m.up_offset) * s.imu_up_C);
    }
  } else {
    // The largest plane facing up-ish (within 60 deg of the image's up, -y of C).
    double best = 0;
    int fi = -1;
    for (size_t i = 0; i < s.fits.size(); ++i) {
      const double c = -s.fits[i].normal.y();
      if (c > 0.5 && s.seg.regions[i].n > best) {
        best = s.seg.regions[i].n;
        fi = static_cast<int>(i);
      }
    }
    if (fi < 0) {
      r.status = "tilt unknown: no attitude sample and no floor plane";
      return false;
    }
    r.R_GC = LevelFromUp(s.fits[fi].normal);
  }
  const Eigen::Matrix3f Rf = r.R_GC.cast<float>();
  const size_t N = s.cloud.points_C.size();
  s.pts_G.resize(N);
  for (size_t i = 0; i < N; ++i) s.pts_G[i] = Rf * s.cloud.points_C[i];  // NaN stays NaN
  return true;
}

}  // namespace wayfind::stack::internal
