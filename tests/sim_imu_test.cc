#include <gtest/gtest.h>

#include <cmath>

#include "wayfind/sensors/jy901.h"
#include "wayfind/sim/imu.h"

namespace wayfind::sim {
namespace {

TEST(ImuModel, AtRestOnATiltedMountReportsTrueTiltWithinNoise) {
  const double roll = 5 * M_PI / 180, pitch = -12 * M_PI / 180;
  ImuTruth truth;
  truth.R_WS = sensors::RotationFromRpy(roll, pitch, 0.4);
  const ImuNoiseParams p = ImuNoiseParams::Analytic();
  ImuModel imu(p, 99);
  Eigen::Vector2d tilt_sum = Eigen::Vector2d::Zero();
  Eigen::Vector3d rpy_sum = Eigen::Vector3d::Zero();
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    truth.stamp_ns = i * 10'000'000LL;
    const auto s = imu.Measure(truth);
    EXPECT_EQ(s.stamp_ns, truth.stamp_ns);
    tilt_sum += sensors::TiltFromAccel(s.accel_mps2);
    rpy_sum += *s.rpy_rad;
    // One sample: within 5 sigma of the white noise plus the bias drift so far.
    const double sigma_a = p.accel_noise_density * std::sqrt(p.rate_hz) / kGravity;
    EXPECT_NEAR(sensors::TiltFromAccel(s.accel_mps2)[1], pitch, 5 * sigma_a + 1e-3);
  }
  EXPECT_NEAR(tilt_sum[0] / n, roll, 2e-3);
  EXPECT_NEAR(tilt_sum[1] / n, pitch, 2e-3);
  EXPECT_NEAR(rpy_sum[0] / n, roll, 2e-3);
  EXPECT_NEAR(rpy_sum[1] / n, pitch, 2e-3);
  EXPECT_NEAR(rpy_sum[2] / n, 0.4, 2e-3);
}

TEST(ImuModel, IdealAccelerometerAtRestMeasuresGravityUp) {
  const auto s = ImuModel::Ideal(ImuTruth{});
  EXPECT_NEAR(s.accel_mps2.z(), kGravity, 1e-12);
  EXPECT_NEAR(s.accel_mps2.head<2>().norm(), 0, 1e-12);
}

TEST(ImuModel, SameSeedSameSamples) {
  ImuModel a({}, 5), b({}, 5), c({}, 6);
  ImuTruth t;
  for (int i = 0; i < 10; ++i) {
    const auto sa = a.Measure(t), sb = b.Measure(t), sc = c.Measure(t);
    EXPECT_EQ(sa.accel_mps2, sb.accel_mps2);
    EXPECT_EQ(*sa.rpy_rad, *sb.rpy_rad);
    EXPECT_NE(sa.accel_mps2, sc.accel_mps2);
  }
  ImuNoiseParams bad;
  bad.rate_hz = 0;
  EXPECT_THROW(ImuModel(bad, 1), std::invalid_argument);
}

TEST(Jy901Encoder, BytesDecodeBackToTheSameAngles) {
  ImuModel imu({}, 3);
  sensors::Jy901Parser parser;
  ImuTruth t;
  t.R_WS = sensors::RotationFromRpy(0.3, -0.2, 2.9);
  t.omega_S = {0.5, -0.1, 0.2};
  for (int i = 0; i < 50; ++i) {
    const auto s = imu.Measure(t);
    const auto bytes = EncodeJy901(s);
    ASSERT_EQ(bytes.size(), 33u);
    std::vector<sensors::ImuSample> out;
    parser.Feed(bytes, s.stamp_ns, out);
    ASSERT_EQ(out.size(), 1u);
    const double q = M_PI / 32768;  // angle resolution
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((*out[0].rpy_rad)[k], (*s.rpy_rad)[k], q);
    EXPECT_NEAR((out[0].accel_mps2 - s.accel_mps2).norm(), 0, 16 * kGravity / 32768 * 2);
    EXPECT_NEAR((out[0].gyro_radps - s.gyro_radps).norm(), 0, 2000 * M_PI / 180 / 32768 * 2);
  }
  EXPECT_EQ(parser.checksum_errors(), 0u);
}

}  // namespace
}  // namespace wayfind::sim
