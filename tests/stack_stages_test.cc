// Unit tests of the stack's stages (stack/src/stages.h) on depth images ray-cast in the test
// from a few analytic solids (no sim/): a floor, a crease into a ramp, five steps up and
// down, a box on the floor, a cable, a drop edge. World frame W: x forward, y left, z up,
// the floor at z = 0 (REP-103).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <random>

#include "stages.h"
#include "wayfind/stack/stack.h"

namespace wayfind::stack::internal {
namespace {

constexpr double kDeg = M_PI / 180;

// A solid: an axis-aligned box, or a ramp (its top face z = hi.z + (x - lo.x) * slope over
// the box's x and y extent; slope < 0 goes down).
struct Solid {
  Eigen::Vector3d lo, hi;
  double slope = 0;  // ramp when not 0
};

// The nearest hit of the ray o + t d (t > 0) with the solids, or infinity.
double Cast(const std::vector<Solid>& solids, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Solid& s : solids) {
    if (s.slope != 0) {
      // The ramp's top face: n . p = c with n = (-slope, 0, 1), through (lo.x, *, hi.z).
      const Eigen::Vector3d n(-s.slope, 0, 1);
      const double den = n.dot(d);
      if (std::abs(den) < 1e-12) continue;
      const double t = (n.dot(Eigen::Vector3d(s.lo.x(), 0, s.hi.z())) - n.dot(o)) / den;
      const Eigen::Vector3d p = o + t * d;
      if (t > 0 && t < best && p.x() >= s.lo.x() && p.x() <= s.hi.x() && p.y() >= s.lo.y() &&
          p.y() <= s.hi.y())
        best = t;
      continue;
    }
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        miss = o[a] < s.lo[a] || o[a] > s.hi[a];
        continue;
      }
      double ta = (s.lo[a] - o[a]) / d[a], tb = (s.hi[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      miss = t0 > t1;
    }
    if (!miss && t0 > 0 && t0 < best) best = t0;
  }
  return best;
}

// A Kinect v1 frame of `solids` from a camera `height` m above the floor at x = 0, looking
// along +x pitched `pitch_deg` down; depth in millimetres as the sensor gives it.
sensors::RgbdFrame Render(const std::vector<Solid>& solids, double height, double pitch_deg,
                          sensors::TimestampNs stamp = 0) {
  sensors::RgbdFrame f;
  f.stamp_ns = stamp;
  f.intrinsics = sensors::Intrinsics::KinectV1();
  const sensors::Intrinsics& k = f.intrinsics;
  f.depth.Resize(k.width, k.height);
  const Eigen::Matrix3d R_WC =
      sensors::RotationFromRpy(0, pitch_deg * kDeg, 0) * sensors::OpticalFromBody();
  const Eigen::Vector3d o(0, 0, height);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double z = Cast(solids, o, R_WC * ray_C);  // ray_C.z() = 1: t is the depth
      f.depth.at(u, v) = z < 8.0 ? static_cast<uint16_t>(std::lround(z * 1000)) : 0;
    }
  }
  return f;
}

Solid Floor(double x0 = -1, double x1 = 10, double z = 0) { return {{x0, -3, z - 1}, {x1, 3, z}}; }

// Five steps of 0.17 m risers and 0.29 m treads from x = x0, up or down, 1.2 m wide, with a
// landing after.
std::vector<Solid> FiveSteps(double x0, bool up) {
  std::vector<Solid> s;
  if (up) {
    s.push_back(Floor(-1, x0));
    for (int i = 1; i <= 5; ++i) {
      const double x1 = i < 5 ? x0 + i * 0.29 : x0 + 10;
      s.push_back({{x0 + (i - 1) * 0.29, -0.6, -1}, {x1, 0.6, i * 0.17}});
    }
  } else {
    s.push_back(Floor(-1, x0));
    for (int i = 1; i <= 5; ++i) {
      const double x1 = i < 5 ? x0 + i * 0.29 : x0 + 10;
      s.push_back({{x0 + (i - 1) * 0.29, -0.6, -2}, {x1, 0.6, -i * 0.17}});
    }
  }
  return s;
}

// Eight steps up from x = 0.8 m (risers 0.18 m, treads 0.32 m, 1.8 m wide), a landing after.
std::vector<Solid> EightStepsUp() {
  std::vector<Solid> flight{Floor(-1, 0.8)};
  for (int i = 1; i <= 8; ++i) {
    const double x1 = i < 8 ? 0.8 + i * 0.32 : 0.8 + 10;
    flight.push_back({{0.8 + (i - 1) * 0.32, -0.9, -1}, {x1, 0.9, i * 0.18}});
  }
  return flight;
}

// Runs the stages in Process's order up to and including `last` on one frame.
enum class Upto { kClassify, kStairs, kLabels, kObstacles, kDropoffs, kTerrain, kFree };

struct Pipeline {
  StackParams P;
  FrameState s;
  StackMemory memory;
  std::unique_ptr<PlaneSegmenter> planes;
  ObstacleStage obstacles;
  DropoffStage dropoffs;
  TerrainStage terrain;
  std::optional<sensors::ImuSample> imu;

  explicit Pipeline(double height = 0) {
    P.camera.height_m = height;
    planes = MakePlaneSegmenter(P.planes, P.camera);
  }
  const SceneReport& Run(const sensors::RgbdFrame& f, double pitch_deg, bool with_imu, Upto last) {
    SceneReport& r = s.report;
    r = SceneReport{};
    s.frame = &f;
    imu.reset();
    if (with_imu) {
      imu.emplace();
      imu->stamp_ns = f.stamp_ns;
      imu->rpy_rad = Eigen::Vector3d(0, pitch_deg * kDeg, 0);
    }
    s.imu = imu ? &*imu : nullptr;
    DepthToCloud(f.depth, f.intrinsics, P.preprocess, s.cloud);
    r.labels.assign(s.cloud.points_C.size(), 0);
    GravityHint(P.camera, s, memory);
    SegmentPlanes(*planes, s);
    if (!Level(P.camera, s, memory)) return r;
    Classify(P.classify, P.camera, s);
    if (last == Upto::kClassify) return r;
    DetectStairs(P.stairs, P.camera, s, memory);
    if (last == Upto::kStairs) return r;
    ReportRamp(P.ramps, s);
    RecallRampUnderfoot(s, memory);
    FindOtherLevels(P.levels, s, memory);
    AssignLabels(s);
    if (last == Upto::kLabels) return r;
    obstacles.Run(P.obstacles, P.bumps, P.camera, s);
    if (last == Upto::kObstacles) return r;
    dropoffs.Run(P.dropoffs, P.camera, s);
    if (last == Upto::kDropoffs) return r;
    terrain.Run(P.terrain, P.bumps, P.classify, P.camera, s);
    if (last == Upto::kTerrain) return r;
    FindFreeDirections(P.free, s);
    return r;
  }
};

// The angle (deg) between the report's up and the true up of a camera pitched pitch_deg.
double UpErrorDeg(const SceneReport& r, double pitch_deg) {
  const Eigen::Matrix3d R_WC =
      sensors::RotationFromRpy(0, pitch_deg * kDeg, 0) * sensors::OpticalFromBody();
  const Eigen::Vector3d truth = R_WC.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up = r.R_GC.transpose() * Eigen::Vector3d::UnitZ();
  return std::atan2(up.cross(truth).norm(), up.dot(truth)) / kDeg;
}

int PlanesOf(const SceneReport& r, Label l) {
  int n = 0;
  for (const auto& p : r.planes) n += p.cls == l;
  return n;
}

// A cell's fit without trigonometry agrees with the eigen solver: on noisy planar patches
// of many orientations, ranges and spreads; above the planarity bound it stops, at or above
// it; on points along a line (normal undefined) it falls back to the solver.
TEST(StagePlanes, TheCellFitAgreesWithTheEigenSolver) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 1);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d n = Eigen::Vector3d(uni(rng), uni(rng), uni(rng)).normalized();
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    const Eigen::Vector3d centre(uni(rng), uni(rng), 0.5 + 4 * (1 + uni(rng)));
    const double spread = 0.01 + 0.05 * (1 + uni(rng)), sigma = 0.0005 + 0.004 * (1 + uni(rng));
    Sums s;
    for (int k = 0; k < 64; ++k) {
      s.Add(centre + spread * (uni(rng) * u + uni(rng) * v) + sigma * noise(rng) * n);
    }
    const PlaneFit want = Fit(s);
    const PlaneFit got = FitCell(s, std::numeric_limits<double>::infinity());
    EXPECT_NEAR(got.mse, want.mse, 1e-6 * want.mse + 1e-12) << trial;
    EXPECT_NEAR(got.second, want.second, 1e-6 * want.second) << trial;
    EXPECT_GT(std::abs(got.normal.dot(want.normal)), 1 - 1e-9) << trial;
    EXPECT_NEAR(got.d, want.d, 1e-6) << trial;
    // Told the bound is below its error, it stops at the bound or above, below the truth.
    const PlaneFit stopped = FitCell(s, 0.5 * want.mse);
    EXPECT_GE(stopped.mse, 0.5 * want.mse) << trial;
    EXPECT_LE(stopped.mse, want.mse * (1 + 1e-9)) << trial;
  }
  Sums line;
  for (int k = 0; k < 64; ++k) line.Add(Eigen::Vector3d(0.01 * k, 0.2, 2.0));
  const PlaneFit f = FitCell(line, 1.0);
  EXPECT_NEAR(f.normal.norm(), 1, 1e-9);
  EXPECT_NEAR(f.normal.x(), 0, 1e-6);  // any normal across the line
  EXPECT_NEAR(f.mse, 0, 1e-12);
}

