#include "wayfind/sim/imu.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "wayfind/sensors/jy901.h"

namespace wayfind::sim {
namespace {
double Wrap(double a) {
  a = std::fmod(a + M_PI, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return a - M_PI;
}
int16_t Sat(double v) {
  const double r = std::round(v);
  return static_cast<int16_t>(std::clamp(r, -32768.0, 32767.0));
}
}  // namespace

ImuNoiseParams ImuNoiseParams::Analytic(double rate_hz) {
  ImuNoiseParams p;
  p.rate_hz = rate_hz;
  p.mount_offset_range_deg = 0;
  p.accel_initial_bias_mg = 0;
  p.gyro_initial_bias_dps = 0;
  p.gyro_residual_share = 0;
  p.quantise = false;
  return p;
}

std::string ImuNoiseParams::Validate() const {
  if (!(rate_hz > 0 && rate_hz <= 10000)) return "rate_hz must be in (0, 10000]";
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(mount_offset_deg[i]) <= 45)) return "mount_offset_deg must be within +-45";
  }
  if (!(mount_offset_range_deg >= 0 && mount_offset_range_deg <= 45)) {
    return "mount_offset_range_deg must be in [0, 45]";
  }
  if (!(accel_initial_bias_mg >= 0 && accel_initial_bias_mg <= 1000 && gyro_initial_bias_dps >= 0 &&
        gyro_initial_bias_dps <= 500 && gyro_residual_share >= 0 && gyro_residual_share <= 1)) {
    return "initial offsets out of range (accel 0-1000 mg, gyro 0-500 deg/s, share 0-1)";
  }
  for (double v : {accel_noise_density, gyro_noise_density, accel_bias_random_walk,
                   gyro_bias_random_walk, angle_noise_deg, angle_bias_random_walk_deg}) {
    if (!(v >= 0) || !std::isfinite(v)) return "noise parameters must be finite and >= 0";
  }
  return {};
}

ImuModel::ImuModel(const ImuNoiseParams& params, uint64_t seed) : p_(params), rng_(seed) {
  if (const std::string err = p_.Validate(); !err.empty()) throw std::invalid_argument(err);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Drawn in a fixed order, so a seed gives one sensor.
  for (int i = 0; i < 3; ++i)
    mount_deg_[i] = p_.mount_offset_deg[i] + p_.mount_offset_range_deg * u(rng_);
  for (int i = 0; i < 3; ++i)
    accel_bias0_[i] = p_.accel_initial_bias_mg * 1e-3 * kGravity * u(rng_);
  for (int i = 0; i < 3; ++i) gyro_bias0_[i] = p_.gyro_initial_bias_dps * M_PI / 180.0 * u(rng_);
  const Eigen::Vector3d r = mount_deg_ * M_PI / 180.0;
  R_SnomS_ = sensors::RotationFromRpy(r[0], r[1], r[2]);
}

sensors::ImuSample ImuModel::Ideal(const ImuTruth& t) {
  sensors::ImuSample s;
  s.stamp_ns = t.stamp_ns;
  s.accel_mps2 = t.R_WS.transpose() * (t.accel_W + Eigen::Vector3d(0, 0, kGravity));
  s.gyro_radps = t.omega_S;
  s.rpy_rad = sensors::RpyFromRotation(t.R_WS);
  return s;
}

sensors::ImuSample ImuModel::Measure(const ImuTruth& t) {
  const double dt = 1.0 / p_.rate_hz;
  const double sdt = std::sqrt(dt);
  auto noise3 = [&](double sigma) {
    return Eigen::Vector3d(sigma * n01_(rng_), sigma * n01_(rng_), sigma * n01_(rng_));
  };
  accel_bias_ += noise3(p_.accel_bias_random_walk * sdt);
  gyro_bias_ += noise3(p_.gyro_bias_random_walk * sdt);
  angle_bias_ += noise3(p_.angle_bias_random_walk_deg * M_PI / 180.0 * sdt);
  // The sensor as mounted: its frame is the nominal one turned by the mounting offset.
  ImuTruth mounted = t;
  mounted.R_WS = t.R_WS * R_SnomS_;
  mounted.omega_S = R_SnomS_.transpose() * t.omega_S;
  sensors::ImuSample s = Ideal(mounted);
  s.accel_mps2 += accel_bias0_ + accel_bias_ + noise3(p_.accel_noise_density / sdt);
  s.gyro_radps += gyro_bias0_ + gyro_bias_ + noise3(p_.gyro_noise_density / sdt);
  // Fused attitude: the accelerometer's offset tilts roll and pitch (roll = atan2(ay, az),
  // pitch = atan2(-ax, ...)); yaw drifts with the gyro's residual offset.
  yaw_drift_ += p_.gyro_residual_share * gyro_bias0_.z() * dt;
  const Eigen::Vector3d tilt(accel_bias0_.y() / kGravity, -accel_bias0_.x() / kGravity, yaw_drift_);
  Eigen::Vector3d rpy = *s.rpy_rad + tilt + angle_bias_ + noise3(p_.angle_noise_deg * M_PI / 180.0);
  for (int i = 0; i < 3; ++i) rpy[i] = Wrap(rpy[i]);
  if (p_.quantise) {
    const double a_lsb = 16.0 * kGravity / 32768.0, g_lsb = 2000.0 / 32768.0 * M_PI / 180.0,
                 r_lsb = M_PI / 32768.0;
    for (int i = 0; i < 3; ++i) {
      s.accel_mps2[i] = std::clamp(std::round(s.accel_mps2[i] / a_lsb), -32768.0, 32767.0) * a_lsb;
      s.gyro_radps[i] = std::clamp(std::round(s.gyro_radps[i] / g_lsb), -32768.0, 32767.0) * g_lsb;
      rpy[i] = std::clamp(std::round(rpy[i] / r_lsb), -32768.0, 32767.0) * r_lsb;
    }
  }
  s.rpy_rad = rpy;
  return s;
}

std::vector<uint8_t> EncodeJy901(const sensors::ImuSample& s, double temperature_c) {
  const int16_t temp = Sat(temperature_c * 100.0);
  std::vector<uint8_t> bytes;
  const Eigen::Vector3d a = s.accel_mps2 / (16.0 * kGravity) * 32768.0;
  const Eigen::Vector3d w = s.gyro_radps * (180.0 / M_PI) / 2000.0 * 32768.0;
  const int16_t wa[4] = {Sat(a.x()), Sat(a.y()), Sat(a.z()), temp};
  const int16_t ww[4] = {Sat(w.x()), Sat(w.y()), Sat(w.z()), temp};
  for (auto b : sensors::EncodeJy901Packet(0x51, wa)) bytes.push_back(b);
  for (auto b : sensors::EncodeJy901Packet(0x52, ww)) bytes.push_back(b);
  if (s.rpy_rad) {
    const Eigen::Vector3d r = *s.rpy_rad / M_PI * 32768.0;
    const int16_t wr[4] = {Sat(r.x()), Sat(r.y()), Sat(r.z()), temp};
    for (auto b : sensors::EncodeJy901Packet(0x53, wr)) bytes.push_back(b);
  }
  return bytes;
}

}  // namespace wayfind::sim
