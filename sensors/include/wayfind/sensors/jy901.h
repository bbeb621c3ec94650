// JY-901 (WitMotion, MPU6050 inside) serial protocol, per reference.md:
// 11-byte packets: 0x55, type, 4 little-endian int16, checksum = low byte of the sum of bytes 0-9.
//   0x51 acceleration  = v / 32768 * 16 g
//   0x52 angular rate  = v / 32768 * 2000 deg/s
//   0x53 angle         = v / 32768 * 180 deg as roll, pitch, yaw
// The 4th word is temperature. Angles are reported in the sensor's body frame S.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "wayfind/sensors/frames.h"

namespace wayfind::sensors {

/// Packet encoding (used by the simulator and by tests of the parser).
std::vector<uint8_t> EncodeJy901Packet(uint8_t type, const int16_t words[4]);

/// Incremental parser. Feed it bytes in any chunks; it resynchronises after garbage,
/// drops packets with bad checksums, and emits one ImuSample per angle packet (0x53),
/// carrying the latest acceleration and angular rate seen before it.
class Jy901Parser {
 public:
  /// Appends decoded samples to `out`. `stamp_ns` is given to samples completed in this call.
  void Feed(std::span<const uint8_t> bytes, TimestampNs stamp_ns, std::vector<ImuSample>& out);

  uint64_t packets_ok() const { return packets_ok_; }
  uint64_t checksum_errors() const { return checksum_errors_; }
  uint64_t bytes_skipped() const { return bytes_skipped_; }

 private:
  void HandlePacket(const uint8_t* p, TimestampNs stamp_ns, std::vector<ImuSample>& out);

  std::vector<uint8_t> buffer_;
  Eigen::Vector3d accel_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();
  uint64_t packets_ok_ = 0;
  uint64_t checksum_errors_ = 0;
  uint64_t bytes_skipped_ = 0;
};

}  // namespace wayfind::sensors
