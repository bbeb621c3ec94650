// The measures of `wayfind eval` (apps/eval.h) on hand-made truth and reports.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "eval.h"
#include "wayfind/sensors/frames.h"

namespace wayfind::apps::eval {
namespace {

// A camera 0.8 m above the floor at the origin of W, looking along +x, level: G is W moved
// down to the camera.
struct Level {
  sensors::RgbdFrame frame;
  scenes::SceneTruth truth;
  FrameTruth f;
  Level() {
    frame.intrinsics = sensors::Intrinsics::KinectV1();
    f.frame = &frame;
    f.truth = &truth;
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.linear() = sensors::OpticalFromBody();
    X_WC.translation() = Eigen::Vector3d(0, 0, 0.8);
    f.SetPose(X_WC);
  }
};

stack::ObstacleReport Report(const Eigen::Vector3d& lo_G, const Eigen::Vector3d& hi_G) {
  stack::ObstacleReport o;
  o.min_G = lo_G;
  o.max_G = hi_G;
  o.center_G = (lo_G + hi_G) / 2;
  o.distance_m = lo_G.x();
  return o;
}

// A table 1.2 m by 0.8 m, 2 m ahead: a report of one of its legs, 0.6 m from its centre, is
// a true report; one 0.5 m beside its top's edge is not.
TEST(EvalObstacles, AReportOfATablesLegIsTrue) {
  Level L;
  scenes::ObstacleTruth table;
  table.kind = "box";
  table.center_W = Eigen::Vector3d(2.0, 0, 0.375);
  table.size_m = Eigen::Vector3d(1.2, 0.8, 0.75);
  table.height_m = 0.75;
  L.truth.obstacles.push_back(table);
  stack::SceneReport r;
  r.obstacles.push_back(Report({1.42, 0.34, -0.8}, {1.46, 0.38, -0.05}));  // the near left leg
  Totals T;
  AddObjects(L.f, r, T, nullptr);
  EXPECT_EQ(T.obstacles_precision.total, 1);
  EXPECT_EQ(T.obstacles_precision.hit, 1);
  EXPECT_EQ(T.obstacles_recall.total, 1);
  EXPECT_EQ(T.obstacles_recall.hit, 1);
  r.obstacles.push_back(Report({1.9, -1.0, -0.8}, {2.0, -0.9, 0.0}));  // 0.5 m beside it
  Totals U;
  AddObjects(L.f, r, U, nullptr);
  EXPECT_EQ(U.obstacles_precision.total, 2);
  EXPECT_EQ(U.obstacles_precision.hit, 1);
}

// A camera 1.3 m high pitched 30 deg down looks along +x at 4 steps going down (17 cm
// risers, 30 cm treads) from x = 2 m; a second flight going down from the same floor begins
// at x = 6 m, out of view. Depth and labels are cast from the level surfaces (risers left
// empty), as the simulator's would be.
struct TwoFlights {
  sensors::RgbdFrame frame;
  sensors::ColorImage labels;
  scenes::SceneTruth truth;
  FrameTruth f;
  TwoFlights() {
    frame.intrinsics = sensors::Intrinsics::KinectV1();
    const sensors::Intrinsics& k = frame.intrinsics;
    frame.depth.Resize(k.width, k.height);
    labels.Resize(k.width, k.height);
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.linear() =
        Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix() *
        sensors::OpticalFromBody();
    X_WC.translation() = Eigen::Vector3d(0, 0, 1.3);
    for (int v = 0; v < k.height; ++v) {
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3d d_W =
            X_WC.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
        if (d_W.z() >= 0) continue;
        for (int lvl = 0; lvl <= 4; ++lvl) {
          const double t = (-0.17 * lvl - 1.3) / d_W.z(), x = t * d_W.x();
          const double x0 = lvl == 0 ? -1e9 : 2.0 + 0.3 * (lvl - 1);
          const double x1 = lvl == 0 ? 2.0 : lvl == 4 ? 5.0 : 2.0 + 0.3 * lvl;
          if (x < x0 || x >= x1 || std::abs(t * d_W.y()) > 0.6) continue;
          const size_t i = static_cast<size_t>(v) * k.width + u;
          frame.depth.mm[i] = static_cast<uint16_t>(std::lround(t * 1000));
          labels.rgb[3 * i] = (lvl == 0 || lvl == 4) ? 1 : 5;  // floor, tread
          break;
        }
      }
    }
    for (double x : {2.0, 6.0}) {
      truth.stairs.push_back({.steps = 4,
                              .riser_m = 0.17,
                              .tread_m = 0.3,
                              .width_m = 1.2,
                              .up = false,
                              .first_edge_W = Eigen::Vector3d(x, 0, 0),
                              .direction_W = Eigen::Vector3d::UnitX()});
    }
    f.frame = &frame;
    f.labels = &labels;
    f.truth = &truth;
    f.SetPose(X_WC);
  }
};

// The near flight's treads and lower floor lie a riser apart below the far flight's top too,
// but off its footprint: the far flight is not in view, and the report is judged against
// the near one only.
TEST(EvalStairs, AFlightsStepsInViewAreItsOwn) {
  TwoFlights F;
  stack::SceneReport r;
  r.stairs.found = true;
  r.stairs.up = false;
  r.stairs.steps = 4;
  r.stairs.distance_m = 2.0;
  Totals T;
  AddStairs(F.f, r, T, nullptr);
  EXPECT_EQ(T.stairs_detect.total, 1);
  EXPECT_EQ(T.stairs_detect.hit, 1);
  EXPECT_EQ(T.stairs_count_visible.total, 1);
  EXPECT_EQ(T.stairs_count_visible.hit, 1) << "4 steps in view, 4 reported";
  EXPECT_EQ(T.stairs_direction.hit, 1);
  r.stairs.steps = 3;
  Totals U;
  AddStairs(F.f, r, U, nullptr);
  EXPECT_EQ(U.stairs_count_visible.hit, 0);
}

// Stairs reported where none is near (no stair within 4 m ahead, no stair pixel in view)
// are false stairs; where a flight lies ahead in view they are not judged so.
TEST(EvalStairs, StairsReportedWithNoneNearAreFalseStairs) {
  Level L;
  sensors::ColorImage labels;
  labels.Resize(L.frame.intrinsics.width, L.frame.intrinsics.height);
  L.frame.depth.Resize(L.frame.intrinsics.width, L.frame.intrinsics.height);
  L.f.labels = &labels;
  stack::SceneReport r;
  Totals T;
  AddStairs(L.f, r, T, nullptr);
  EXPECT_EQ(T.stairs_false.total, 1);
  EXPECT_EQ(T.stairs_false.hit, 0);
  r.stairs.found = true;
  r.stairs.steps = 3;
  AddStairs(L.f, r, T, nullptr);
  EXPECT_EQ(T.stairs_false.total, 2);
  EXPECT_EQ(T.stairs_false.hit, 1);
  TwoFlights F;
  Totals U;
  AddStairs(F.f, r, U, nullptr);
  EXPECT_EQ(U.stairs_false.total, 0) << "a flight 2 m ahead";
}

}  // namespace
}  // namespace wayfind::apps::eval
