#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sim_test_util.h"
#include "wayfind/sim/camera.h"
#include "wayfind/sim/noise.h"
#include "wayfind/sim/renderer.h"

namespace wayfind::sim {
namespace {

class NoiseTest : public ::testing::Test {
 protected:
  Renderer renderer_;
};

TEST(NoiseModel, NguyenValuesMatchReference) {
  // reference.md: 1.9 mm at 1 m, 6.1 mm at 2 m, 14 mm at 3 m, 25.8 mm at 4 m.
  EXPECT_NEAR(NguyenAxialSigma(1, 0), 0.0019, 0.0001);
  EXPECT_NEAR(NguyenAxialSigma(2, 0), 0.0061, 0.0001);
  EXPECT_NEAR(NguyenAxialSigma(3, 0), 0.0140, 0.0002);
  EXPECT_NEAR(NguyenAxialSigma(4, 0), 0.0258, 0.0001);
  EXPECT_GT(NguyenAxialSigma(2, 1.45), 2 * NguyenAxialSigma(2, 0));  // grazing grows
}

TEST_F(NoiseTest, FrontoParallelWallStdMatchesSigmaAndShowsDisparitySteps) {
  const auto k = sensors::Intrinsics::KinectV1();
  KinectV1Params p = KinectV1Params::Analytic();
  p.max_range_m = 8.0;
  for (double dist : {1.0, 2.0, 3.0, 4.0}) {
    renderer_.Upload(testing::WallAt(dist));
    RenderedView view;
    RenderRequest req;
    req.normals = true;
    renderer_.Render(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), k, req, view);
    CleanDepth in{&k, &view.depth_m, &view.normal_C};
    std::mt19937_64 rng(7);
    constexpr int kFrames = 120, kPatch = 40;
    std::vector<double> sum(kPatch * kPatch, 0), sum2(kPatch * kPatch, 0);
    std::vector<int> count(kPatch * kPatch, 0);
    std::set<uint16_t> distinct;
    sensors::DepthImage out;
    for (int f = 0; f < kFrames; ++f) {
      ApplyKinectV1(in, p, rng, out);
      for (int j = 0; j < kPatch; ++j) {
        for (int i = 0; i < kPatch; ++i) {
          const uint16_t mm = out.at(300 + i, 220 + j);
          if (!mm) continue;
          const int q = j * kPatch + i;
          sum[q] += mm * 1e-3;
          sum2[q] += mm * 1e-3 * mm * 1e-3;
          ++count[q];
          distinct.insert(mm);
        }
      }
    }
    double var = 0;
    int pixels = 0;
    for (int q = 0; q < kPatch * kPatch; ++q) {
      ASSERT_GT(count[q], kFrames * 9 / 10) << "dropouts on a plain wall at " << dist;
      const double m = sum[q] / count[q];
      var += (sum2[q] / count[q] - m * m) * count[q] / (count[q] - 1);
      ++pixels;
    }
    const double sigma = std::sqrt(var / pixels);
    const double model = NguyenAxialSigma(dist, 0);
    EXPECT_NEAR(sigma / model, 1.0, 0.10) << "at " << dist << " m: " << sigma << " vs " << model;
    // Every reading is a whole number of 1/8-px disparities (to the mm rounding), and
    // neighbouring readings are one disparity step apart.
    const double fb = k.fx * p.baseline_m;
    for (uint16_t mm : distinct) {
      const double d8 = fb / (mm * 1e-3) * 8;
      EXPECT_NEAR(d8, std::round(d8), 0.03 + 8 * fb * 0.0005 / (mm * 1e-3 * mm * 1e-3)) << mm;
    }
    if (dist >= 2.0) {
      std::vector<uint16_t> v(distinct.begin(), distinct.end());
      double min_gap = 1e9;
      for (size_t i = 1; i < v.size(); ++i) min_gap = std::min<double>(min_gap, v[i] - v[i - 1]);
      const double step_mm = DisparityStep(dist, k.fx, p) * 1000;
      EXPECT_GT(min_gap, 0.7 * step_mm * 0.85) << "at " << dist << " m";
    }
  }
}

TEST_F(NoiseTest, ProjectorShadowFallsOnTheLeftOfABoxBeforeAWall) {
  renderer_.Upload(testing::SceneFromYaml(
      "elements:\n  - type: wall\n    position: [3.05, -10, -2]\n    yaw_deg: 90\n    length: 20\n"
      "    height: 10\n  - type: box\n    position: [1.6, 0, -0.3]\n    size: [0.2, 0.4, 0.6]\n"));
  CameraConfig cfg;  // Kinect v1 with shadow
  cfg.kinect1 = KinectV1Params::Analytic();
  cfg.kinect1.axial_noise = false;
  cfg.kinect1.lateral_sigma_px = 0.0;
  SimCamera cam(renderer_, cfg, 3);
  sensors::RgbdFrame frame;
  cam.Capture(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), 0, frame);
  const auto& k = cfg.intrinsics;
  const int v = static_cast<int>(k.cy);
  // The box spans y in [-0.2, 0.2] at x = 1.5: u from cx - fx 0.2 / 1.5 to cx + fx 0.2 / 1.5.
  const int left = static_cast<int>(k.cx - k.fx * 0.2 / 1.5),
            right = static_cast<int>(k.cx + k.fx * 0.2 / 1.5);
  int left_holes = 0, right_holes = 0;
  for (int u = left - 25; u < left - 1; ++u) left_holes += frame.depth.at(u, v) == 0;
  for (int u = right + 2; u < right + 26; ++u) right_holes += frame.depth.at(u, v) == 0;
  // Expected width: f b (1/1.5 - 1/3) = about 15 px.
  const double expect = k.fx * 0.075 * (1 / 1.5 - 1 / 3.0);
  EXPECT_NEAR(left_holes, expect, 3.0);
  EXPECT_LE(right_holes, 1);
  EXPECT_GT(frame.depth.at(static_cast<int>(k.cx), v), 0);  // the box itself is seen
}

