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

}  // namespace
}  // namespace wayfind::apps::eval
