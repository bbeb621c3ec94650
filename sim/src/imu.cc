#include "wayfind/sim/imu.h"

#include <cmath>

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

std::string ImuNoiseParams::Validate() const {
  if (!(rate_hz > 0 && rate_hz <= 10000)) return "rate_hz must be in (0, 10000]";
  for (double v : {accel_noise_density, gyro_noise_density, accel_bias_random_walk,
                   gyro_bias_random_walk, angle_noise_deg, angle_bias_random_walk_deg}) {
    if (!(v >= 0) || !std::isfinite(v)) return "noise parameters must be finite and >= 0";
  }
  return {};
}

ImuModel::ImuModel(const ImuNoiseParams& params, uint64_t seed) : p_(params), rng_(seed) {
  if (const std::string err = p_.Validate(); !err.empty()) throw std::invalid_argument(err);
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
  sensors::ImuSample s = Ideal(t);
  s.accel_mps2 += accel_bias_ + noise3(p_.accel_noise_density / sdt);
  s.gyro_radps += gyro_bias_ + noise3(p_.gyro_noise_density / sdt);
  Eigen::Vector3d rpy = *s.rpy_rad + angle_bias_ + noise3(p_.angle_noise_deg * M_PI / 180.0);
  for (int i = 0; i < 3; ++i) rpy[i] = Wrap(rpy[i]);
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