TEST(StageLevel, AttitudeAndFloorPlaneGiveTheSameGravity) {
  const auto f = Render({Floor()}, 1.3, 30);
  Pipeline with_imu, without;
  const SceneReport& a = with_imu.Run(f, 30, true, Upto::kClassify);
  ASSERT_TRUE(a.floor_found);
  EXPECT_TRUE(a.tilt_from_imu);
  const Eigen::Matrix3d R_imu = a.R_GC;
  const SceneReport& b = without.Run(f, 30, false, Upto::kClassify);
  ASSERT_TRUE(b.floor_found);
  EXPECT_FALSE(b.tilt_from_imu);
  // Up in C agrees within a fraction of a degree.
  const Eigen::Vector3d up_a = R_imu.transpose().col(2), up_b = b.R_GC.transpose().col(2);
  EXPECT_LT(std::acos(std::min(1.0, up_a.dot(up_b))), 0.3 * kDeg);
  EXPECT_NEAR(b.camera_height_m, 1.3, 0.01);
}

TEST(StageLevel, WithoutAttitudeOrAnUpwardPlaneGravityIsUnknown) {
  // A wall straight ahead and nothing else: no plane faces up.
  const auto f = Render({{{2, -3, -1}, {2.2, 3, 5}}}, 1.3, 0);
  Pipeline p;
  const SceneReport& r = p.Run(f, 0, false, Upto::kClassify);
  EXPECT_FALSE(r.floor_found);
  EXPECT_EQ(r.status.rfind("tilt unknown", 0), 0u) << r.status;
}

// A wheelchair's camera (0.92 m, pitched 49 deg) on level floor for 2 s, then on a 1:18 ramp
// down for 15 s (a 4.4 m ramp at the advisor's 0.4 m/s with a stop), at 30 frames a second.
// The attitude sensor is exact. The ramp under the wheels stays a ramp of its slope to its
// end: the mounting offset learnt on the floor is not left for the ramp's, although the kept
// frames (300, 10 s) hold none of the floor's by then. (Before: from 10 s on the ramp was
// taken for the level, and was a ramp in 269 of the 420 frames.)
TEST(StageLevel, AMountingOffsetLearntOnTheFloorHoldsDownALongRamp) {
  const double slope = 1.0 / 18.3, tilt = std::atan(slope) / kDeg;
  const auto floor = Render({Floor()}, 0.918, 49);
  const auto ramp =
      Render({{{-1, -3, -3}, {10, 3, slope}, -slope}}, 0.918 / std::cos(tilt * kDeg), 49 + tilt);
  Pipeline p(0.918);
  int frame = 0;
  auto run = [&](const sensors::RgbdFrame& f, double pitch) -> const SceneReport& {
    sensors::RgbdFrame g = f;
    g.stamp_ns = static_cast<sensors::TimestampNs>(frame++) * 33'333'333;
    return p.Run(g, pitch, true, Upto::kLabels);
  };
  for (int i = 0; i < 60; ++i) EXPECT_FALSE(run(floor, 49).ramp.found);
  int ramps = 0, frames = 0;
  for (int i = 0; i < 450; ++i) {
    const SceneReport& r = run(ramp, 49 + tilt);
    if (i < 30) continue;
    ++frames;
    if (r.ramp.found && !r.ramp.up && std::abs(r.ramp.slope_deg - tilt) < 0.5) ++ramps;
  }
  EXPECT_EQ(ramps, frames) << "the ramp underfoot, " << tilt << " deg down";
}

// A walk that starts on a 1:10 ramp down a corridor 1.8 m wide (camera 1.3 m above it,
// pitched 25 deg): the first floor underfoot is the ramp, and side walls alone cannot tell
// it from a level floor (the ramp's normal is square to them). Once the wall at the
// corridor's end is in view, the walls' up (across a side wall and the end wall) says the
// floor is not level: within three frames the up is theirs and holds, whether the end wall
// shows from the first frame or after 20 frames of ramp, and whether the attitude sensor
// reads true or 3 deg off. (Before: the ramp was the level, 5.7 deg off, throughout.)
TEST(StageLevel, WallsStandPlumbWhenTheFirstFloorUnderfootIsARamp) {
  const double slope = 0.1, tilt = std::atan(slope) / kDeg, h = 1.3;
  const std::vector<Solid> corridor{{{-1, -0.9, -3}, {12, 0.9, 0.1}, -slope},
                                    {{-1, -1.1, -3}, {12, -0.9, 3}},
                                    {{-1, 0.9, -3}, {12, 1.1, 3}}};
  std::vector<Solid> closed = corridor;
  closed.push_back({{3.5, -1.1, -3}, {3.7, 1.1, 3}});
  const double vertical_h = h / std::cos(tilt * kDeg);
  const auto open_view = Render(corridor, vertical_h, 25),
             end_view = Render(closed, vertical_h, 25);
  for (const int ramp_frames : {0, 20}) {
    for (const double off : {0.0, 3.0}) {
      Pipeline p(h);
      int frame = 0;
      auto run = [&](const sensors::RgbdFrame& f) -> const SceneReport& {
        sensors::RgbdFrame g = f;
        g.stamp_ns = static_cast<sensors::TimestampNs>(frame++) * 33'333'333;
        return p.Run(g, 25 + off, true, Upto::kClassify);
      };
      for (int i = 0; i < ramp_frames; ++i) run(open_view);
      for (int i = 0; i < 30; ++i) {
        const SceneReport& r = run(end_view);
        if (i >= 2) {
          EXPECT_LT(UpErrorDeg(r, 25), 0.5)
              << ramp_frames << " frames of ramp first, " << off << " deg off, frame " << i;
        }
      }
    }
  }
}

// A walk at 1 m/s (10 frames a second) that begins 1.4 m before a 1:12 ramp down a corridor
// 1.8 m wide, the camera 1.3 m up pitched 10 deg: the floor underfoot is out of view, so the
// first floor seen is the ramp, its distance sweeping up to the camera's height as its crest
// nears. Then 3 m of ramp and 11 s on the level floor below, the walls parallel (no end in
// view), the attitude sensor 2 deg off. The floor walked on, its distance staying at the
// height, takes over from the ramp's once it has held twice the ramp's frames. (Before: the
// ramp's was the level, 4.8 deg off, to the end: a rival had to last 30 s.)
TEST(StageLevel, AFirstFloorSweepingIntoTheHeightGivesWayToTheFloorWalkedOn) {
  const double slope = 1.0 / 12, h = 1.3, pitch = 10;
  const double crest = 1.4, foot = crest + 3.0, drop = 3.0 * slope;
  auto ground = [&](double x) { return x < crest ? 0.0 : x < foot ? -(x - crest) * slope : -drop; };
  Pipeline p(h);
  double last_err = 0;
  for (int i = 0; i <= 150; ++i) {
    const double x = 0.1 * i;
    const std::vector<Solid> corridor{{{-1 - x, -0.9, -3}, {crest - x, 0.9, 0}},
                                      {{crest - x, -0.9, -3}, {foot - x, 0.9, 0}, -slope},
                                      {{foot - x, -0.9, -3}, {30 - x, 0.9, -drop}},
                                      {{-1 - x, -1.1, -3}, {30 - x, -0.9, 3}},
                                      {{-1 - x, 0.9, -3}, {30 - x, 1.1, 3}}};
    const SceneReport& r = p.Run(
        Render(corridor, ground(x) + h, pitch, static_cast<sensors::TimestampNs>(i) * 100'000'000),
        pitch + 2, true, Upto::kClassify);
    last_err = UpErrorDeg(r, pitch);
    if (x >= 13.0) {
      EXPECT_LT(last_err, 0.5) << x << " m along";
    }
  }
  EXPECT_LT(last_err, 0.5);
}