TEST_F(NoiseTest, NoReadingsBeyondTheMaximumRange) {
  renderer_.Upload(testing::WallAt(5.0));
  CameraConfig cfg;
  cfg.kinect1 = KinectV1Params::Analytic();  // 0.5-4.5 m, every reading kept
  SimCamera cam(renderer_, cfg, 1);
  sensors::RgbdFrame frame;
  cam.Capture(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), 0, frame);
  for (auto mm : frame.depth.mm) ASSERT_EQ(mm, 0);
  cfg.kinect1.max_range_m = 8.0;
  SimCamera far(renderer_, cfg, 1);
  far.Capture(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), 0, frame);
  size_t valid = 0;
  for (auto mm : frame.depth.mm) valid += mm > 0;
  EXPECT_GT(valid, frame.depth.mm.size() * 9 / 10);
  // And in a long corridor, nothing reads beyond 4.5 m with that range; the measured default
  // reads on, thinning, to 9 m.
  renderer_.Upload(scenes::LoadScene(scenes::ResolveScene("corridor")));
  cfg.kinect1.max_range_m = 4.5;
  SimCamera def(renderer_, cfg, 2);
  def.Capture(CameraPoseFromBody({0.5, 0, 1.3}, 0, 0.1, 0), 0, frame);
  for (auto mm : frame.depth.mm) ASSERT_LE(mm, 4500);
  SimCamera real(renderer_, CameraConfig{}, 2);
  real.Capture(CameraPoseFromBody({0.5, 0, 1.3}, 0, 0.1, 0), 0, frame);
  uint16_t farthest = 0;
  for (auto mm : frame.depth.mm) farthest = std::max(farthest, mm);
  EXPECT_GT(farthest, 5000);
  EXPECT_LE(farthest, 9000);
}

