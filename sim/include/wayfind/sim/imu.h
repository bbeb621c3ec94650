// IMU and attitude-sensor model (Kalibr's model, reference.md): measured = true + bias + white
// noise, with discrete white sigma = density / sqrt(dt) and a bias random walk. Outputs are in
// the sensor frame S (x forward, y left, z up); the accelerometer gives specific force, gravity
// included (at rest, level: +9.81 m/s^2 on z).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "wayfind/sensors/frames.h"

namespace wayfind::sim {

struct ImuNoiseParams {
  // JY-901 default output rate (10 Hz at 9600 baud; at most 29 Hz with three packets).
  double rate_hz = 10.0;
  double accel_noise_density = 4e-3;         // m/s^2/sqrt(Hz), typical MEMS (reference.md)
  double gyro_noise_density = 3.4e-4;        // rad/s/sqrt(Hz), typical MEMS (reference.md)
  double accel_bias_random_walk = 6e-5;      // m/s^3/sqrt(Hz), Kalibr's typical MEMS value
  double gyro_bias_random_walk = 4e-6;       // rad/s^2/sqrt(Hz), Kalibr's typical MEMS value
  double angle_noise_deg = 0.05;             // attitude output white noise (JY-901 static accuracy)
  double angle_bias_random_walk_deg = 0.01;  // deg/sqrt(s): slow drift of the fused attitude
  // The sensor on its bracket: roll, pitch, yaw of the sensor frame S against the nominal
  // mounting, degrees; plus, per sequence, a uniform draw in +-mount_offset_range_deg per axis
  // (a JY-901 on a bracket is off by a few degrees).
  Eigen::Vector3d mount_offset_deg = Eigen::Vector3d::Zero();
  double mount_offset_range_deg = 2.0;
  // Initial offsets, drawn per sequence uniform in +-value per axis (MPU-6050 datasheet,
  // before calibration: accelerometer +-50-80 mg, gyro +-20 deg/s). The fused roll and pitch
  // carry the accelerometer's offset as a tilt (b / g rad); yaw drifts with the gyro's
  // residual after the JY-901's rest calibration (gyro_residual_share of its offset).
  double accel_initial_bias_mg = 60.0;
  double gyro_initial_bias_dps = 20.0;
  double gyro_residual_share = 0.01;
  // Outputs in the JY-901's LSB steps: 16 g / 32768, 2000 deg/s / 32768, 180 deg / 32768.
  bool quantise = true;
  /// No mounting offset, no initial offsets, no quantisation, at `rate_hz`: Kalibr's white
  /// noise and random walks only, for tests with closed-form answers.
  static ImuNoiseParams Analytic(double rate_hz = 100.0);
  /// Empty when valid, else the reason.
  std::string Validate() const;
};

/// True motion of the sensor at one instant.
struct ImuTruth {
  sensors::TimestampNs stamp_ns = 0;
  Eigen::Matrix3d R_WS = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_S = Eigen::Vector3d::Zero();  // angular rate in S, rad/s
  Eigen::Vector3d accel_W = Eigen::Vector3d::Zero();  // linear acceleration in W, m/s^2
};

inline constexpr double kGravity = 9.80665;  // m/s^2, standard gravity

/// Stateful (biases) model; its randomness comes from the seed given at construction.
class ImuModel {
 public:
  ImuModel(const ImuNoiseParams& params, uint64_t seed);
  /// The next measurement; samples must come at params.rate_hz.
  sensors::ImuSample Measure(const ImuTruth& truth);
  /// An ideal measurement (no noise, no bias) of the same truth.
  static sensors::ImuSample Ideal(const ImuTruth& truth);
  /// This sequence's mounting offset (roll, pitch, yaw, degrees): the scenario's plus the draw.
  const Eigen::Vector3d& mount_offset_deg() const { return mount_deg_; }
  /// This sequence's initial accelerometer (m/s^2) and gyro (rad/s) offsets, in S.
  const Eigen::Vector3d& accel_initial_bias() const { return accel_bias0_; }
  const Eigen::Vector3d& gyro_initial_bias() const { return gyro_bias0_; }

 private:
  ImuNoiseParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d angle_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d mount_deg_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_SnomS_ = Eigen::Matrix3d::Identity();  // actual S in the nominal S
  Eigen::Vector3d accel_bias0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias0_ = Eigen::Vector3d::Zero();
  double yaw_drift_ = 0;  // rad
};

/// JY-901 byte stream of one sample: 0x51 acceleration, 0x52 angular rate, 0x53 angle packets
/// (sensors/jy901.h has the format). Values beyond the sensor's range saturate.
std::vector<uint8_t> EncodeJy901(const sensors::ImuSample& sample, double temperature_c = 25.0);

}  // namespace wayfind::sim