// A walk at 1 m/s (10 frames a second) down a corridor 1.8 m wide, the camera 1.1 m up
// pitched 35 deg, the attitude sensor 2 deg off, no wall across the way in view: `run` holds
// each stretch's slope (1:12 down is -1/12) and length. The level recurs (the floors before
// and after a ramp are parallel), a ramp walked first does not: a walk begun on a 1:12 ramp
// down, then 2 m of floor, a 1:14 ramp up and 4 m of floor, takes the floor's up once it is
// walked on again, the last 2.5 m within 0.5 deg (before: the first ramp's, 4.8 deg off, for
// 30 s). A walk begun on the floor, up two 1:12 ramps with a landing between, keeps the floor's
// up on both ramps: they recur too, but no more often than the level.
TEST(StageLevel, ALevelWalkedOnAgainAfterARampTakesOverFromARampWalkedFirst) {
  const double h = 1.1, pitch = 35;
  struct Stretch {
    double slope, length;
  };
  auto walk = [&](const std::vector<Stretch>& run, double check_from, double ramps_from,
                  const char* what) {
    std::vector<Solid> corridor;
    double x = 0, z = 0;
    std::vector<std::pair<double, double>> starts;  // x, z at each stretch's start
    for (const Stretch& st : run) {
      starts.emplace_back(x, z);
      if (st.slope == 0) {
        corridor.push_back({{x, -0.9, z - 3}, {x + st.length, 0.9, z}});
      } else {
        corridor.push_back({{x, -0.9, z - 3}, {x + st.length, 0.9, z}, st.slope});
      }
      x += st.length;
      z += st.slope * st.length;
    }
    corridor.push_back({{-1, -0.9, -6}, {0, 0.9, 0}});
    const double end = x;
    corridor.push_back({{end, -0.9, z - 3}, {end + 30, 0.9, z}});
    corridor.push_back({{-1, -1.1, -6}, {end + 30, -0.9, 6}});
    corridor.push_back({{-1, 0.9, -6}, {end + 30, 1.1, 6}});
    auto ground = [&](double at) {
      for (size_t k = run.size(); k-- > 0;) {
        if (at >= starts[k].first) return starts[k].second + run[k].slope * (at - starts[k].first);
      }
      return 0.0;
    };
    Pipeline p(h);
    int worst_ramp_frame = 0;
    for (int i = 0; 0.1 * i <= end; ++i) {
      const double at = 0.1 * i;
      std::vector<Solid> moved = corridor;
      for (Solid& sd : moved) {
        sd.lo.x() -= at;
        sd.hi.x() -= at;
      }
      // The camera stands upright (the walker's body), its height along the vertical.
      const SceneReport& r = p.Run(
          Render(moved, ground(at) + h, pitch, static_cast<sensors::TimestampNs>(i) * 100'000'000),
          pitch + 2, true, Upto::kClassify);
      const double err = UpErrorDeg(r, pitch);
      if (at >= check_from) {
        EXPECT_LT(err, 0.5) << what << ", " << at << " m along";
      }
      if (at >= ramps_from && err >= 0.5) ++worst_ramp_frame;
    }
    EXPECT_EQ(worst_ramp_frame, 0) << what;
  };
  walk({{-1.0 / 12, 4.0}, {0, 2.0}, {1.0 / 14, 3.0}, {0, 4.0}}, 10.5, 1e9, "begun on a ramp");
  walk({{0, 3.0}, {1.0 / 12, 3.0}, {0, 2.0}, {1.0 / 12, 3.0}, {0, 2.0}}, 1.5, 1.5,
       "begun on the floor");
}

// The attitude sensor reads 10 deg off (a mounting of 4 deg and an accelerometer's offset
// on two axes): the floor underfoot corrects it from the first frames, on either side.
TEST(StageLevel, AnAttitudeSensorTenDegreesOffIsCorrectedByTheFloor) {
  const auto floor = Render({Floor()}, 1.3, 35);
  for (const double off : {-10.0, 10.0}) {
    Pipeline p(1.3);
    for (int i = 0; i < 5; ++i) {
      sensors::RgbdFrame g = floor;
      g.stamp_ns = static_cast<sensors::TimestampNs>(i) * 33'333'333;
      const SceneReport& r = p.Run(g, 35 + off, true, Upto::kClassify);
      EXPECT_LT(UpErrorDeg(r, 35), 0.5) << off << " deg off, frame " << i;
      EXPECT_FALSE(r.ramp.found);
    }
  }
}

// The attitude sensor reads 3 deg off, and no floor underfoot is in view. Stair treads (8
// steps up from 0.8 m, risers 0.18 m, treads 0.32 m) are parallel and a riser apart: level,
// so they set the up from the first frame. A 1:10 ramp from 1.0 m up onto a landing has no
// parallel twin at another height, and is not taken for level: the up stays the sensor's.
// (Without the rule the stairs' up is 3 deg off.)
TEST(StageLevel, ParallelLevelsApartSetTheUpAndARampDoesNot) {
  const std::vector<Solid> flight = EightStepsUp();
  const double rise = 0.18;  // 1:10 over 1.8 m, the floor before it out of view
  const std::vector<Solid> ramp{Floor(-1, 1.0),
                                {{1.0, -0.9, -1}, {2.8, 0.9, 0.0}, rise / 1.8},
                                {{2.8, -0.9, -1}, {10, 0.9, rise}}};
  for (const double off : {-3.0, 3.0}) {
    Pipeline p(1.65);
    const SceneReport& r = p.Run(Render(flight, 1.65, 35), 35 + off, true, Upto::kClassify);
    EXPECT_LT(UpErrorDeg(r, 35), 0.5) << off;
    Pipeline q(1.65);
    const SceneReport& s = q.Run(Render(ramp, 1.65, 35), 35 + off, true, Upto::kClassify);
    EXPECT_NEAR(UpErrorDeg(s, 35), 3.0, 0.2) << off;
  }
}

// The same flight, no floor underfoot in view. In the first frame the attitude sensor reads
// 3 deg off the camera (a jolt of the step on the accelerometer), so that frame's level pair
// measures an offset 3 deg off; every frame after reads true. One frame is no cluster: the
// treads' later frames, vouched for by their pairs too, take over by the third. (Before: the
// first measure stayed for 30 s, the up 3 deg off.)
TEST(StageLevel, AFirstLevelPairOffByAJoltGivesWayToTheNext) {
  const std::vector<Solid> flight = EightStepsUp();
  const auto view = Render(flight, 1.65, 35);
  Pipeline p(1.65);
  for (int i = 0; i < 20; ++i) {
    sensors::RgbdFrame g = view;
    g.stamp_ns = static_cast<sensors::TimestampNs>(i) * 33'333'333;
    const SceneReport& r = p.Run(g, i == 0 ? 38 : 35, true, Upto::kClassify);
    if (i >= 3) {
      EXPECT_LT(UpErrorDeg(r, 35), 0.5) << "frame " << i;
    }
  }
}

// A low camera (0.85 m, pitched 4 deg) at the top of a flight going down: the floor
// underfoot and the treads are out of view; the landing 0.5 m below, from 2.2 m on, is the
// only surface facing up. The ceiling, 2.4 m up, is parallel to it: level, so the pair sets
// the up though the attitude sensor reads 3 deg off. A ceiling sloping 1:10 is not level:
// the up stays the sensor's. (Without the ceiling as a level, the up is 3 deg off.)
TEST(StageLevel, ALandingBelowAndTheCeilingSetTheUpAndASlopedCeilingDoesNot) {
  const Solid upper = Floor(-1, 1.0), landing = Floor(2.2, 12, -0.5);
  const Solid ceiling = {{-1, -3, 2.4}, {12, 3, 3.0}};
  const Solid sloped = {{-1, -3, 0}, {12, 3, 2.2}, 0.1};  // its face: 2.2 m up at x = -1
  for (const double off : {-3.0, 3.0}) {
    Pipeline p(0.85);
    const SceneReport& r =
        p.Run(Render({upper, landing, ceiling}, 0.85, 4), 4 + off, true, Upto::kClassify);
    EXPECT_LT(UpErrorDeg(r, 4), 0.5) << off;
    Pipeline q(0.85);
    const SceneReport& s =
        q.Run(Render({upper, landing, sloped}, 0.85, 4), 4 + off, true, Upto::kClassify);
    EXPECT_NEAR(UpErrorDeg(s, 4), 3.0, 0.2) << off;
  }
}

TEST(StageClassify, AFlatFloorIsOneFloorPlaneAtTheCameraHeight) {
  const auto f = Render({Floor()}, 1.3, 30);
  Pipeline p;
  const SceneReport& r = p.Run(f, 30, true, Upto::kClassify);
  ASSERT_TRUE(r.floor_found);
  EXPECT_FALSE(r.floor_assumed);
  EXPECT_NEAR(r.camera_height_m, 1.3, 0.01);
  EXPECT_EQ(PlanesOf(r, Label::kFloor), 1);
  EXPECT_EQ(PlanesOf(r, Label::kRamp), 0);
  EXPECT_EQ(PlanesOf(r, Label::kWall), 0);
}

TEST(StageClassify, AnExpectedHeightRejectsATableTopAsTheFloor) {
  // A camera 1.3 m up sees a large table top 0.75 m up that hides most of the floor.
  const auto f = Render({Floor(), {{0.3, -2, 0}, {3, 2, 0.75}}}, 1.3, 40);
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 40, true, Upto::kClassify);
  ASSERT_TRUE(r.floor_found);
  EXPECT_NEAR(r.camera_height_m, 1.3, 0.02) << "the table top was taken for the floor";
}

TEST(StageRamps, ACreaseIntoAOneInTwelveRampIsARampGoingUp) {
  const double slope = 1.0 / 12;
  const auto f = Render({Floor(-1, 1.5), {{1.5, -1, -1}, {4.5, 1, 0}, slope}}, 1.3, 25);
  Pipeline p;
  const SceneReport& r = p.Run(f, 25, true, Upto::kLabels);
  ASSERT_TRUE(r.ramp.found);
  EXPECT_TRUE(r.ramp.up);
  EXPECT_NEAR(r.ramp.slope_deg, std::atan(slope) / kDeg, 0.3);
  EXPECT_NEAR(r.ramp.distance_m, 1.5, 0.15);
  EXPECT_FALSE(r.stairs.found);
}

// Adds Kinect v1 depth noise (sigma 1.425e-3 z^2 m) to a frame, from `rng`.
void AddKinectNoise(sensors::RgbdFrame& f, std::mt19937& rng) {
  std::normal_distribution<double> unit(0, 1);
  for (auto& d : f.depth.mm) {
    if (d == 0) continue;
    const double z = d * 1e-3;
    d = static_cast<uint16_t>(std::lround(1000 * (z + 1.425e-3 * z * z * unit(rng))));
  }
}

