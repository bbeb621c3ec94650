#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.h"
#include "wayfind/sim/renderer.h"

namespace wayfind::sim {
namespace {

using scenes::SurfaceClass;

class RendererTest : public ::testing::Test {
 protected:
  Renderer renderer_;
};

TEST_F(RendererTest, DepthOfAFrontoParallelPlaneIsAnalyticWithinOneMillimetre) {
  renderer_.Upload(testing::WallAt(1.95));
  const auto k = sensors::Intrinsics::KinectV1();
  RenderedView view;
  renderer_.Render(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), k, {}, view);
  ASSERT_EQ(view.depth_m.size(), 640u * 480u);
  double worst = 0;
  for (float z : view.depth_m) worst = std::max(worst, std::abs(z - 1.95));
  EXPECT_LT(worst, 1e-3);
}

TEST_F(RendererTest, DepthOfATiltedViewIsTheZCoordinateNotTheRange) {
  renderer_.Upload(testing::WallAt(2.5));
  const auto k = sensors::Intrinsics::KinectV2();
  const Eigen::Isometry3d X_WC = CameraPoseFromBody({0, 0.3, 1.0}, 0.1, 0.5, 0.3);
  RenderedView view;
  renderer_.Render(X_WC, k, {}, view);
  int checked = 0;
  double worst = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d r_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d d_W = X_WC.rotation() * r_C;
      const double t = (2.5 - X_WC.translation().x()) / d_W.x();  // z in C, since r_C.z = 1
      const double hit_z = X_WC.translation().z() + t * d_W.z();
      if (t <= 0 || hit_z < -9 || hit_z > 29) continue;
      worst = std::max(worst, std::abs(view.depth_m[v * k.width + u] - t));
      ++checked;
    }
  }
  EXPECT_GT(checked, k.width * k.height / 2);
  EXPECT_LT(worst, 1e-3);
}

TEST_F(RendererTest, BoxSilhouetteLandsOnItsProjectedPixels) {
  renderer_.Upload(testing::SceneFromYaml(
      "elements:\n  - type: box\n    position: [3, 0, 0]\n    size: [0.5, 0.6, 0.8]\n"));
  const auto k = sensors::Intrinsics::KinectV1();
  RenderedView view;
  renderer_.Render(CameraPoseFromBody({0, 0, 0.4}, 0, 0, 0), k, {}, view);
  // Front face x = 2.75, y in [-0.3, 0.3], z in [0, 0.8]; C: X = -y, Y = -(z - 0.4), Z = x.
  const double u0 = k.cx + k.fx * (-0.3) / 2.75, u1 = k.cx + k.fx * 0.3 / 2.75;
  const double v0 = k.cy + k.fy * (-0.4) / 2.75, v1 = k.cy + k.fy * 0.4 / 2.75;
  int wrong = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const bool inside = u > u0 + 1 && u < u1 - 1 && v > v0 + 1 && v < v1 - 1;
      const bool outside = u < u0 - 1 || u > u1 + 1 || v < v0 - 1 || v > v1 + 1;
      const auto c = static_cast<SurfaceClass>(view.cls[v * k.width + u]);
      if (inside &&
          (c != SurfaceClass::kObstacle || std::abs(view.depth_m[v * k.width + u] - 2.75) > 1e-3))
        ++wrong;
      if (outside && c != SurfaceClass::kBackground) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(view.instance[static_cast<int>(k.cy) * k.width + static_cast<int>(k.cx)], 0);
}

TEST_F(RendererTest, TreadAndRiserLabelsAreExactOnARenderedStair) {
  const scenes::Scene s = testing::SceneFromYaml(
      "elements:\n  - type: stairs\n    position: [2, 0, 0]\n    count: 5\n    riser: 0.17\n"
      "    tread: 0.29\n    width: 1.2\n    direction: up\n");
  renderer_.Upload(s);
  const auto k = sensors::Intrinsics::KinectV1();
  const Eigen::Isometry3d X_WC = CameraPoseFromBody({0, 0, 1.3}, 0, 20 * M_PI / 180, 0);
  RenderedView view;
  RenderRequest req;
  req.normals = true;
  renderer_.Render(X_WC, k, req, view);
  int treads = 0, risers = 0, bad = 0;
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const int i = v * k.width + u;
      const auto c = static_cast<SurfaceClass>(view.cls[i]);
      if (c != SurfaceClass::kStairTread && c != SurfaceClass::kStairRiser) continue;
      const double z = view.depth_m[i];
      const Eigen::Vector3d p_W =
          X_WC * Eigen::Vector3d((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      if (c == SurfaceClass::kStairTread) {
        ++treads;
        const double level = p_W.z() / 0.17;
        if (std::abs(level - std::round(level)) * 0.17 > 2e-3 || std::round(level) < 1) ++bad;
      } else {
        ++risers;
        const double step = (p_W.x() - 2.0) / 0.29;
        if (std::abs(step - std::round(step)) * 0.29 > 2e-3) ++bad;
      }
    }
  }
  EXPECT_GT(treads, 1000);
  EXPECT_GT(risers, 1000);
  EXPECT_EQ(bad, 0);
}

TEST_F(RendererTest, SameInputsGiveIdenticalPixels) {
  renderer_.Upload(scenes::LoadScene(scenes::ResolveScene("tour")));
  const auto k = sensors::Intrinsics::KinectV1();
  RenderedView a, b;
  const auto X = CameraPoseFromBody({0.5, 0, 1.3}, 0, 0.35, 0);
  renderer_.Render(X, k, {}, a);
  renderer_.Render(CameraPoseFromBody({3, 0, 1.3}, 0, 0.35, 0), k, {}, b);
  renderer_.Render(X, k, {}, b);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.cls, b.cls);
}

TEST_F(RendererTest, BadIntrinsicsAreRejected) {
  renderer_.Upload(testing::WallAt(2));
  sensors::Intrinsics k;
  k.width = 0;
  RenderedView view;
  EXPECT_THROW(renderer_.Render(Eigen::Isometry3d::Identity(), k, {}, view), std::invalid_argument);
}

}  // namespace
}  // namespace wayfind::sim
