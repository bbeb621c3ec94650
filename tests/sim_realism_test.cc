// The sensor models against the statistics of real frames (issue figures measured on
// ../shared/data/real by plane-fit residuals in 32 px patches, and on edges and floors), each
// measured here by sensors::MeasureDepthStats on rendered frames, the same function
// `wayfind noise-stats` runs on a real frame. Ranges are the real frames' spread widened by
// the sampling spread of a few rendered frames (stated per assertion).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "sim_test_util.h"
#include "wayfind/sensors/depth_stats.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sim/camera.h"
#include "wayfind/sim/imu.h"
#include "wayfind/sim/noise.h"
#include "wayfind/sim/renderer.h"

namespace wayfind::sim {
namespace {

constexpr double kDeg = M_PI / 180;

// Three poles before a wall 3 m away, on a floor: 6 long vertical edges, three on each side.
const char* kPoles =
    "elements:\n"
    "  - {type: floor, position: [5, 0, 0], size: [20, 20, 0]}\n"
    "  - {type: wall, position: [3.05, -10, 0], yaw_deg: 90, length: 20, height: 4}\n"
    "  - {type: box, position: [1.6, 0.5, 0], size: [0.2, 0.2, 2.0]}\n"
    "  - {type: box, position: [1.8, 0, 0], size: [0.2, 0.15, 2.0]}\n"
    "  - {type: box, position: [2.0, -0.5, 0], size: [0.2, 0.2, 2.0]}\n";
// A hall: floor to 22 m, the far wall beyond any reading.
const char* kHall =
    "elements:\n"
    "  - {type: floor, position: [10, 0, 0], size: [24, 16, 0]}\n"
    "  - {type: wall, position: [12, -8, 0], yaw_deg: 90, length: 16, height: 3}\n";

class Realism : public ::testing::Test {
 protected:
  // Mean statistics over `frames` captures (seeds 1..frames) at body pose (x, y, z, pitch).
  sensors::DepthStats Measure(const char* scene, const CameraConfig& cfg, double z, double pitch,
                              int frames = 3) {
    renderer_.Upload(testing::SceneFromYaml(scene));
    sensors::DepthStats mean;
    double gaps_w = 0, chains_w = 0;
    for (int f = 1; f <= frames; ++f) {
      SimCamera cam(renderer_, cfg, f);
      sensors::RgbdFrame frame;
      cam.Capture(CameraPoseFromBody({0, 0, z}, 0, pitch * kDeg, 0), 0, frame);
      sensors::DepthStatsOptions o;
      o.baseline_m =
          cfg.noise == NoiseKind::kRealSense ? cfg.realsense.baseline_m : cfg.kinect1.baseline_m;
      const sensors::DepthStats s = sensors::MeasureDepthStats(frame.depth, cfg.intrinsics, o);
      mean.corr_x += s.corr_x / frames;
      mean.corr_y += s.corr_y / frames;
      mean.share_8x8 += s.share_8x8 / frames;
      mean.beyond_4_5m += s.beyond_4_5m / frames;
      mean.max_depth_m = std::max(mean.max_depth_m, s.max_depth_m);
      for (int i = 0; i < 5; ++i) {
        mean.floor_valid[i] += s.floor_valid[i] * s.floor_pixels[i];
        mean.floor_pixels[i] += s.floor_pixels[i];
      }
      mean.dead_left_px = s.dead_left_px;
      mean.dead_right_px = s.dead_right_px;
      mean.shadow_gap_share += s.shadow_gap_share / frames;
      mean.shadow_gap_width += s.shadow_gap_width * s.shadow_edges;
      gaps_w += s.shadow_edges;
      mean.right_dropout_share += s.right_dropout_share / frames;
      mean.mixed_per_crossing += s.mixed_per_crossing / frames;
      mean.wander_px += s.wander_px * s.edge_chains;
      mean.wander_corr += s.wander_corr * s.edge_chains;
      chains_w += s.edge_chains;
      mean.edge_chains += s.edge_chains;
      mean.patches += s.patches;
    }
    for (int i = 0; i < 5; ++i) {
      if (mean.floor_pixels[i]) mean.floor_valid[i] /= mean.floor_pixels[i];
    }
    if (gaps_w > 0) mean.shadow_gap_width /= gaps_w;
    if (chains_w > 0) {
      mean.wander_px /= chains_w;
      mean.wander_corr /= chains_w;
    }
    return mean;
  }
  Renderer renderer_;
};

TEST_F(Realism, KinectV1NoiseIsCorrelatedLikeTheRealFrames) {
  const sensors::DepthStats s = Measure(kPoles, CameraConfig{}, 1.2, 0);
  ASSERT_GT(s.patches, 100);
  // Real: x 0.56-0.82, y 0.69-0.82 (tunnel, TUM office); +-0.1 for the rendered spread.
  EXPECT_GT(s.corr_x, 0.46);
  EXPECT_LT(s.corr_x, 0.92);
  EXPECT_GT(s.corr_y, 0.46);
  EXPECT_LT(s.corr_y, 0.92);
  // Real: 8x8 means keep 0.48-0.67 of the sigma (white noise 0.125); +-0.08.
  EXPECT_GT(s.share_8x8, 0.40);
  EXPECT_LT(s.share_8x8, 0.75);
  CameraConfig analytic;
  analytic.kinect1 = KinectV1Params::Analytic();
  const sensors::DepthStats a = Measure(kPoles, analytic, 1.2, 0);
  EXPECT_LT(std::abs(a.corr_x), 0.15) << "the analytic model's noise is white";
  EXPECT_LT(a.share_8x8, 0.2);
}

TEST_F(Realism, KinectV1EdgesGapDropAndWanderLikeTheRealFrames) {
  const sensors::DepthStats s = Measure(kPoles, CameraConfig{}, 1.2, 0);
  EXPECT_EQ(s.dead_right_px, 8) << "the Kinect v1 right-edge dead band";
  EXPECT_EQ(s.dead_left_px, 0);
  // Real: 23-56% of shadow-side edges have a gap, 0.3-0.9 of the geometric width.
  EXPECT_GT(s.shadow_gap_share, 0.20);
  EXPECT_LT(s.shadow_gap_share, 0.65);
  EXPECT_GT(s.shadow_gap_width, 0.3);
  EXPECT_LT(s.shadow_gap_width, 0.9);
  // Real: 23% of the other edges drop out; +-0.13 (three edges per frame, correlated).
  EXPECT_GT(s.right_dropout_share, 0.10);
  EXPECT_LT(s.right_dropout_share, 0.36);
  // Real: edges wander 1.4-1.9 px, 0.91-0.94 correlated row to row; +-0.4 px, -0.15.
  ASSERT_GE(s.edge_chains, 6);
  EXPECT_GT(s.wander_px, 1.0);
  EXPECT_LT(s.wander_px, 2.3);
  EXPECT_GT(s.wander_corr, 0.76);
  CameraConfig analytic;
  analytic.kinect1 = KinectV1Params::Analytic();
  const sensors::DepthStats a = Measure(kPoles, analytic, 1.2, 0);
  EXPECT_GT(a.shadow_gap_share, 0.9) << "the analytic shadow is a whole gap";
  EXPECT_GT(a.right_dropout_share, 0.6);
  EXPECT_EQ(a.dead_right_px, 0);
}

TEST_F(Realism, KinectV1FloorThinsOutBeyondThreeMetresAndReadsOnToSeven) {
  const sensors::DepthStats s = Measure(kHall, CameraConfig{}, 1.3, 5);
  // Real: 0.92 / 0.83 / 0.44 / 0.20 / 0.11 of floor pixels read at 3-4 / 4-4.5 / 4.5-5 /
  // 5-6 / 6-7 m; +-0.12.
  const double real[5] = {0.92, 0.83, 0.44, 0.20, 0.11};
  for (int i = 0; i < 5; ++i) {
    ASSERT_GT(s.floor_pixels[i], 500) << "bin " << i;
    EXPECT_NEAR(s.floor_valid[i], real[i], 0.12) << sensors::DepthStats::kFloorBins[i] << " m";
  }
  EXPECT_GT(s.max_depth_m, 6.5);
  EXPECT_LE(s.max_depth_m, 9.0);
}

TEST_F(Realism, KinectV2HasAboutThreeMixedPixelsPerEdgeAndRowCorrelatedNoise) {
  CameraConfig cfg;
  cfg.intrinsics = sensors::Intrinsics::KinectV2();
  cfg.noise = NoiseKind::kKinectV2;
  const sensors::DepthStats s = Measure(kPoles, cfg, 1.2, 0);
  // Real: about 3.6 mixed pixels per crossing; +-1.
  EXPECT_GT(s.mixed_per_crossing, 2.6);
  EXPECT_LT(s.mixed_per_crossing, 4.6);
  // Real (Kinect v2 stair): 0.72 along rows, 0.19 across. Kinect v2's noise is small enough
  // that the floor's millimetre rounding (constant along a row) adds correlation to both,
  // so the assertion is the anisotropy: clearly more along rows than across.
  EXPECT_GT(s.corr_x, 0.57);
  EXPECT_GT(s.corr_x, s.corr_y + 0.1);
}

TEST_F(Realism, RealSenseNoiseGrowsWithTheSquareOfDepthAndItsPostProcessingFillsHoles) {
  CameraConfig cfg;
  cfg.intrinsics = IntrinsicsFor("realsense");
  cfg.noise = NoiseKind::kRealSense;
  cfg.realsense = RealSenseParams::Analytic();
  cfg.color = false;
  for (double dist : {1.0, 2.0, 3.0}) {
    renderer_.Upload(testing::WallAt(dist));
    double s2 = 0;
    int n = 0;
    for (int f = 1; f <= 8; ++f) {
      SimCamera cam(renderer_, cfg, f);
      sensors::RgbdFrame frame;
      cam.Capture(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), 0, frame);
      for (int v = 200; v < 280; ++v) {
        for (int u = 280; u < 360; ++u) {
          const double z = frame.depth.at(u, v) * 1e-3;
          if (z <= 0) continue;
          s2 += (z - dist) * (z - dist);
          ++n;
        }
      }
    }
    ASSERT_GT(n, 1000);
    const double model = RealSenseAxialSigma(dist, cfg.intrinsics.fx, cfg.realsense);
    EXPECT_NEAR(std::sqrt(s2 / n) / model, 1.0, 0.15) << dist << " m";
  }
  // The left band the right imager does not see is f b / z wide: 9.6 px at 2 m.
  renderer_.Upload(testing::WallAt(2.0));
  SimCamera cam(renderer_, cfg, 1);
  sensors::RgbdFrame frame;
  cam.Capture(CameraPoseFromBody({0, 0, 0}, 0, 0, 0), 0, frame);
  const sensors::DepthStats s = sensors::MeasureDepthStats(frame.depth, cfg.intrinsics);
  EXPECT_NEAR(s.dead_left_px, cfg.intrinsics.fx * 0.05 / 2.0, 1.5);
  // Default post-processing: the spatial filter smooths the wall (lower sigma), hole
  // filling leaves no hole of up to 16 px inside a row.
  cfg.realsense = RealSenseParams{};
  renderer_.Upload(testing::SceneFromYaml(kPoles));
  SimCamera def(renderer_, cfg, 3);
  def.Capture(CameraPoseFromBody({0, 0, 1.2}, 0, 0, 0), 0, frame);
  int small_holes = 0;
  for (int v = 0; v < frame.depth.height; ++v) {
    int run = 0;
    bool seen = false;
    for (int u = 0; u < frame.depth.width; ++u) {
      if (frame.depth.at(u, v) == 0) {
        ++run;
        continue;
      }
      if (seen && run > 0 && run <= 16) ++small_holes;
      run = 0;
      seen = true;
    }
  }
  EXPECT_EQ(small_holes, 0);
}

TEST(AttitudeSensor, OffsetsQuantisationAndRateAreTheJy901s) {
  const ImuNoiseParams p;  // the measured defaults
  EXPECT_EQ(p.rate_hz, 10.0) << "JY-901 default output rate";
  ImuTruth truth;
  truth.R_WS = sensors::RotationFromRpy(0, 20 * kDeg, 0);
  double worst_tilt = 0, worst_offset = 0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    ImuModel imu(p, seed);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(imu.mount_offset_deg()[i]), p.mount_offset_range_deg + 1e-9);
      EXPECT_LE(std::abs(imu.accel_initial_bias()[i]), p.accel_initial_bias_mg * 1e-3 * kGravity);
    }
    worst_offset = std::max(worst_offset, imu.mount_offset_deg().head<2>().cwiseAbs().maxCoeff());
    const sensors::ImuSample s = imu.Measure(truth);
    // Angles come in LSB steps of 180 / 32768 deg.
    for (int i = 0; i < 3; ++i) {
      const double lsb = (*s.rpy_rad)[i] / (M_PI / 32768);
      EXPECT_NEAR(lsb, std::round(lsb), 1e-6);
    }
    // The reported tilt is off by the mounting offset plus the accelerometer offset's tilt:
    // degrees, not the 0.05 deg of the noise alone.
    worst_tilt = std::max(worst_tilt, std::abs((*s.rpy_rad)[1] - 20 * kDeg) / kDeg);
  }
  EXPECT_GT(worst_offset, 1.0);
  EXPECT_GT(worst_tilt, 1.5);
  EXPECT_LT(worst_tilt, p.mount_offset_range_deg + 4.0);
  // A given offset in the scenario is the offset reported (nothing drawn, no bias).
  ImuNoiseParams fixed = ImuNoiseParams::Analytic(10);
  fixed.mount_offset_deg = {0, 3, 0};
  fixed.angle_noise_deg = 0;
  fixed.angle_bias_random_walk_deg = 0;
  ImuModel imu(fixed, 5);
  const sensors::ImuSample s = imu.Measure(truth);
  EXPECT_NEAR((*s.rpy_rad)[1] / kDeg, 23.0, 1e-6);
}

TEST(RealFrames, TheTunnelFrameMeasuresAsTheIssueReportsIt) {
  // The same function on the real Kinect-class tunnel frame, so rendered and real figures
  // compare: its IR intrinsics from calib_params.xml.
  const std::string dir = std::string(WAYFIND_SHARED_DIR) + "/data/real/cape_tunnel/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no ../shared";
  sensors::Intrinsics k{640, 480, 575.93, 576.41, 315.15, 230.59};
  const sensors::RgbdFrame f = sensors::ReadRealFrame(dir + "depth_0.png", 1000, k, "");
  const sensors::DepthStats s = sensors::MeasureDepthStats(f.depth, k);
  EXPECT_GT(s.corr_x, 0.5);
  EXPECT_GT(s.corr_y, 0.5);
  EXPECT_GT(s.share_8x8, 0.4);
  EXPECT_EQ(s.dead_right_px, 8);
  ASSERT_TRUE(s.floor_found);
  EXPECT_GT(s.floor_valid[0], 0.8);
  EXPECT_LT(s.floor_valid[3], 0.3);
  EXPECT_GT(s.max_depth_m, 6.5);
}

}  // namespace
}  // namespace wayfind::sim