// A 14 cm kerb seen from a camera at 0.81 m, 2.4-3.6 m ahead: the floor's end and the lower
// floor beyond its shadow fit one plane tilted 9-13 deg, with half its length empty of
// points. That is no ramp. (Without the gap rule: a ramp in 8 of 25 frames.)
TEST(StageRamps, AKerbSeenFromLowIsNoRamp) {
  std::mt19937 rng(5);
  int ramps = 0, frames = 0;
  Pipeline p(0.81);
  for (int i = 0; i < 25; ++i) {
    const double edge = 3.6 - 0.05 * i;
    auto f = Render({Floor(-1, edge), Floor(edge, 12, -0.138)}, 0.81, 37,
                    static_cast<sensors::TimestampNs>(i) * 33'000'000);
    AddKinectNoise(f, rng);
    const SceneReport& r = p.Run(f, 37, true, Upto::kLabels);
    ++frames;
    ramps += r.ramp.found;
  }
  EXPECT_EQ(ramps, 0) << "of " << frames << " frames";
}

// Depth noise correlated over tens of pixels tilts a patch of floor about its middle: 3 m
// ahead, 0.96 m along and 1.5 m across, from 4 cm below the floor to 4 cm above (1:12).
// That is floor, not a ramp (without the rule, a ramp). The same slope rising from the floor
// at its foot, 1.2 m onto a platform 10 cm up, is a ramp.
TEST(StageRamps, AFloorPatchTiltedAboutItsMiddleIsNoRamp) {
  const double slope = 1.0 / 12;
  const std::vector<Solid> patch = {Floor(-1, 3.0),
                                    {{3.0, -3, -1}, {3.96, -0.75, 0}},
                                    {{3.0, 0.75, -1}, {3.96, 3, 0}},
                                    Floor(3.96, 12),
                                    {{3.0, -0.75, -1}, {3.96, 0.75, -0.04}, slope}};
  const std::vector<Solid> ramp = {
      Floor(-1, 3.0), {{3.0, -3, -1}, {4.2, 3, 0}, slope}, Floor(4.2, 12, 0.1)};
  {
    Pipeline p(1.3);
    const SceneReport& r = p.Run(Render(patch, 1.3, 25), 25, true, Upto::kLabels);
    EXPECT_FALSE(r.ramp.found) << r.ramp.slope_deg << " deg at " << r.ramp.distance_m << " m";
  }
  {
    Pipeline p(1.3);
    const SceneReport& r = p.Run(Render(ramp, 1.3, 25), 25, true, Upto::kLabels);
    ASSERT_TRUE(r.ramp.found);
    EXPECT_TRUE(r.ramp.up);
    EXPECT_NEAR(r.ramp.slope_deg, std::atan(slope) / kDeg, 0.5);
    EXPECT_NEAR(r.ramp.distance_m, 3.0, 0.15);
  }
}

// Cells whose side is not a multiple of 4 take the scalar path of the pixel tests and sums
// (the others take the SSE2 one): the same ramp, slope and distance either way.
TEST(StageRamps, TheRampIsTheSameWithCellsOfSixPixelsAsOfEight) {
  const double slope = 1.0 / 12;
  const auto f = Render({Floor(-1, 1.5), {{1.5, -1, -1}, {4.5, 1, 0}, slope}}, 1.3, 25);
  for (int cell : {6, 8}) {
    Pipeline p;
    p.P.planes.cell_px = cell;
    p.planes = MakePlaneSegmenter(p.P.planes, p.P.camera);
    const SceneReport& r = p.Run(f, 25, true, Upto::kLabels);
    ASSERT_TRUE(r.ramp.found) << cell;
    EXPECT_TRUE(r.ramp.up) << cell;
    EXPECT_NEAR(r.ramp.slope_deg, std::atan(slope) / kDeg, 0.3) << cell;
    EXPECT_NEAR(r.ramp.distance_m, 1.5, 0.15) << cell;
    EXPECT_EQ(PlanesOf(r, Label::kFloor), 1) << cell;
  }
}

TEST(StageTerrain, TheRampIsRampCellsWithTheMaskGrownEitherWay) {
  const double slope = 1.0 / 12;
  const auto f = Render({Floor(-1, 1.5), {{1.5, -1, -1}, {4.5, 1, 0}, slope}}, 1.3, 25);
  for (bool in_window : {false, true}) {
    Pipeline p;
    p.P.terrain.mask_in_window = in_window;
    const SceneReport& r = p.Run(f, 25, true, Upto::kTerrain);
    const DrivabilityGrid& g = r.grid;
    int ramp_far = 0, ramp_near = 0, floor_near = 0;
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const double x = g.x0 + (i + 0.5) * g.cell_m, y = g.y0 + (j + 0.5) * g.cell_m;
        if (std::abs(y) > 0.5) continue;
        const Drivability d = g.at(i, j);
        if (x > 2.2 && x < 3.2) ramp_far += d == Drivability::kRamp;
        if (x > 0.8 && x < 1.2) {
          ramp_near += d == Drivability::kRamp;
          floor_near += d == Drivability::kFloor;
        }
      }
    }
    EXPECT_GT(ramp_far, 100) << (in_window ? "in window" : "whole grid") << ": the 1:12 ramp";
    EXPECT_GT(floor_near, 5 * ramp_near) << "the level floor before it";
  }
}

TEST(StageStairs, FiveStepsUpAreFiveStepsUpAtTheirFirstEdge) {
  const auto f = Render(FiveSteps(1.5, true), 1.3, 30);
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 30, true, Upto::kLabels);
  ASSERT_TRUE(r.stairs.found);
  EXPECT_TRUE(r.stairs.up);
  EXPECT_EQ(r.stairs.steps, 5);
  EXPECT_NEAR(r.stairs.riser_m, 0.17, 0.01);
  EXPECT_NEAR(r.stairs.distance_m, 1.5, 0.1);
  EXPECT_NEAR(r.stairs.tread_m, 0.29, 0.04);
  EXPECT_GT(PlanesOf(r, Label::kStairTread), 0);
  EXPECT_GT(PlanesOf(r, Label::kStairRiser), 0);
  EXPECT_TRUE(p.memory.recent_up_riser_m > 0.15) << "stairs going up are remembered";
}

TEST(StageStairs, FiveStepsDownAreStepsDownWhereTheFloorEnds) {
  const auto f = Render(FiveSteps(1.6, false), 1.3, 35);
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 35, true, Upto::kLabels);
  ASSERT_TRUE(r.stairs.found);
  EXPECT_FALSE(r.stairs.up);
  EXPECT_GE(r.stairs.steps, 2);
  EXPECT_NEAR(r.stairs.riser_m, 0.17, 0.015);
  EXPECT_NEAR(r.stairs.distance_m, 1.6, 0.1);
}

// A camera at 1.8 m looking 59 deg down sees the floor to about 2.6 m: of a flight from 2.2 m
// (risers 0.13 m, treads 0.33 m) only the first riser and part of its tread. That is a stair
// going up whose count is not known yet, not an obstacle across the way. A low box as wide,
// with the floor seen behind it, is an obstacle.
TEST(StageStairs, OneStepUpAtTheViewsFarEndIsAStairAndABoxTopIsNot) {
  std::vector<Solid> flight{Floor(-1, 2.2)};
  for (int i = 1; i <= 5; ++i)
    flight.push_back({{2.2 + (i - 1) * 0.33, -0.9, -1}, {2.2 + 10, 0.9, i * 0.13}});
  const auto f = Render(flight, 1.8, 59);
  Pipeline p(1.8);
  const SceneReport& r = p.Run(f, 59, true, Upto::kObstacles);
  ASSERT_TRUE(r.stairs.found);
  EXPECT_TRUE(r.stairs.up);
  EXPECT_EQ(r.stairs.steps, 1);
  EXPECT_FALSE(r.stairs.complete) << "the steps beyond are out of view";
  EXPECT_NEAR(r.stairs.distance_m, 2.2, 0.1);
  EXPECT_NEAR(r.stairs.riser_m, 0.13, 0.02);
  EXPECT_TRUE(r.obstacles.empty()) << r.obstacles[0].distance_m;

  const auto g = Render({Floor(), {{1.8, -0.5, 0}, {2.1, 0.5, 0.13}}}, 1.8, 59);
  Pipeline q(1.8);
  const SceneReport& s = q.Run(g, 59, true, Upto::kObstacles);
  EXPECT_FALSE(s.stairs.found);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_NEAR(s.obstacles[0].distance_m, 1.8, 0.06);
}

// Standing 0.8 m before 8 steps up (risers 0.18 m, treads 0.32 m), camera at 1.65 m looking
// 35 deg down: the floor underfoot is out of view, so it is assumed 1.65 m below, and the
// attitude sensor reads 3.5 deg off (its mounting offset not learnt yet, as no floor is in
// view). Each level's height is then off by 3.5 deg times its distance: the first one by
// 6 cm. They are still stairs going up, at least the 5 levels the view shows, at the first
// edge. (Without the rule that an assumed floor's first level is no measure of the riser:
// no stairs at either offset.)
TEST(StageStairs, StairsUpSeenWithTheFloorOutOfViewAndTheTiltOffAreStairs) {
  const std::vector<Solid> flight = EightStepsUp();
  const auto f = Render(flight, 1.65, 35);
  for (const double off : {-3.5, 3.5}) {
    Pipeline p(1.65);
    p.P.camera.attitude_offset_max_deg = 0;  // the offset stays unknown
    const SceneReport& r = p.Run(f, 35 + off, true, Upto::kObstacles);
    ASSERT_TRUE(r.floor_assumed) << off;
    ASSERT_TRUE(r.stairs.found) << off;
    EXPECT_TRUE(r.stairs.up) << off;
    EXPECT_GE(r.stairs.steps, 5) << off;
    EXPECT_LE(r.stairs.steps, 8) << off;
    EXPECT_NEAR(r.stairs.distance_m, 0.8, 0.25) << off;
    for (const auto& ob : r.obstacles)
      EXPECT_FALSE(ob.width_m > 1.0) << off << ": a tread across the way at " << ob.distance_m;
  }
}