TEST_F(NoiseTest, GrazingAnglesGiveNoReading) {
  renderer_.Upload(testing::SceneFromYaml(
      "elements:\n  - type: floor\n    position: [10, 0, 0]\n    size: [20, 20, 0]\n"));
  CameraConfig cfg;
  SimCamera cam(renderer_, cfg, 1);
  sensors::RgbdFrame frame;
  // Camera 0.3 m above the floor looking level: the floor beyond ~1.7 m is seen beyond 80 deg.
  cam.Capture(CameraPoseFromBody({0, 0, 0.3}, 0, 0, 0), 0, frame);
  const auto& k = cfg.intrinsics;
  for (int v = static_cast<int>(k.cy) + 1; v < k.height; ++v) {
    const double z = 0.3 * k.fy / (v - k.cy);  // analytic floor depth at row v
    const double angle = std::atan2(z, 0.3) * 180 / M_PI;
    if (angle > 81) {
      EXPECT_EQ(frame.depth.at(320, v), 0) << v;
    }
  }
}

TEST_F(NoiseTest, OneSeedGivesIdenticalBytesAndAnotherDiffers) {
  renderer_.Upload(scenes::LoadScene(scenes::ResolveScene("stairs_down")));
  const auto X = CameraPoseFromBody({1.0, 0, 1.3}, 0, 0.35, 0);
  for (auto kind : {NoiseKind::kKinectV1, NoiseKind::kKinectV2}) {
    CameraConfig cfg;
    cfg.noise = kind;
    sensors::RgbdFrame a, b, c;
    SimCamera ca(renderer_, cfg, 11), cb(renderer_, cfg, 11), cc(renderer_, cfg, 12);
    ca.Capture(X, 0, a);
    cb.Capture(X, 0, b);
    cc.Capture(X, 0, c);
    EXPECT_EQ(a.depth.mm, b.depth.mm);
    EXPECT_EQ(a.color.rgb, b.color.rgb);
    EXPECT_NE(a.depth.mm, c.depth.mm);
  }
}

TEST_F(NoiseTest, KinectV2HasFlyingPixelsAtEdgesAndSmallAxialNoise) {
  renderer_.Upload(testing::SceneFromYaml(
      "elements:\n  - type: wall\n    position: [3.05, -10, -2]\n    yaw_deg: 90\n    length: 20\n"
      "    height: 10\n  - type: box\n    position: [1.6, 0, -0.3]\n    size: [0.2, 0.4, 0.6]\n"));
  CameraConfig cfg;
  cfg.intrinsics = sensors::Intrinsics::KinectV2();
  cfg.noise = NoiseKind::kKinectV2;
  SimCamera cam(renderer_, cfg, 5);
  sensors::RgbdFrame frame;
  cam.Capture(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), 0, frame);
  int flying = 0;
  for (size_t i = 0; i < frame.depth.mm.size(); ++i) {
    const double z = frame.depth.mm[i] * 1e-3;
    if (z > 1.55 && z < 2.95) ++flying;  // between the box face (1.5 m) and the wall (3 m)
  }
  EXPECT_GT(flying, 20);
  // Axial noise on the wall, away from the edges: millimetres, below Kinect v1 at 3 m.
  double s = 0, s2 = 0;
  int n = 0;
  for (int v = 20; v < 60; ++v) {
    for (int u = 20; u < 60; ++u) {
      const double z = frame.depth.at(u, v) * 1e-3;
      if (z <= 0) continue;
      s += z;
      s2 += z * z;
      ++n;
    }
  }
  ASSERT_GT(n, 1000);
  const double sd = std::sqrt(s2 / n - (s / n) * (s / n));
  EXPECT_LT(sd, NguyenAxialSigma(3.0, 0.3) / 2);
}

}  // namespace
}  // namespace wayfind::sim
