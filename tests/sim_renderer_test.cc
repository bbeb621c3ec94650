#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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

TEST_F(RendererTest, NormalsWithoutLabelsStillCarryTheIncidence) {
  // The incidence travels in the label attachment: asking for normals alone must read it too.
  renderer_.Upload(testing::WallAt(2.0));
  const auto k = sensors::Intrinsics::KinectV1();
  RenderedView view;
  renderer_.Render(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), k, {false, false, true}, view);
  ASSERT_EQ(view.cos_incidence.size(), 640u * 480u);
  EXPECT_TRUE(view.cls.empty());
  // Centre pixel looks straight at the wall; a corner pixel's ray is about 34 deg off.
  EXPECT_NEAR(view.cos_incidence[240 * 640 + 320], 1.0, 2.0 / 255);
  const double rx = (0 - k.cx) / k.fx, ry = (0 - k.cy) / k.fy;
  EXPECT_NEAR(view.cos_incidence[0], 1.0 / std::sqrt(1 + rx * rx + ry * ry), 2.0 / 255);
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

TEST_F(RendererTest, ADistortedLensPutsEachRayWhereTheLensDoes) {
  // The tilted wall again, through a barrel lens: pixel (u, v) holds the depth along its
  // undistorted ray (within the nearest-sample step), not along the pinhole ray.
  renderer_.Upload(testing::WallAt(2.5));
  sensors::Intrinsics k = sensors::Intrinsics::KinectV1();
  k.k1 = -0.28;
  k.k2 = 0.09;
  k.p1 = 0.0012;
  k.p2 = -0.0008;
  const Eigen::Isometry3d X_WC = CameraPoseFromBody({0, 0.3, 1.0}, 0.1, 0.5, 0.3);
  RenderedView view;
  renderer_.Render(X_WC, k, {}, view);
  ASSERT_EQ(view.depth_m.size(), 640u * 480u);
  ASSERT_EQ(view.cls.size(), 640u * 480u);
  auto depth_along = [&](const Eigen::Vector2d& r) {
    const Eigen::Vector3d d_W = X_WC.rotation() * Eigen::Vector3d(r.x(), r.y(), 1.0);
    const double t = (2.5 - X_WC.translation().x()) / d_W.x();
    const double hit_z = X_WC.translation().z() + t * d_W.z();
    return t > 0 && hit_z > -9 && hit_z < 29 ? t : -1.0;
  };
  int checked = 0;
  double worst_rel = 0, pinhole_worst_rel = 0;
  for (int v = 0; v < k.height; v += 3) {
    for (int u = 0; u < k.width; u += 3) {
      const double t = depth_along(k.PixelRay(u, v));
      if (t <= 0) continue;
      const double z = view.depth_m[v * k.width + u];
      worst_rel = std::max(worst_rel, std::abs(z - t) / t);
      const double tp = depth_along({(u - k.cx) / k.fx, (v - k.cy) / k.fy});
      if (tp > 0) pinhole_worst_rel = std::max(pinhole_worst_rel, std::abs(z - tp) / tp);
      ++checked;
    }
  }
  EXPECT_GT(checked, 640 * 480 / 9 / 2);
  EXPECT_LT(worst_rel, 0.01) << "one canvas pixel on the tilted wall";
  EXPECT_GT(pinhole_worst_rel, 0.05) << "the lens must move the corners";
  EXPECT_EQ(view.cls[240 * 640 + 320], static_cast<uint8_t>(SurfaceClass::kWall));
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

TEST_F(RendererTest, ALightCastsAShadowAndShinesOnAGlossyFloor) {
  // A light 2.5 m over (2, 0); a thin 1.5 m pillar at x = 3 shadows the floor behind it along
  // +x. Floor point (3.6, 0) is in its shadow (the ray to the light passes x = 3 at 0.94 m);
  // (3.6, 0.8) is not (that ray passes the pillar 0.5 m to its side). The camera, 0.8 m to
  // the left, sees both past the pillar.
  const char* yaml =
      "elements:\n  - type: floor\n    position: [5, 0, 0]\n    size: [12, 6, 0]\n"
      "    color: [0.6, 0.6, 0.6]\n    gloss: %s\n"
      "  - type: box\n    position: [3, 0, 0]\n    size: [0.1, 0.1, 1.5]\n"
      "lights:\n  - position: [2, 0, 2.5]\n";
  char buf[512];
  std::snprintf(buf, sizeof buf, yaml, "0");
  renderer_.Upload(testing::SceneFromYaml(buf));
  const auto k = sensors::Intrinsics::KinectV1();
  RenderedView view;
  auto grey = [&](const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& p_W) {
    renderer_.Render(X_WC, k, {true, true, false}, view);
    const Eigen::Vector3d p = X_WC.inverse() * p_W;
    const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
    const int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
    EXPECT_TRUE(p.z() > 0 && u >= 0 && v >= 0 && u < k.width && v < k.height) << p_W.transpose();
    if (!(p.z() > 0 && u >= 0 && v >= 0 && u < k.width && v < k.height)) return 0.0;
    const size_t i = static_cast<size_t>(v) * k.width + u;
    EXPECT_EQ(view.cls[i], static_cast<uint8_t>(scenes::SurfaceClass::kFloor)) << p_W.transpose();
    return (view.rgb[3 * i] + view.rgb[3 * i + 1] + view.rgb[3 * i + 2]) / 3.0;
  };
  const Eigen::Isometry3d side = CameraPoseFromBody({0, 0.8, 1.5}, 0, 0.35, 0);
  const double shadow = grey(side, {3.6, 0, 0}), lit = grey(side, {3.6, 0.8, 0});
  EXPECT_LT(shadow, 0.6 * lit) << "shadow " << shadow << " lit " << lit;
  // Matte, the floor is lit evenly; polished, the light's reflection brightens it where the
  // mirror angle sends the light to the camera (1.5 / (1.5 + 2.5) of the way to the light).
  const Eigen::Isometry3d down = CameraPoseFromBody({0, 0, 1.5}, 0, 1.05, 0);
  const Eigen::Vector3d mirror(2 * 1.5 / (1.5 + 2.5), 0, 0);
  const double matte = grey(down, mirror);
  std::snprintf(buf, sizeof buf, yaml, "0.9");
  renderer_.Upload(testing::SceneFromYaml(buf));
  EXPECT_GT(grey(down, mirror), matte + 30) << "no reflection of the light";
  EXPECT_LT(grey(side, {3.6, 0, 0}), 0.6 * grey(side, {3.6, 0.8, 0})) << "the shadow stays";
}

TEST_F(RendererTest, WhatMovesCastsAShadowWhereItIsNow) {
  // The pillar of the test above as a moving body (a person is one): its shadow falls on the
  // floor behind it, and moves with it.
  renderer_.Upload(testing::SceneFromYaml(
      "elements:\n  - type: floor\n    position: [5, 0, 0]\n    size: [12, 6, 0]\n"
      "    color: [0.6, 0.6, 0.6]\nlights:\n  - position: [2, 0, 2.5]\n"));
  auto pillar = [](double y) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "elements:\n  - type: box\n    position: [3, %.2f, 0]\n"
                  "    size: [0.1, 0.1, 1.5]\n",
                  y);
    return testing::SceneFromYaml(buf);
  };
  const auto k = sensors::Intrinsics::KinectV1();
  RenderedView view;
  const Eigen::Isometry3d side = CameraPoseFromBody({0, 0.8, 1.5}, 0, 0.35, 0);
  auto grey = [&](const Eigen::Vector3d& p_W) {
    renderer_.Render(side, k, {true, true, false}, view);
    const Eigen::Vector3d p = side.inverse() * p_W;
    const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
    const int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
    const size_t i = static_cast<size_t>(v) * k.width + u;
    EXPECT_EQ(view.cls[i], static_cast<uint8_t>(scenes::SurfaceClass::kFloor)) << p_W.transpose();
    return (view.rgb[3 * i] + view.rgb[3 * i + 1] + view.rgb[3 * i + 2]) / 3.0;
  };
  const double bare = grey({3.6, 0, 0});
  const scenes::Scene here = pillar(0.0);
  renderer_.SetMoving(here.triangles, here.materials);
  EXPECT_LT(grey({3.6, 0, 0}), 0.6 * bare) << "no shadow behind the moving pillar";
  const scenes::Scene there = pillar(-0.8);
  renderer_.SetMoving(there.triangles, there.materials);
  EXPECT_NEAR(grey({3.6, 0, 0}), bare, 2.0) << "the shadow stayed where the pillar was";
  // Its shadow now on the ray from the light through (3, -0.8): at x = 3.6, y = -1.28.
  EXPECT_LT(grey({3.6, -1.28, 0}), 0.6 * grey({3.6, 1.28, 0})) << "nor did it move with it";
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