// On a flight going up (risers 0.17 m), the floor underfoot out of view: the view shows the
// fourth tread's last 0.3 m and the landing beyond, whose riser is 2 cm tall (too small to
// fit). With the flight seen going up a moment ago, two wide levels its riser apart are
// more of it, and not an obstacle across the way; without that memory they are no stairs.
TEST(StageStairs, OnAFlightJustSeenGoingUpTwoLevelsItsRiserApartAreStairs) {
  const std::vector<Solid> top{{{0.3, -0.9, 0.49}, {0.62, 0.9, 0.51}},
                               {{0.62, -0.9, 0.66}, {3.0, 0.9, 0.68}}};
  const auto f = Render(top, 1.3, 45, 1'000'000'000);
  for (const bool seen : {false, true}) {
    Pipeline p(1.3);
    if (seen) {
      p.memory.recent_up_riser_m = 0.17;
      p.memory.recent_up_stamp_ns = 500'000'000;  // 0.5 s before
    }
    const SceneReport& r = p.Run(f, 45, true, Upto::kObstacles);
    ASSERT_TRUE(r.floor_assumed);
    if (!seen) {
      EXPECT_FALSE(r.stairs.found);
      continue;
    }
    ASSERT_TRUE(r.stairs.found);
    EXPECT_TRUE(r.stairs.up);
    EXPECT_NEAR(r.stairs.riser_m, 0.17, 0.02);
    for (const auto& ob : r.obstacles)
      EXPECT_FALSE(ob.width_m > 1.0) << "a level across the way at " << ob.distance_m;
  }
}

// Standing 0.4 m before a flight going down, with the view's nearest floor 0.9 m out: the
// floor is out of view, and the edge is nearer than any tread seen.
TEST(StageStairs, StairsDownFromTheirEdgeAreNearerThanTheNearestFloorInView) {
  std::vector<Solid> flight{Floor(-1, 0.4)};
  for (int i = 1; i <= 8; ++i) {
    const double x1 = i < 8 ? 0.4 + i * 0.27 : 0.4 + 10;
    flight.push_back({{0.4 + (i - 1) * 0.27, -1.2, -3}, {x1, 1.2, -i * 0.17}});
  }
  const auto f = Render(flight, 1.65, 36.5);
  Pipeline p(1.65);
  const SceneReport& r = p.Run(f, 36.5, true, Upto::kStairs);
  ASSERT_TRUE(r.floor_assumed);
  ASSERT_TRUE(r.stairs.found);
  EXPECT_FALSE(r.stairs.up);
  EXPECT_LT(r.stairs.distance_m, 0.8);
  EXPECT_GT(r.stairs.distance_m, 0.0);
}

// Walking down a ramp from its crest, with Kinect v1 noise: once the floor behind is out of
// view the ramp's heights fall evenly below the floor assumed, noise piles them into peaks a
// riser apart, and the floor at the ramp's foot is a level below. Those are no stairs going
// down while a plane classed ramp spans them; and the ramp's foot, lower by its slope, is no
// drop-off, also once the ramp left in view is too small to report. (Without the stairs
// rule: 18 frames of stairs in each case; without the ramp underfoot, 22 of drop-off at 1:8.)
TEST(StageStairs, DownARampFromItsCrestIsNoStairsGoingDownAndNoDropOff) {
  struct Case {
    double slope, height, pitch_deg;
  };
  for (const Case& c : {Case{-1.0 / 8, 1.65, 25}, Case{-1.0 / 13, 1.65, 36.5}}) {
    std::mt19937 rng(11);
    Pipeline p(c.height);
    int ramps = 0, stairs = 0, drops = 0, frames = 0;
    for (int i = 0; i < 130; ++i) {
      const double x0 = 3.0 - 0.05 * i;  // the crest, walking at 1.5 m/s to the ramp's foot
      const double feet = c.slope * std::clamp(-x0, 0.0, 3.4);
      const auto ramp = std::vector<Solid>{Floor(-1, x0),
                                           {{x0, -1, -3}, {x0 + 3.4, 1, 0}, c.slope},
                                           Floor(x0 + 3.4, 20, c.slope * 3.4)};
      auto f = Render(ramp, c.height + feet, c.pitch_deg,
                      static_cast<sensors::TimestampNs>(i) * 33'000'000);
      AddKinectNoise(f, rng);
      const SceneReport& r = p.Run(f, c.pitch_deg, true, Upto::kDropoffs);
      ++frames;
      ramps += i < 90 && r.ramp.found && !r.ramp.up;  // till 1.5 m from its foot
      stairs += r.stairs.found;
      drops += r.dropoff.found;
    }
    EXPECT_EQ(stairs, 0) << "slope " << c.slope << ", of " << frames << " frames";
    EXPECT_EQ(drops, 0) << "slope " << c.slope << ", of " << frames << " frames";
    EXPECT_GE(ramps, 81) << "slope " << c.slope << ", of 90 frames";
  }
}

// The same ramp (1:8) with a 0.5 m platform edge 0.6 m past its foot: walking down it, the
// edge within 2.5 m is a drop-off where it is, though the floor one is on is out of view.
// (Without the ramp underfoot: told right here, 0 m.)
TEST(StageDropoffs, APlatformEdgeAfterARampIsADropOffAtItsEdge) {
  std::mt19937 rng(11);
  Pipeline p(1.65);
  const double slope = -1.0 / 8;
  int found = 0, near_truth = 0, frames = 0;
  for (int i = 0; i < 100; ++i) {
    const double x0 = 3.0 - 0.05 * i;
    const double edge = x0 + 3.4 + 0.6;
    const std::vector<Solid> scene{Floor(-1, x0),
                                   {{x0, -1, -3}, {x0 + 3.4, 1, 0}, slope},
                                   Floor(x0 + 3.4, edge, slope * 3.4),
                                   Floor(edge, 20, slope * 3.4 - 0.5)};
    auto f = Render(scene, 1.65 + slope * std::clamp(-x0, 0.0, 3.4), 25,
                    static_cast<sensors::TimestampNs>(i) * 33'000'000);
    AddKinectNoise(f, rng);
    const SceneReport& r = p.Run(f, 25, true, Upto::kDropoffs);
    if (edge > 2.5) continue;  // farther, the ramp in view is all that is told
    ++frames;
    found += r.dropoff.found;
    near_truth += r.dropoff.found && std::abs(r.dropoff.distance_m - edge) < 0.2;
  }
  EXPECT_EQ(found, frames);
  EXPECT_EQ(near_truth, frames);
}

TEST(StageStairs, AFlatFloorHasNoStairs) {
  const auto f = Render({Floor()}, 1.3, 30);
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 30, true, Upto::kLabels);
  EXPECT_FALSE(r.stairs.found);
  EXPECT_EQ(p.memory.recent_up_riser_m, 0);
}

// `n` steps from x = x0 (risers `riser`, treads `tread`, `width` wide), up or down, the floor
// at the other level after the last.
std::vector<Solid> Flight(double x0, int n, double riser, double tread, double width, bool up) {
  std::vector<Solid> s{Floor(-1, x0)};
  for (int i = 1; i <= n; ++i) {
    const double x1 = i < n ? x0 + i * tread : x0 + 20;
    const double z = (up ? 1 : -1) * i * riser;
    s.push_back({{x0 + (i - 1) * tread, -width / 2, up ? -1.0 : z - 3}, {x1, width / 2, z}});
  }
  return s;
}

// A flight up higher than the eye, nearly level in view: 14 steps of 10.6 cm risers and
// 26.5 cm treads, 1.25 m wide, walked towards from 1.5 m to 0.3 m by a camera 1.04 m high
// pitched 2 deg down, Kinect v1 noise, the floor underfoot out of view. Its far steps, at a
// grazing angle, fit as planes tilted 8-16 deg, not as risers; a step a few centimetres off
// the riser summed from the levels seen puts the band of one riser and the band above it on
// one face. Counted by its risers within the 4 m the stack looks, the count is exact in
// most frames, and never off by more than one. (Without the rules: short by 2-6 steps.)
TEST(StageStairs, AFlightUpPastTheEyeIsCountedByItsRisersAsFarAsTheStackLooks) {
  std::mt19937 rng(3);
  Pipeline p(1.04);
  int frames = 0, exact = 0;
  for (int i = 0; i <= 12; ++i) {
    const double x0 = 1.5 - 0.1 * i;
    auto f = Render(Flight(x0, 14, 0.106, 0.265, 1.25, true), 1.04, 2,
                    static_cast<sensors::TimestampNs>(i) * 100'000'000);
    AddKinectNoise(f, rng);
    const SceneReport& r = p.Run(f, 2, true, Upto::kStairs);
    int truth = 0;  // risers whose face lies within 4 m (one straddling it may count)
    while (truth < 14 && x0 + truth * 0.265 < 4.0) ++truth;
    ++frames;
    ASSERT_TRUE(r.stairs.found) << x0;
    EXPECT_TRUE(r.stairs.up) << x0;
    EXPECT_LE(r.stairs.steps, truth + 1) << x0;
    EXPECT_GE(r.stairs.steps, truth - 1) << x0;
    EXPECT_NEAR(r.stairs.riser_m, 0.106, 0.015) << x0;
    exact += r.stairs.steps == truth;
  }
  EXPECT_GE(exact, frames * 3 / 4) << "of " << frames;
}

