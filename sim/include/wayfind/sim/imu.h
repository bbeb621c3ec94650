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
  double rate_hz = 100.0;
  double accel_noise_density = 4e-3;         // m/s^2/sqrt(Hz), typical MEMS (reference.md)
  double gyro_noise_density = 3.4e-4;        // rad/s/sqrt(Hz), typical MEMS (reference.md)
  double accel_bias_random_walk = 6e-5;      // m/s^3/sqrt(Hz), Kalibr's typical MEMS value
  double gyro_bias_random_walk = 4e-6;       // rad/s^2/sqrt(Hz), Kalibr's typical MEMS value
  double angle_noise_deg = 0.05;             // attitude output white noise (JY-901 static accuracy)
  double angle_bias_random_walk_deg = 0.01;  // deg/sqrt(s): slow drift of the fused attitude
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

 private:
  ImuNoiseParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n01_{0.0, 1.0};
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d angle_bias_ = Eigen::Vector3d::Zero();
};

/// JY-901 byte stream of one sample: 0x51 acceleration, 0x52 angular rate, 0x53 angle packets
/// (sensors/jy901.h has the format). Values beyond the sensor's range saturate.
std::vector<uint8_t> EncodeJy901(const sensors::ImuSample& sample, double temperature_c = 25.0);

}  // namespace wayfind::sim