// Standing before a flight going down with the floor out of view (camera 0.9 m high pitched
// 16.6 deg: the nearest floor in view is 1.1 m out), 0.25-0.35 m from its edge: 13 steps of
// 10.9 cm and 27.7 cm treads. The first level seen lies some risers below the floor
// assumed; the flight's own spacing says how many are hidden, and its treads how far the
// edge is. (Without the rules: every other level, a 22 cm riser, 7 steps, 1.1 m off.)
TEST(StageStairs, StairsDownFromTheirEdgeAreCountedInTheirOwnRisersAndTreads) {
  std::mt19937 rng(4);
  for (const double edge : {0.25, 0.3, 0.35}) {
    auto f = Render(Flight(edge, 13, 0.109, 0.277, 2.75, false), 0.9, 16.6);
    AddKinectNoise(f, rng);
    Pipeline p(0.9);
    const SceneReport& r = p.Run(f, 16.6, true, Upto::kStairs);
    ASSERT_TRUE(r.floor_assumed) << edge;
    ASSERT_TRUE(r.stairs.found) << edge;
    EXPECT_FALSE(r.stairs.up) << edge;
    EXPECT_NEAR(r.stairs.riser_m, 0.109, 0.015) << edge;
    // The levels whose treads lie within 4 m: 13 (the lower floor's 14th beyond).
    EXPECT_GE(r.stairs.steps, 12) << edge;
    EXPECT_LE(r.stairs.steps, 13) << edge;
    EXPECT_NEAR(r.stairs.distance_m, edge, 0.2) << edge;
  }
}

// Two steps up (13.6 cm, 35 cm treads), a 1.5 m landing, then five steps up (16.7 cm,
// 27.5 cm): from 1.2-1.6 m before the first, a camera 1.54 m high pitched 32 deg sees the
// landing and the second flight's first steps. The flight ahead is two steps, whole; the
// levels past the landing are the next flight's. (Without the rule: 3-5 steps, not whole.)
TEST(StageStairs, TwoStepsToALandingAreTwoStepsWholeThoughAFlightGoesOnPastIt) {
  std::mt19937 rng(5);
  for (const double x0 : {1.2, 1.4, 1.6}) {
    const double second = x0 + 0.7 + 1.5;
    std::vector<Solid> scene{Floor(-1, x0),
                             {{x0, -1.1, -1}, {x0 + 0.35, 1.1, 0.136}},
                             {{x0 + 0.35, -1.1, -1}, {second, 1.1, 0.272}}};
    for (int i = 1; i <= 5; ++i) {
      const double a = second + (i - 1) * 0.275;
      scene.push_back({{a, -1.1, -1}, {i < 5 ? a + 0.275 : a + 10, 1.1, 0.272 + i * 0.167}});
    }
    auto f = Render(scene, 1.54, 32);
    AddKinectNoise(f, rng);
    Pipeline p(1.54);
    const SceneReport& r = p.Run(f, 32, true, Upto::kStairs);
    ASSERT_TRUE(r.stairs.found) << x0;
    EXPECT_TRUE(r.stairs.up) << x0;
    EXPECT_EQ(r.stairs.steps, 2) << x0;
    EXPECT_TRUE(r.stairs.complete) << x0;
    EXPECT_NEAR(r.stairs.distance_m, x0, 0.1) << x0;
  }
}

TEST(StageObstacles, ABoxOnTheFloorIsAnObstacleWhereItStands) {
  const auto f = Render({Floor(), {{2.0, 0.1, 0}, {2.4, 0.5, 0.3}}}, 1.3, 30);
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 30, true, Upto::kObstacles);
  ASSERT_EQ(r.obstacles.size(), 1u);
  const ObstacleReport& o = r.obstacles[0];
  EXPECT_NEAR(o.distance_m, 2.0, 0.06);
  EXPECT_NEAR(o.height_m, 0.3, 0.03);
  EXPECT_GT(o.bearing_rad, 0) << "the box is on the left";
  EXPECT_TRUE(r.bumps.empty());
  long obstacle_px = 0;
  for (uint8_t l : r.labels) obstacle_px += l == static_cast<uint8_t>(Label::kObstacle);
  EXPECT_GT(obstacle_px, 100);
  // The obstacle paper's pass-through (0.5-1.4 m ahead) leaves the box at 2 m out.
  Pipeline near(1.3);
  near.P.obstacles.pass_near_m = 0.5;
  near.P.obstacles.pass_far_m = 1.4;
  EXPECT_TRUE(near.Run(f, 30, true, Upto::kObstacles).obstacles.empty());
  near.P.obstacles.pass_far_m = 2.2;
  EXPECT_EQ(near.Run(f, 30, true, Upto::kObstacles).obstacles.size(), 1u) << "its front face";
}

// Seen from the foot of a flight (camera 1.3 m up, pitched 30 deg), a landing 0.5 m up at
// 2-2.3 m and a 1:12 ramp rising on from it to 6 m: the ramp's plane, too high above the
// floor to be a ramp one can step onto here, is ground one can walk, no obstacle; a box on
// it is one. (Before: its surface was an obstacle across the way, 2.3-4 m ahead.)
TEST(StageObstacles, ARampBeyondALandingIsNoObstacleAndABoxOnItIsOne) {
  const double slope = 1.0 / 12;
  const std::vector<Solid> scene = {Floor(-1, 2.0),
                                    {{2.0, -3, -1}, {2.3, 3, 0.5}},
                                    {{2.3, -3, -1}, {6.0, 3, 0.5}, slope},
                                    {{6.0, -3, -1}, {12, 3, 0.5 + 3.7 * slope}}};
  const double at = 3.0, base = 0.5 + (at - 2.3) * slope;
  for (const bool noisy : {false, true}) {
    for (const bool box : {false, true}) {
      std::vector<Solid> s = scene;
      if (box) s.push_back({{at, -0.2, base - 0.1}, {at + 0.3, 0.2, base + 0.3}});
      sensors::RgbdFrame f = Render(s, 1.3, 30);
      std::mt19937 rng(7);
      if (noisy) AddKinectNoise(f, rng);
      Pipeline p(1.3);
      const SceneReport& r = p.Run(f, 30, true, Upto::kObstacles);
      int on_ramp = 0, on_box = 0;
      for (const ObstacleReport& o : r.obstacles) {
        if (o.min_G.x() < 2.25) continue;  // the landing's face is another matter
        const bool in_box = o.min_G.x() > at - 0.1 && o.max_G.x() < at + 0.45 &&
                            o.min_G.y() > -0.3 && o.max_G.y() < 0.3;
        (in_box ? on_box : on_ramp) += 1;
      }
      const char* what = box ? "with the box" : "without a box";
      EXPECT_EQ(on_ramp, 0) << what << (noisy ? ", noisy" : "");
      if (box) {
        EXPECT_GE(on_box, 1) << (noisy ? "noisy" : "");
      }
    }
  }
}

// A doorway 0.9 m wide in a wall 15 cm thick across the way, 3 m ahead: its jambs (the
// wall's faces across its thickness) are the wall's, not obstacles. A 50 cm box against the
// side wall 2 m ahead, narrower than a wall, is still an obstacle.
TEST(StageObstacles, ADoorwaysJambsAreTheWallsAndABoxAgainstAWallIsAnObstacle) {
  const std::vector<Solid> scene = {Floor(-1, 12),
                                    {{3.0, 0.45, 0}, {3.15, 3, 2.5}},
                                    {{3.0, -3, 0}, {3.15, -0.45, 2.5}},
                                    {{3.0, -0.45, 2.0}, {3.15, 0.45, 2.5}},
                                    {{-1, 1.2, 0}, {3.0, 1.4, 2.5}},
                                    {{-1, -1.4, 0}, {3.0, -1.2, 2.5}},
                                    {{1.8, 0.8, 0}, {2.2, 1.2, 0.5}}};
  for (double pitch : {25.0, 40.0}) {
    Pipeline p(1.3);
    const SceneReport& r = p.Run(Render(scene, 1.3, pitch), pitch, true, Upto::kObstacles);
    int jambs = 0, box = 0;
    for (const auto& o : r.obstacles) {
      if (o.max_G.x() > 2.9 && std::abs(o.center_G.y()) < 0.7) ++jambs;
      if (o.min_G.x() > 1.6 && o.max_G.x() < 2.4 && o.center_G.y() > 0.6) ++box;
    }
    EXPECT_EQ(jambs, 0) << "at pitch " << pitch;
    EXPECT_EQ(box, 1) << "at pitch " << pitch;
  }
}

// Things flush on a side wall, less than 10 cm deep (a skirting, a pipe, the strip of the
// wall its plane left out), are the wall's; a box 30 cm deep against the same wall is an
// obstacle.
TEST(StageObstacles, AThinThingFlushOnAWallIsTheWallsAndADeeperOneIsAnObstacle) {
  const Solid wall = {{-1, -1.0, 0}, {8, -0.8, 2.5}};
  for (const double depth : {0.08, 0.3}) {
    const std::vector<Solid> scene = {Floor(), wall, {{2.0, -0.8, 0}, {2.3, -0.8 + depth, 0.4}}};
    Pipeline p(1.3);
    const SceneReport& r = p.Run(Render(scene, 1.3, 30), 30, true, Upto::kObstacles);
    int on_wall = 0;
    for (const auto& o : r.obstacles)
      on_wall += o.max_G.x() > 1.9 && o.min_G.x() < 2.6 && o.center_G.y() < -0.4;
    EXPECT_EQ(on_wall, depth < 0.1 ? 0 : 1) << depth << " m deep";
  }
}

// A Kinect v1 leaves its eight rightmost columns without depth. A side wall's piece beside
// the way, seen up to that band (a junction's corner, 0.6 m of wall in view), reaches the
// view's side: it is a wall, not an object beside the way.
TEST(StageClassify, ASideWallReachingTheSensorsDeadBandIsAWall) {
  const std::vector<Solid> scene = {Floor(), {{-1, -0.9, 0}, {1.2, -0.7, 2.5}}};
  for (const bool band : {false, true}) {
    auto f = Render(scene, 1.3, 45);
    if (band) {
      for (int v = 0; v < f.depth.height; ++v)
        for (int u = f.depth.width - 8; u < f.depth.width; ++u) f.depth.at(u, v) = 0;
    }
    Pipeline p(1.3);
    const SceneReport& r = p.Run(f, 45, true, Upto::kObstacles);
    EXPECT_GE(PlanesOf(r, Label::kWall), 1) << (band ? "with" : "without") << " the band";
    EXPECT_TRUE(r.obstacles.empty()) << (band ? "with" : "without") << " the band";
  }
}

// Facing the end of a corridor 1.3 m ahead, the camera level at 1.78 m: the floor is out
// of view, and the side walls rise from below the view's bottom. They are walls, not two
// obstacles as tall as the view; so is every piece of the end wall.
TEST(StageClassify, SideWallsRisingFromBelowTheViewAreWalls) {
  const std::vector<Solid> scene = {Floor(-1, 12),
                                    {{-1, 0.6, 0}, {1.35, 0.8, 2.6}},
                                    {{-1, -0.8, 0}, {1.35, -0.6, 2.6}},
                                    {{1.35, -0.8, 0}, {1.5, 0.8, 2.6}}};
  Pipeline p(1.78);
  const SceneReport& r = p.Run(Render(scene, 1.78, 3), 3, true, Upto::kObstacles);
  ASSERT_TRUE(r.floor_assumed);
  // The three walls, and the end wall's fragments in its corners are its own.
  EXPECT_GE(PlanesOf(r, Label::kWall), 3);
  for (const auto& pl : r.planes) EXPECT_EQ(pl.cls, Label::kWall) << pl.pixels << " px";
  EXPECT_TRUE(r.obstacles.empty());
}

// A table in a corridor 2.4 m wide, 1.35 m long along the way and right of its middle: its
// two legs on a side, seen along it, lie in one vertical plane 1.35 m long, standing on the
// floor with its top in view, 0.7 m high. That is the table's, not a wall beside it that
// leaves no room to pass: the walls are the corridor's two, and the table is one obstacle
// within its extent. Raised to 2.6 m, out of the view's top, the same face is a wall.
TEST(StageClassify, AFaceStandingOnTheFloorWithItsTopInViewBelowAWallsHeightIsAnObjects) {
  auto table = [](double x0, double x1, double y0, double y1, double h) {
    std::vector<Solid> t = {Floor(),
                            {{-1, 1.2, 0}, {8, 1.3, 2.6}},
                            {{-1, -1.3, 0}, {8, -1.2, 2.6}},
                            {{x0, y0, h - 0.04}, {x1, y1, h}}};
    for (const double x : {x0, x1 - 0.05})
      for (const double y : {y0, y1 - 0.05}) t.push_back({{x, y, 0}, {x + 0.05, y + 0.05, h}});
    return t;
  };
  const auto f = Render(table(2.0, 3.35, -0.5, 0.12, 0.74), 1.65, 36);
  Pipeline p(1.65);
  const SceneReport& r = p.Run(f, 36, true, Upto::kObstacles);
  int walls = 0;
  for (const auto& pl : r.planes) {
    if (pl.cls != Label::kWall) continue;
    ++walls;
    EXPECT_GT(std::abs(pl.centroid_G.y()), 1.1) << "a wall at y " << pl.centroid_G.y();
  }
  EXPECT_EQ(walls, 2);
  ASSERT_FALSE(r.obstacles.empty());
  const auto& ob = r.obstacles[0];
  EXPECT_NEAR(ob.distance_m, 2.0, 0.1);
  EXPECT_GT(ob.min_G.y(), -0.6);
  EXPECT_LT(ob.max_G.y(), 0.2);
  EXPECT_NEAR(ob.height_m, 0.74, 0.05);
  // A plane 2.6 m high along the way, right of it, rising out of the view: a wall.
  const auto g = Render({Floor(), {{2.0, -0.5, 0}, {3.35, -0.45, 2.6}}}, 1.65, 36);
  Pipeline q(1.65);
  const SceneReport& w = q.Run(g, 36, true, Upto::kObstacles);
  EXPECT_GE(PlanesOf(w, Label::kWall), 1);
  EXPECT_TRUE(w.obstacles.empty());
}

// A corridor's end 3 m ahead, between its side walls, in two pieces 3 cm apart in depth with
// a band 10 cm high without depth between them at 0.8 m (as noise cuts a far wall): the
// lower piece has its top in view, 0.8 m high, but the wall goes on above it. Both are
// wall, and nothing is an obstacle.
TEST(StageClassify, AWallsLowerPieceWithTheWallAboveItIsAWall) {
  const double height = 1.3, pitch = 20;
  auto f = Render({Floor(),
                   {{-1, 0.9, 0}, {3.0, 1.0, 2.6}},
                   {{-1, -1.0, 0}, {3.0, -0.9, 2.6}},
                   {{2.97, -1.0, 0}, {3.1, 1.0, 0.8}},
                   {{3.0, -1.0, 0.8}, {3.1, 1.0, 2.6}}},
                  height, pitch);
  const sensors::Intrinsics& k = f.intrinsics;
  const Eigen::Matrix3d R_WC =
      sensors::RotationFromRpy(0, pitch * kDeg, 0) * sensors::OpticalFromBody();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      uint16_t& d = f.depth.at(u, v);
      const Eigen::Vector3d p =
          Eigen::Vector3d(0, 0, height) +
          R_WC * (Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0) * d / 1000.0);
      if (d > 0 && p.x() > 2.95 && p.z() > 0.8 && p.z() < 0.9) d = 0;
    }
  }
  Pipeline p(height);
  const SceneReport& r = p.Run(f, pitch, true, Upto::kObstacles);
  int end_pieces = 0;
  for (const auto& pl : r.planes)
    end_pieces += pl.cls == Label::kWall && std::abs(pl.normal_G.x()) > 0.9;
  EXPECT_EQ(end_pieces, 2);
  EXPECT_TRUE(r.obstacles.empty());
}

TEST(StageObstacles, TheRoomSeenBesideAnObstacleEndsAtTheViewsEdge) {
  // A box left of the way, 2 m ahead: the view reaches farther beyond it on the right.
  const auto f = Render({Floor(), {{2.0, 0.1, 0}, {2.4, 0.5, 0.3}}}, 1.3, 30);
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 30, true, Upto::kObstacles);
  ASSERT_EQ(r.obstacles.size(), 1u);
  // Kinect v1 sees about 1.1 m either side of its axis at 2 m.
  EXPECT_GT(r.obstacles[0].seen_left_m, 0.3);
  EXPECT_LT(r.obstacles[0].seen_left_m, 0.9);
  EXPECT_NEAR(r.obstacles[0].seen_right_m - r.obstacles[0].seen_left_m, 0.6, 0.15);
  // A long low box (a bench) running out of the view on the left: no room is seen there.
  const auto g = Render({Floor(), {{2.0, 0.3, 0}, {2.3, 3.0, 0.5}}}, 1.3, 30);
  Pipeline q(1.3);
  const SceneReport& s = q.Run(g, 30, true, Upto::kObstacles);
  ASSERT_FALSE(s.obstacles.empty());
  EXPECT_EQ(s.obstacles[0].seen_left_m, 0.0);
  EXPECT_GT(s.obstacles[0].seen_right_m, 0.8);
}

TEST(StageObstacles, ATwoCentimetreCableIsABumpNeverAnObstacle) {
  const auto f = Render({Floor(), {{1.6, -1.5, 0}, {1.62, 1.5, 0.02}}}, 1.3, 30);
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 30, true, Upto::kTerrain);
  EXPECT_TRUE(r.obstacles.empty());
  ASSERT_FALSE(r.bumps.empty());
  EXPECT_NEAR(r.bumps[0].distance_m, 1.6, 0.1);
  EXPECT_LT(r.bumps[0].height_m, 0.05);
}

// Depth noise correlated over many cells (a stereo sensor's smoothed disparity: the floor
// undulates by 1-2 cm over 10-20 cm) is the floor's noise, measured as such: no bumps. On a
// floor without it, the 2 cm cable above is one.
TEST(StageObstacles, NoiseCorrelatedOverManyCellsIsNoBump) {
  auto f = Render({Floor()}, 1.3, 30);
  for (int v = 0; v < f.depth.height; ++v) {
    for (int u = 0; u < f.depth.width; ++u) {
      uint16_t& d = f.depth.at(u, v);
      if (d == 0) continue;
      const double w = 0.012 * d * std::sin(2 * M_PI * u / 48.0) * std::sin(2 * M_PI * v / 36.0);
      d = static_cast<uint16_t>(std::lround(d + w));
    }
  }
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 30, true, Upto::kTerrain);
  for (const auto& b : r.bumps)
    EXPECT_GT(b.distance_m, 3.0) << "a bump " << b.distance_m << " m ahead, " << b.height_m
                                 << " m high";
}

// A stereo sensor's floor: depth noise of 0.42 z^2 % (a RealSense D435 at 3 m: 3.8 cm), half
// of it shared by 6 x 6 pixel patches. Its cells' heights make bump-sized gradients over the
// whole floor: that is no bump, nor is it an obstacle. A lone bump of a few voxels or cells
// in a frame may pass (the guide tells one seen 5 reports running). (With the fixed gradient
// threshold alone: 7 bumps within 3 m in the 10 frames, most 2-3 m wide.)
TEST(StageObstacles, AStereoSensorsNoisyFloorIsNoBumpAndNoObstacle) {
  std::mt19937 rng(11);
  std::normal_distribution<double> unit(0, 1);
  int frames = 0, bumps = 0, obstacles = 0;
  Pipeline p(1.37);
  for (int i = 0; i < 10; ++i) {
    auto f = Render({Floor()}, 1.37, 35, static_cast<sensors::TimestampNs>(i) * 33'000'000);
    const int pw = (f.depth.width + 5) / 6;
    std::vector<double> patch(static_cast<size_t>(pw) * ((f.depth.height + 5) / 6));
    for (double& n : patch) n = unit(rng);
    for (int v = 0; v < f.depth.height; ++v) {
      for (int u = 0; u < f.depth.width; ++u) {
        uint16_t& d = f.depth.at(u, v);
        if (d == 0) continue;
        const double z = d * 1e-3, sigma = 0.0042 * z * z;
        const double n = 0.7 * patch[static_cast<size_t>(v / 6) * pw + u / 6] + 0.7 * unit(rng);
        d = static_cast<uint16_t>(std::lround(1000 * (z + sigma * n)));
      }
    }
    const SceneReport& r = p.Run(f, 35, true, Upto::kTerrain);
    ASSERT_TRUE(r.floor_found);
    ++frames;
    for (const auto& b : r.bumps) bumps += b.distance_m < 3.0;
    for (const auto& o : r.obstacles) obstacles += o.distance_m < 3.0;
  }
  EXPECT_LE(bumps, 2) << "bumps within 3 m in " << frames << " frames";
  EXPECT_EQ(obstacles, 0) << "obstacles within 3 m in " << frames << " frames";
}

// A floor ending above lower ground is a drop-off at its edge: a platform 60 cm above the
// ground; a kerb, whose foot 12 cm lower is floor too (at another level) but one steps down
// to it, onto level ground; an edge 2.3 m ahead over ground out of the sensor's reach, where
// more floor would be seen well in range, of unseen depth.
TEST(StageDropoffs, AFloorEndingAboveLowerGroundIsADropOffAtItsEdge) {
  struct Case {
    const char* what;
    double edge, lower_z, pitch_deg, drop, drop_tol;
    bool level_below;
  };
  for (const Case& c : {Case{"platform", 2.0, -0.6, 35, 0.6, 0.05, true},
                        Case{"kerb", 2.2, -0.12, 35, 0.12, 0.03, true},
                        Case{"out of reach", 2.3, -4.0, 20, 0.0, 0.0, false}}) {
    const auto f = Render({Floor(-1, c.edge), Floor(c.edge, 10, c.lower_z)}, 1.3, c.pitch_deg);
    Pipeline p(1.3);
    const SceneReport& r = p.Run(f, c.pitch_deg, true, Upto::kDropoffs);
    ASSERT_TRUE(r.dropoff.found) << c.what;
    EXPECT_NEAR(r.dropoff.distance_m, c.edge, 0.1) << c.what;
    EXPECT_NEAR(r.dropoff.drop_m, c.drop, c.drop_tol) << c.what;
    EXPECT_EQ(r.dropoff.level_below, c.level_below) << c.what;
    EXPECT_TRUE(r.obstacles.empty()) << c.what;
  }
}

TEST(StageDropoffs, AFlatFloorHasNoDropOff) {
  const auto f = Render({Floor()}, 1.3, 35);
  Pipeline p(1.3);
  EXPECT_FALSE(p.Run(f, 35, true, Upto::kDropoffs).dropoff.found);
}

TEST(StageTerrainAndFree, AWallAcrossTheWayBlocksAheadOnly) {
  // A box wall 1.2 m ahead, 0.8 m wide, straight ahead: left and right stay free.
  const auto f = Render({Floor(), {{1.2, -0.4, 0}, {1.4, 0.4, 1.0}}}, 1.3, 30);
  Pipeline p(1.3);
  const SceneReport& r = p.Run(f, 30, true, Upto::kFree);
  ASSERT_FALSE(r.grid.cells.empty());
  int obstacle_cells = 0, floor_cells = 0;
  for (Drivability c : r.grid.cells) {
    obstacle_cells += c == Drivability::kObstacle;
    floor_cells += c == Drivability::kFloor;
  }
  EXPECT_GT(obstacle_cells, 10);
  EXPECT_GT(floor_cells, 500);
  EXPECT_FALSE(r.free.ahead);
  EXPECT_NEAR(r.free.ahead_m, 1.2, 0.1);
  EXPECT_TRUE(r.free.left);
  EXPECT_TRUE(r.free.right);
}

TEST(StackParamsFile, EverySectionLoadsAndAnUnknownKeyNamesItsLineAndField) {
  const std::string path = ::testing::TempDir() + "/wayfind_params.yaml";
  {
    std::ofstream o(path);
    o << "planes:\n  method: ransac\n  ransac_iterations: 50\nstairs:\n  riser_max_m: 0.2\n"
         "terrain:\n  mask_cells: 9\ncamera:\n  height_m: 1.1\n";
  }
  const StackParams p = LoadStackParams(path);
  EXPECT_EQ(p.planes.method, PlaneMethod::kRansac);
  EXPECT_EQ(p.planes.ransac_iterations, 50);
  EXPECT_DOUBLE_EQ(p.stairs.riser_max_m, 0.2);
  EXPECT_EQ(p.terrain.mask_cells, 9);
  EXPECT_DOUBLE_EQ(p.camera.height_m, 1.1);
  {
    std::ofstream o(path);
    o << "stairs:\n  riser_max_m: 0.2\n  riser_maximum: 0.3\n";
  }
  try {
    LoadStackParams(path);
    FAIL() << "an unknown key was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":3: field 'stairs.riser_maximum': unknown key"),
              std::string::npos)
        << e.what();
  }
  {
    std::ofstream o(path);
    o << "obstacles:\n  voxel_m: fast\n";
  }
  EXPECT_THROW(LoadStackParams(path), std::runtime_error);
  {
    std::ofstream o(path);
    o << "terrain:\n  mask_cells: 100\n";
  }
  try {
    LoadStackParams(path);
    FAIL() << "an invalid value was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("terrain: mask_cells"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

TEST(StackParamsValidate, EveryStageRejectsNonsense) {
  StackParams p;
  EXPECT_EQ(p.Validate(), "");
  auto bad = [](auto mutate) {
    StackParams q;
    mutate(q);
    return q.Validate();
  };
  EXPECT_NE(bad([](StackParams& q) { q.planes.cell_px = 1; }), "");
  EXPECT_NE(bad([](StackParams& q) { q.classify.ramp_max_deg = 1; }), "");
  EXPECT_NE(bad([](StackParams& q) { q.stairs.riser_min_m = 0.3; }), "");
  EXPECT_NE(bad([](StackParams& q) { q.obstacles.voxel_m = std::nan(""); }), "");
  EXPECT_NE(bad([](StackParams& q) { q.dropoffs.min_points = 0; }), "");
  EXPECT_NE(bad([](StackParams& q) { q.terrain.cell_m = 0.001; }), "");
  EXPECT_NE(bad([](StackParams& q) { q.free.safety_distance_m = -1; }), "");
  EXPECT_NE(bad([](StackParams& q) { q.smoothness.r2_m = 0.01; }), "");
  EXPECT_NE(bad([](StackParams& q) { q.color_floor.canny_high = 1; }), "");
  EXPECT_NE(bad([](StackParams& q) { q.camera.height_m = -1; }), "");
  EXPECT_EQ(bad([](StackParams& q) { q.levels.min_extent_m = -1; }).rfind("levels:", 0), 0u);
}

TEST(StackTimes, EveryStageIsTimedAndNamed) {
  const auto f = Render({Floor(), {{2.0, 0.1, 0}, {2.4, 0.5, 0.3}}}, 1.3, 30);
  Stack st;
  sensors::ImuSample imu;
  imu.rpy_rad = Eigen::Vector3d(0, 30 * kDeg, 0);
  const SceneReport& r = st.Process(f, imu);
  ASSERT_TRUE(r.valid) << r.status;
  const auto e = r.times.Entries();
  ASSERT_GE(e.size(), 15u);
  EXPECT_STREQ(e.front().name, "preprocess");
  EXPECT_STREQ(e.back().name, "total");
  double sum = 0;
  for (const auto& x : e) {
    EXPECT_GE(x.ms, 0) << x.name;
    if (std::string(x.name) != "total" && std::string(x.name) != "normals") sum += x.ms;
  }
  EXPECT_LE(sum, r.times.total_ms + 1e-6);
  EXPECT_GT(r.times.obstacles_ms, 0);
  EXPECT_GT(r.times.ramps_ms + r.times.dropoffs_ms + r.times.free_ms, 0);
}

}  // namespace
}  // namespace wayfind::stack::internal
